#pragma once

#include <cstdint>
#include <string>

#include "core/geometry/point_cloud.hpp"

namespace posetriage::core::io {

/// The model cloud P_M of an object file: a mesh (OBJ, STL, PLY with faces) is surface-sampled
/// to `points` points with `seed`; a point cloud (PCD, PLY without faces) is used as is, minus
/// NaN / Inf points. Throws InputError naming the file if it cannot be read, a mesh has no
/// faces, or fewer than 3 finite points remain.
geometry::PointCloud load_model_points(const std::string& path, int points, std::uint64_t seed);

/// True if `path` names a point cloud rather than a mesh (by extension and PLY header).
bool is_point_cloud_file(const std::string& path);

}  // namespace posetriage::core::io
