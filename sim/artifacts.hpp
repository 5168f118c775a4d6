#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "core/geometry/camera.hpp"

namespace posetriage::sim {

/// Structural depth errors of reflective surfaces (the paper's aluminium foil) and the paper's
/// augmentation of shifted point patches: the "noise" error case.
struct ReflectiveConfig {
  int patches_min = 3;  ///< reflective patches on the target's visible surface
  int patches_max = 5;
  double radius_min = 0.05;  ///< m, patch radius on the surface (irregular outline)
  double radius_max = 0.10;
  double displacement_min = 0.025;  ///< m, coherent shift of a patch's depth along the rays
  double displacement_max = 0.045;
  double nearer_probability = 0.5;  ///< chance a patch appears in front of the surface, not behind
  double hole_probability = 0.15;   ///< chance a patch pixel has no depth
  double outlier_probability = 0.05;  ///< chance a patch pixel is a speckle outlier
  double outlier_range = 0.15;        ///< m, speckle outliers spread +- this along the ray
  int shifted_patches_min = 3;        ///< patches of the target's points translated bodily
  int shifted_patches_max = 5;
  double shift_radius_min = 0.03;  ///< m
  double shift_radius_max = 0.06;
  double shift_min = 0.025;  ///< m, length of a patch's translation
  double shift_max = 0.045;
};

/// Checks the configuration; throws core::InputError("noise.<key>", ...).
void validate(const ReflectiveConfig& config);

/// Turns patches of the target's pixels into reflective ones: coherent displacement along the
/// viewing ray, holes and speckled outliers. Patches live on the object's surface (object
/// frame), so they move with it. `ideal` gives the surface points, `object_id` the target's
/// pixels; `measured` is changed in place. Returns the number of affected pixels.
/// `interior` (may be empty) marks surface points (object frame) that are reflective as a whole,
/// such as an opened can's metal inside; they get one coherent displacement of their own.
std::size_t apply_reflective_patches(
    core::geometry::DepthImage& measured, const core::geometry::DepthImage& ideal,
    const std::vector<std::int32_t>& object_id, int target_id,
    const core::geometry::PinholeCamera& camera, const Eigen::Isometry3d& T_cam_object,
    const ReflectiveConfig& config, std::uint64_t seed,
    const std::function<bool(const Eigen::Vector3d&)>& interior = {});

/// The reflective patches of a noise scene, kept to act on other views of the same object: a
/// reflective surface stays reflective wherever the camera moves. The patches live on the object
/// (object frame); each view displaces its own pixels along its own rays and draws its own holes
/// and outliers. Empty (acts on nothing) unless drawn.
class ReflectiveSurface {
 public:
  /// The patches apply_reflective_patches draws from the same inputs and seed (the view they are
  /// drawn on is the scene camera's; the interior, if any, is kept).
  static ReflectiveSurface draw(const core::geometry::DepthImage& ideal,
                                const std::vector<std::int32_t>& object_id, int target_id,
                                const core::geometry::PinholeCamera& camera,
                                const Eigen::Isometry3d& T_cam_object,
                                const ReflectiveConfig& config, std::uint64_t seed,
                                const std::function<bool(const Eigen::Vector3d&)>& interior = {});
  bool empty() const { return impl_ == nullptr; }
  /// Applies the patches to a view of the object (its ideal depth `ideal`, its pixels
  /// `object_id == target_id`, T_cam_object where the object is in that view); `measured` is
  /// changed in place, holes and outliers drawn from the surface's seed and `view` (a view
  /// number: the same number, the same draws). Returns the affected pixels.
  std::size_t apply(core::geometry::DepthImage& measured, const core::geometry::DepthImage& ideal,
                    const std::vector<std::int32_t>& object_id, int target_id,
                    const core::geometry::PinholeCamera& camera,
                    const Eigen::Isometry3d& T_cam_object, std::uint64_t view) const;

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

/// The reflective patches of apply_reflective_patches with the same inputs and seed, as a
/// region on the object's surface (object frame): 0 outside, 1 where the patch loses the
/// projected pattern, 2 where it mirrors the projector into the camera (saturation). The stereo
/// sensor renders them into its infrared images.
std::function<int(const Eigen::Vector3d&)> reflective_region(
    const core::geometry::DepthImage& ideal, const std::vector<std::int32_t>& object_id,
    int target_id, const core::geometry::PinholeCamera& camera,
    const Eigen::Isometry3d& T_cam_object, const ReflectiveConfig& config, std::uint64_t seed);

/// The paper's augmentation: randomly shaped patches of the points translated by random
/// vectors. Returns the number of moved points.
std::size_t shift_point_patches(std::vector<Eigen::Vector3d>& points,
                                const ReflectiveConfig& config, std::uint64_t seed);

}  // namespace posetriage::sim
