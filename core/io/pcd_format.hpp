#pragma once

// A strict reader of PCL's PCD format (DATA ascii, binary and binary_compressed): every declared
// count is checked against the bytes the file holds before anything is allocated, and the
// compressed block is decoded with bounds checks, so a malformed file is an InputError, never a
// crash (PCL's own reader overflows its buffer on some).

#include <Eigen/Core>
#include <string>
#include <vector>

namespace posetriage::core::io {

/// The x, y, z of every point of a PCD file's bytes (NaN and Inf kept, in file order); `name`
/// (a path) is named in every error. Throws InputError.
std::vector<Eigen::Vector3d> parse_pcd(const std::string& bytes, const std::string& name);

}  // namespace posetriage::core::io
