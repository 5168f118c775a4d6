#pragma once

// A mitigation for structural sensor noise that needs no prior near the truth: ICP from several
// starts seeded by the data, each annealed through shrinking correspondence distances so that
// displaced and shifted patches fall out of the fit, and the result that explains most of the
// scene cloud within a tight distance wins (maximum consensus). Unlike the learned
// reconstruction it is not conditioned on the model placed by a prior, and it judges nothing
// on a cloud of its own making: the result is scored on the scene cloud as captured.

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
  /// then refined by agreement in the image: the share of image cells (cell_pixels square) the
  /// model's projection and the scene cloud's do not share (1 - IoU: displacements along the
  /// viewing rays leave it unchanged), plus the mean depth difference of the scene points to
  /// the model's nearest projected point in their cell, capped at depth_cap and divided by it.
  /// Derivative-free search (Nelder-Mead) from the best ICP pose, the estimate and the
  /// hypothesis, image_evaluations cost evaluations each (0: no image phase).
  int image_evaluations = 400;
  int cell_pixels = 6;
  double depth_cap = 0.015;  ///< m
  /// Reported failed (estimate unchanged) when the best pose explains less than this share
  /// of the scene points (0: never).
  double min_consensus = 0.0;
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
                 const std::vector<Eigen::Vector3d>& model, int cell_pixels, double depth_cap);
  double cost(const Eigen::Isometry3d& T_scene_model) const;

 private:
  geometry::PinholeCamera camera_;
  const std::vector<Eigen::Vector3d>& model_;
  int cell_ = 1, columns_ = 0, rows_ = 0;
  double depth_cap_ = 0.0;
  std::vector<char> observed_;  // per cell: a scene point projects into it
  std::size_t observed_cells_ = 0;
  std::vector<int> scene_cell_;  // per scene point: its cell (-1 outside the image)
  std::vector<double> scene_depth_;
  mutable std::vector<unsigned> stamp_;  // per cell: the evaluation that last wrote front_
  mutable std::vector<double> front_;    // per cell: nearest depth of the model's projection
  mutable unsigned epoch_ = 0;
  int cell_of(const Eigen::Vector3d& p) const;
};

class RobustIcp : public Mitigation {
 public:
  /// Validates `config` (throws core::InputError).
  explicit RobustIcp(const RobustIcpConfig& config = {});
  std::string_view name() const override { return "robust_icp"; }
  ErrorCase source() const override { return ErrorCase::noise; }
  /// One evaluation per start (its annealed ICP runs). Starts run in order (the estimate first,
  /// then the hypothesis, then the data's) until the budget's evaluations or time; the best
  /// consensus wins, and the incoming estimate is kept unless a start beats it. Result::scene is
  /// the input's cloud; `score` the winner's consensus. not_applicable for a scene with fewer
  /// than 10 finite points.
  Result run(const Input& input, const Budget& budget) override;

  const RobustIcpConfig& config() const { return config_; }

 private:
  RobustIcpConfig config_;
};

}  // namespace posetriage::core::mitigation
