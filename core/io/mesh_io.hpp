#pragma once

#include <string>

#include "core/geometry/mesh.hpp"

namespace posetriage::core::io {

/// Loads a mesh (OBJ, PLY, STL, or anything else assimp reads) with all its parts merged into
/// one. Throws InputError naming the file if it is missing, unreadable, has no triangles or
/// holds non-finite vertices.
geometry::TriangleMesh load_mesh(const std::string& path);

}  // namespace posetriage::core::io
