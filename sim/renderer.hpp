#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/geometry/camera.hpp"

struct mjModel_;
struct mjData_;

namespace posetriage::sim {

/// One rendered view. Images are row-major, row 0 at the top (OpenCV convention).
struct RenderedView {
  core::geometry::PinholeCamera camera;                           ///< intrinsics K of the view
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();  ///< OpenCV camera frame
  std::vector<std::uint8_t> rgb;     ///< 3 bytes per pixel; empty unless asked for
  core::geometry::DepthImage depth;  ///< metric depth along the optical axis, 0 = nothing
  std::vector<std::int32_t> geom;  ///< MuJoCo geom id per pixel, -1 = none; empty unless asked for
};

/// Off-screen MuJoCo rendering through OSMesa (no display needed). Owns the OSMesa context, the
/// MuJoCo render context and the abstract scene; one renderer per thread. The model must
/// declare an off-screen buffer at least `width` x `height` (<visual><global offwidth ...>).
class Renderer {
 public:
  Renderer(const mjModel_* model, int width, int height);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Renders model camera `camera_id` of the current state: depth always, RGB and the geom
  /// segmentation on request.
  RenderedView render(const mjModel_* model, mjData_* data, int camera_id, bool with_rgb,
                      bool with_segmentation);

  /// Shows or hides MuJoCo geom group `group` (0-5) in later renders.
  void set_group_visible(int group, bool visible);

  int width() const { return width_; }
  int height() const { return height_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int width_;
  int height_;
};

/// True once this process has created an OSMesa context. A process that has must not fork
/// workers that render: llvmpipe's threads and GL state do not survive fork().
bool gl_started_in_this_process();

/// Intrinsics of model camera `camera_id` at a resolution: square pixels, fy from the vertical
/// field of view, principal point at the image centre.
core::geometry::PinholeCamera camera_intrinsics(const mjModel_* model, int camera_id, int width,
                                                int height);

/// Pose of model camera `camera_id` in the current state, in the OpenCV convention (x right,
/// y down, z forward); MuJoCo's cameras look along -z with y up. The one place that converts.
Eigen::Isometry3d camera_pose(const mjModel_* model, const mjData_* data, int camera_id);

/// MuJoCo's z-buffer value (in [0, 1]) to metric depth, with the model's near and far planes
/// (visual/map znear, zfar times the model extent); the far plane itself gives 0.
float linear_depth(float zbuffer, double znear, double zfar);

}  // namespace posetriage::sim
