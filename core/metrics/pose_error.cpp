#include "core/metrics/pose_error.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "core/geometry/kdtree.hpp"
#include "core/geometry/point_cloud.hpp"
#include "core/geometry/pose.hpp"

namespace posetriage::core::metrics {

double add_error(const std::vector<Eigen::Vector3d>& model_points,
                 const Eigen::Isometry3d& T_estimate, const Eigen::Isometry3d& T_truth) {
  assert(!model_points.empty());
  double sum = 0.0;
  for (const auto& p : model_points) sum += (T_estimate * p - T_truth * p).norm();
  return sum / static_cast<double>(model_points.size());
}

double adds_error(const std::vector<Eigen::Vector3d>& model_points,
                  const Eigen::Isometry3d& T_estimate, const Eigen::Isometry3d& T_truth) {
  assert(!model_points.empty());
  // The truth-placed model in the model frame is the model itself: query the estimate-placed
  // points mapped back by T_truth^-1.
  const geometry::KdTree tree(model_points);
  const Eigen::Isometry3d T_model_estimate = T_truth.inverse() * T_estimate;
  double sum = 0.0;
  for (const auto& p : model_points)
    sum += std::sqrt(tree.nearest(T_model_estimate * p).squared_distance);
  return sum / static_cast<double>(model_points.size());
}

double rotation_error(const Eigen::Isometry3d& T_estimate, const Eigen::Isometry3d& T_truth) {
  return geometry::rotation_angle_between(T_estimate.linear(), T_truth.linear());
}

double translation_error(const Eigen::Isometry3d& T_estimate, const Eigen::Isometry3d& T_truth) {
  return (T_estimate.translation() - T_truth.translation()).norm();
}

double error_auc(const std::vector<double>& errors, double max_threshold) {
  assert(max_threshold > 0.0);
  if (errors.empty()) return 0.0;
  // Each error e contributes the length of thresholds [e, max] at which it counts as correct.
  double area = 0.0;
  for (double e : errors)
    area += std::max(0.0, max_threshold - (std::isnan(e) ? max_threshold : e));
  return area / (max_threshold * static_cast<double>(errors.size()));
}

}  // namespace posetriage::core::metrics
