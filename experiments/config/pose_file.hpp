#pragma once

#include <Eigen/Geometry>
#include <string>

namespace posetriage::experiments::config {

/// Reads an initial pose (T_scene_model) from YAML: either `matrix:` with 16 numbers (row-major
/// 4x4) or `translation:` (3 numbers, m) with `rotation_xyzw:` (4 numbers, a unit quaternion).
/// Throws core::InputError naming the file and the problem: missing or unreadable file, both or
/// neither form, wrong counts, non-finite values, a rotation that is not orthonormal, a last row
/// other than 0 0 0 1, or a quaternion far from unit length.
Eigen::Isometry3d load_pose_file(const std::string& file);

class YamlReader;
/// The same from an open mapping (a config section); the caller finishes `r`.
Eigen::Isometry3d read_pose(YamlReader& r);

}  // namespace posetriage::experiments::config
