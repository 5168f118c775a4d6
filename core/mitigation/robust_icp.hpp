#pragma once

// A mitigation for structural sensor noise that needs no prior near the truth and has no learned
// part. ICP runs from the estimate and the hypothesis (optionally from data-seeded starts), each
// annealed through shrinking correspondence distances, and the result that explains most of the
// scene cloud within a tight distance wins (maximum consensus). With the scene camera, the pose
// is then searched for agreement in the image: reflective surfaces move depths along the viewing
// rays, which leaves the object's silhouette where it was, and the object rests on the table.
// With a movable camera, views from other directions join the search: each camera's reflections
// lie along its own rays, so the silhouettes of all views agree only at the object's pose.
// Unlike the learned reconstruction it is not conditioned on the model placed by a prior, and it
// judges nothing on a cloud of its own making: the result is scored on the cloud as captured.

#include <string_view>
#include <vector>

#include "core/mitigation/mitigation.hpp"

namespace posetriage::core::mitigation {

struct RobustIcpConfig {
  /// m, max correspondence distances of the annealing stages, in order (each one ICP run of
  /// at most stage_iterations; strictly decreasing, > 0).
  std::vector<double> schedule{0.03, 0.015, 0.008, 0.005};
  int stage_iterations = 30;  ///< ICP iterations per stage (>= 1)
  /// Starts besides the estimate and the hypothesis: the model centroid on the scene cloud's
  /// centroid (pushed away from the camera along its ray by each of depth_offsets times the
  /// model's mean radius), under the estimate's and the hypothesis's rotation turned about the
  /// table normal by every 360 / yaw_starts degrees (0: no such starts; the default, as these
  /// starts did worse on the noise scenes measured, docs/mitigations.md).
  int yaw_starts = 0;
  std::vector<double> depth_offsets{0.0, 0.5};  ///< of the model's mean radius, >= 0
  /// m, a scene point is explained by a pose when its nearest model point is this near.
  double inlier_distance = 0.004;
  /// With the scene camera's intrinsics (Input::camera), the best pose of the ICP starts is
  /// then refined by agreement in the image, the cost of ImageAgreement: the share of image
  /// cells (cell_pixels square) that the model's projection and the scene cloud's do not share
  /// (1 - IoU; both closed by one cell, so a sampled cloud's gaps do not count; displacements
  /// along the viewing rays leave it unchanged), plus depth_weight x the mean depth difference of
  /// the scene points to the model's nearest projected point in their cell (capped at depth_cap,
  /// divided by it), plus support_weight x the lowest model point's distance from the table.
  /// Derivative-free search (Nelder-Mead) from the best ICP pose, the estimate and the
  /// hypothesis, image_evaluations cost evaluations each and image_restarts more from each
  /// result while they improve (image_evaluations 0: no image phase). Its estimate is final:
  /// Result::refit is false, since ICP on the captured cloud would pull it back.
  int image_evaluations = 400;
  int image_restarts = 2;  ///< further searches from each search's result (a fresh simplex)
  int cell_pixels = 4;
  double depth_cap = 0.015;   ///< m
  double depth_weight = 0.0;  ///< of the depth term (0, the default: the silhouette alone)
  /// Of the support term: the lowest model point's distance from the table (Input::support;
  /// without one, no such term), capped at support_cap and divided by it (0: no such term).
  double support_weight = 0.5;
  double support_cap = 0.01;  ///< m
  /// Reported failed (estimate unchanged) when the best pose explains less than this share
  /// of the scene points (0: never).
  double min_consensus = 0.0;
  /// With a movable camera (a ViewSource), the camera (Input::camera) and the table
  /// (Input::support): after the image phase, capture this many views of the target from other
  /// directions and search the pose again for agreement in all images at once (0: none). A
  /// reflective surface displaces depth along each camera's own rays, so the silhouettes of
  /// several views pin down what one view's cannot (its depth, the turns that keep an outline).
  int views = 3;
  /// deg, where the views are asked for, in order until `views` are captured: turns about the
  /// table normal through the target, from the input camera's direction.
  std::vector<double> view_azimuths{60.0, -60.0, 100.0, -100.0, 30.0, -30.0, 140.0, -140.0};
  double view_elevation = 50.0;  ///< deg above the table, seen from the target (in [10, 80])
  double view_distance = 0.4;    ///< m from the target's centre
  /// m, a view keeps the points whose rays pass this near the target's bounding sphere (at the
  /// pose found) and lie within view_depth_slack of it along the ray, off the table.
  double view_margin = 0.015;
  double view_depth_slack = 0.1;   ///< m, reflective displacements reach this far along a ray
  double table_clearance = 0.006;  ///< m, points this near the table plane are the table's
};

/// Throws core::InputError("robust_icp.<key>", ...) for the first value out of range.
void validate(const RobustIcpConfig& config);

/// The share of `scene` points (scene frame) whose nearest model point (exact, kd-tree) under
/// T_scene_model lies within `distance`; 0 for an empty scene.
double consensus(const registration::ModelIndex& model, const std::vector<Eigen::Vector3d>& scene,
                 const Eigen::Isometry3d& T_scene_model, double distance);

/// The image phase's cost of a pose (see RobustIcpConfig), in [0, 2]: lower agrees better.
class ImageAgreement {
 public:
  ImageAgreement(const geometry::PinholeCamera& camera, const std::vector<Eigen::Vector3d>& scene,
                 const std::vector<Eigen::Vector3d>& model, int cell_pixels, double depth_cap,
                 double depth_weight = 1.0);
  double cost(const Eigen::Isometry3d& T_scene_model) const;
  /// Adds weight x min(|lowest model point's height|, cap) / cap: the object resting on the
  /// plane of points p with up . p + offset = 0.
  void set_support(const Eigen::Vector3d& up, double offset, double cap, double weight) {
    up_ = up;
    offset_ = offset;
    support_cap_ = cap;
    support_weight_ = weight;
  }

