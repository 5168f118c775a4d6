#pragma once

#include <string>

#include "core/geometry/point_cloud.hpp"

namespace posetriage::core::io {

/// Reads the points of a PLY or PCD file (by extension), NaN / Inf points included. Throws
/// InputError naming the file if it is missing, unreadable or of another format.
geometry::PointCloud read_point_cloud(const std::string& path);

/// Writes a PLY or PCD file (by extension), binary unless `ascii`. The file appears whole or
/// not at all: it is written beside the target and renamed into place. Throws InputError.
void write_point_cloud(const std::string& path, const geometry::PointCloud& cloud,
                       bool ascii = false);

/// The extension of `path` in lower case, with its dot (".ply"); empty if there is none.
std::string lowercase_extension(const std::string& path);

/// True if `path` is a PLY file whose header declares at least one face.
bool ply_has_faces(const std::string& path);

}  // namespace posetriage::core::io
