#pragma once

// Next-best-view, the mitigation for occlusion (paper Sec. III-C-3): plan a wrist-camera view
// around the target that the occluders do not block (the TGV velocity field or the discrete
// ray-casting baseline), move there, capture, cut the target's points and run ICP again.

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/geometry/point_cloud.hpp"
#include "core/mitigation/mitigation.hpp"
#include "core/mitigation/view_field.hpp"

namespace posetriage::core::mitigation {

/// One capture from a new viewpoint.
struct View {
  geometry::PointCloud points_world;  ///< everything the camera measured, world frame, m
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();  ///< where it was taken (OpenCV)
  /// The capturing camera's intrinsics, when the source knows them (every point was seen by it).
  std::optional<geometry::PinholeCamera> camera;
};

/// What asking for a view gave: the view, or why there is none (unreachable, collision, ...).
struct ViewAttempt {
  std::optional<View> view;
  std::string reason;  ///< empty when `view` is set
};

/// A camera that can be moved to a pose and capture there (the robot's wrist camera, a fake in
/// tests). Core only sees this interface.
class ViewSource {
 public:
  virtual ~ViewSource() = default;
  /// Where the movable camera is now (world, OpenCV convention).
  virtual Eigen::Isometry3d current_view() = 0;
  /// Moves the camera to T_world_cam (the source may turn it about its optical axis to reach
  /// it; the reached pose is in the view) and captures; no view when it cannot get there.
  virtual ViewAttempt capture_from(const Eigen::Isometry3d& T_world_cam) = 0;
};

/// How the next view is chosen.
enum class ViewPlanner {
  field,     ///< TGV-Planner: integrate the velocity field on the hemisphere until it stagnates
  discrete,  ///< baseline: the candidate view with the largest expected visible fraction
};

std::string_view to_string(ViewPlanner planner);
std::optional<ViewPlanner> view_planner_from_string(std::string_view name);

/// Next-best-view settings.
struct NextBestViewConfig {
  ViewPlanner planner = ViewPlanner::field;
  int max_views = 2;     ///< captures at most (and at most Budget::max_views)
  int max_attempts = 8;  ///< view poses asked for per capture (unreachable ones are skipped)
  bool fuse = false;     ///< true: add the new target points to the input's; false: replace them
  double crop_margin = 0.02;       ///< m, new target points lie within the model's sphere plus this
  double table_clearance = 0.008;  ///< m, and at least this high above the table
  double occluder_depth = 0.03;    ///< m, an occluder's assumed solid depth behind its seen surface
  double occluder_margin = 0.005;  ///< m, points this close to an occluder's solid are dropped
  int min_points = 100;            ///< a new view with fewer target points is not used
  double path_spacing = 0.05;      ///< m, fallback views (along the field's path, or the next
                                   ///< candidates) are this far apart
  /// ICP on a new view also starts from Input::T_scene_model_init (the first ICP's hypothesis);
  /// the better fit of the new cloud wins.
  bool restart_from_hypothesis = true;
  /// ICP on a new view also starts from its own data: the model centroid on the new cloud's
  /// centroid with the estimate's rotation, turned about the table normal into this many starts
  /// (0: none); the best fit by the overlap objective wins.
  int centroid_starts = 0;
  /// With no occluder in front of the estimate in the input's view, look for them in front of
  /// the target at the hypothesis (an estimate pulled onto the occluder has none in front of it);
  /// if some are found, the first view is planned and cut about the hypothesis. Also: a first
  /// view whose cut about the estimate holds fewer than min_points is cut once more about the
  /// hypothesis (a small target can lie outside the cut about an estimate on the occluder).
  bool occluders_at_hypothesis = true;
  /// Crop and ICP rounds per view: each re-finds the occluders around the improved estimate.
  int refine_rounds = 3;
  /// m, then ICP again on the new points within each of these distances of the model at the
  /// estimate, in turn (occluder remnants near the target stop pulling); empty: no trimming.
  std::vector<double> trim_distances{0.02, 0.01};
  OccluderConfig occluders;
  ViewFieldConfig field;
  DiscreteViewConfig discrete;
};

/// Moves the camera to a less occluded view and re-estimates there. The observation it plans on
/// is Input::full_scene (else Input::scene), taken by the camera at Input::T_world_scene; the
/// table (normal Input::up_scene) is the most populated layer of that cloud below the target
/// (else the plane through the lowest model point at the estimate).
///
/// Per view: occluders between the last camera and the target (none: done; none in the input's
/// view: not_applicable); the field is integrated from the last camera's position projected onto
/// the hemisphere (every occluder seen so far as sources), or the discrete candidates are ranked
/// against all observations; planned poses are asked for best first, unreachable ones skipped.
/// The new views' points near the estimate, minus the solids of the occluders found in the
/// input's view, are the new target cloud; ICP runs on it (see restart_from_hypothesis,
/// trim_distances), and refine_rounds times the occluders are found again around the improved
/// estimate and the cloud is cut again. Solids come from the input's view only: with a poor
/// estimate a new view's own target points could pass for occluders.
///
/// Estimate choice: the new view is the better evidence (the old cloud is the occluded one,
/// with occluder points in it), so the final estimate and the input's are both scored with the
/// overlap objective against the *new* target cloud and the better one is returned; Result::scene
/// is the new cloud as the last ICP saw it (trimmed, see trim_distances) either way. Without a
/// usable new view the input's estimate and cloud come back.
class NextBestView : public Mitigation {
 public:
  explicit NextBestView(ViewSource& source, NextBestViewConfig config = {});

  std::string_view name() const override { return "next_best_view"; }
  ErrorCase source() const override { return ErrorCase::occlusion; }
  Result run(const Input& input, const Budget& budget) override;

  const NextBestViewConfig& config() const { return config_; }

 private:
  ViewSource& source_;
  NextBestViewConfig config_;
};

/// The target's points of `view_world` (m, world): within `target.radius + crop_margin` of its
/// centre, `table_clearance` above the table and outside every `solids` box grown by
/// `occluder_margin`.
std::vector<Eigen::Vector3d> target_points(const std::vector<Eigen::Vector3d>& view_world,
                                           const TargetRegion& target,
                                           const std::vector<Occluder>& solids,
                                           const NextBestViewConfig& config);

}  // namespace posetriage::core::mitigation