 private:
  geometry::PinholeCamera camera_;
  const std::vector<Eigen::Vector3d>& model_;
  int cell_ = 1, columns_ = 0, rows_ = 0;
  double depth_cap_ = 0.0, depth_weight_ = 1.0;
  Eigen::Vector3d up_ = Eigen::Vector3d::UnitZ();
  double offset_ = 0.0, support_cap_ = 0.01, support_weight_ = 0.0;
  std::vector<char> observed_;  // per cell: a scene point projects into it
  std::size_t observed_cells_ = 0;
  std::vector<int> scene_cell_;  // per scene point: its cell (-1 outside the image)
  std::vector<double> scene_depth_;
  mutable std::vector<unsigned> stamp_;  // per cell: the evaluation that last wrote front_
  mutable std::vector<double> front_;    // per cell: nearest depth of the model's projection
  mutable unsigned epoch_ = 0;
  mutable std::vector<char> mask_, grown_;  // the projection's cells and their dilation
  int cell_of(const Eigen::Vector3d& p) const;
};

class ViewSource;

class RobustIcp : public Mitigation {
 public:
  /// Validates `config` (throws core::InputError). `views` (may be null: no views taken) is the
  /// movable camera of RobustIcpConfig::views; it must outlive the mitigation.
  explicit RobustIcp(const RobustIcpConfig& config = {}, ViewSource* views = nullptr);
  std::string_view name() const override { return "robust_icp"; }
  ErrorCase source() const override { return ErrorCase::noise; }
  /// One evaluation per start (its annealed ICP runs). Starts run in order (the estimate first,
  /// then the hypothesis, then the data's) until the budget's evaluations or time; the best
  /// consensus wins, and the incoming estimate is kept unless a start beats it. If the budget
  /// let every start run and the input has the camera, the image phase follows (one evaluation
  /// per search start, its restarts included) and its pose is the result, with refit false.
  /// Then, with a view source, config().views, the support plane and views left in the budget
  /// (Budget::max_views), the views are captured (Result::views counts them) and the pose is
  /// searched for agreement in every image from the image phase's pose, the best ICP start, the
  /// estimate and the hypothesis; Result::scene stays the input's cloud (scene_is_input_view).
  /// Result::scene is the input's cloud; `score` the result's consensus; `icp` the best ICP
  /// start's run. not_applicable for a scene with fewer than 10 finite points.
  Result run(const Input& input, const Budget& budget) override;

  const RobustIcpConfig& config() const { return config_; }

 private:
  RobustIcpConfig config_;
  ViewSource* views_ = nullptr;
};

}  // namespace posetriage::core::mitigation
