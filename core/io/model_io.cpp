#include "core/io/model_io.hpp"

#include <filesystem>

#include "core/error.hpp"
#include "core/geometry/mesh.hpp"
#include "core/geometry/sampling.hpp"
#include "core/io/cloud_io.hpp"
#include "core/io/mesh_io.hpp"

namespace posetriage::core::io {

bool is_point_cloud_file(const std::string& path) {
  const std::string ext = lowercase_extension(path);
  return ext == ".pcd" || (ext == ".ply" && !ply_has_faces(path));
}

geometry::PointCloud load_model_points(const std::string& path, int points, std::uint64_t seed) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, "no such model file");
  geometry::PointCloud cloud;
  if (is_point_cloud_file(path)) {
    cloud = read_point_cloud(path);
    geometry::drop_non_finite(cloud);
  } else {
    cloud = geometry::sample_surface(load_mesh(path), static_cast<std::size_t>(points), seed);
  }
  if (cloud.size() < 3) {
    throw InputError(path, "model has " + std::to_string(cloud.size()) +
                               " finite points; at least 3 are needed");
  }
  return cloud;
}

}  // namespace posetriage::core::io
