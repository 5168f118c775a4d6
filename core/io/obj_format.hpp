#pragma once

// A strict reader of Wavefront OBJ geometry: `v` positions and `f` polygons (fan-triangulated,
// with v, v/vt, v//vn and v/vt/vn references, negative ones relative to the end), grouped by
// `o` / `g` names. Texture, normal and material lines are skipped. Every index is checked, so a
// malformed file is an InputError naming the file and line, never a crash.

#include <string>
#include <vector>

#include "core/geometry/mesh.hpp"

namespace posetriage::core::io {

/// An OBJ file's surface, with the group (part) each triangle was declared in.
struct ObjContents {
  geometry::TriangleMesh mesh;
  /// Names of the `o` / `g` groups in file order; "" for faces before any group line.
  std::vector<std::string> part_names;
  /// For each triangle of `mesh`, its index into `part_names`.
  std::vector<int> triangle_part;
};

/// Parses the text of an OBJ file; `name` (a path) is named in every error. Throws InputError.
ObjContents parse_obj(const std::string& text, const std::string& name);

/// Reads and parses an OBJ file. Throws InputError naming the file.
ObjContents read_obj(const std::string& path);

}  // namespace posetriage::core::io
