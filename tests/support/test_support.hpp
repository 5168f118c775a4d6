#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <string>

#include "core/geometry/camera.hpp"
#include "core/geometry/mesh.hpp"
#include "core/geometry/point_cloud.hpp"

namespace posetriage::testing {

/// A fresh directory under the system temp dir, removed with the object.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

/// The YCB mesh folder: $POSETRIAGE_YCB_DIR if set, else ../shared/ycb next to the repository.
std::string ycb_dir();

/// Path of `<object>/visual.obj` in ycb_dir(). Tests that call it need ../shared/ycb: it fails
/// the calling test with a message saying so when the folder is missing.
std::string ycb_mesh_path(const std::string& object);

/// Writes `text` to `path`.
void write_text(const std::string& path, const std::string& text);

/// Writes `mesh` to `path` as a Wavefront OBJ (vertices and triangles, no groups).
void write_obj(const std::string& path, const core::geometry::TriangleMesh& mesh);

/// The whole contents of `path` ("" if it cannot be read).
std::string read_text(const std::string& path);

/// The points of `mesh`, placed by T_cam_object, that a 640 x 480 camera at the origin sees
/// (every pixel back-projected, OpenCV frame): a noise-free single view.
core::geometry::PointCloud single_view(const core::geometry::TriangleMesh& mesh,
                                       const Eigen::Isometry3d& T_cam_object);

/// A camera `distance` from `target`, `tilt` (rad) from looking straight down, turned `azimuth`
/// about the vertical and `roll` about its optical axis; OpenCV frame (z forward).
Eigen::Isometry3d looking_at(const Eigen::Vector3d& target, double distance, double tilt,
                             double azimuth, double roll);

/// A depth frame of a table scene (a box of random size and yaw standing near the origin on a
/// 60 cm table whose top is world z = 0) seen by `camera` from T_world_cam (in front of the
/// whole table), with a depth camera's defects drawn by `seed`: holes
/// (0), speckle returns far along their rays, and a few NaN and +Inf pixels.
core::geometry::DepthImage table_frame(const core::geometry::PinholeCamera& camera,
                                       const Eigen::Isometry3d& T_world_cam, std::uint64_t seed);

}  // namespace posetriage::testing
