#pragma once

#include <Eigen/Geometry>

#include "core/geometry/camera.hpp"
#include "core/geometry/mesh.hpp"

namespace posetriage::core::geometry {

/// Exact (noise-free) depth of a mesh seen by a pinhole camera, by z-buffer rasterisation on
/// the CPU: the ground-truth visible surface of a single view. T_cam_mesh places the mesh in
/// the camera frame (OpenCV convention). Triangles reaching closer than `near` (m) are skipped.
DepthImage render_depth(const TriangleMesh& mesh, const Eigen::Isometry3d& T_cam_mesh,
                        const PinholeCamera& camera, double near = 0.01);

}  // namespace posetriage::core::geometry
