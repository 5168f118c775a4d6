#include "core/mitigation/mitigation.hpp"

#include <cmath>

#include "core/timing.hpp"

namespace posetriage::core::mitigation {

std::string_view to_string(StopReason reason) {
  switch (reason) {
    case StopReason::finished:
      return "finished";
    case StopReason::evaluations:
      return "evaluation budget";
    case StopReason::time:
      return "time budget";
    case StopReason::views:
      return "view budget";
    case StopReason::not_applicable:
      return "not applicable";
    case StopReason::failed:
      return "failed";
  }
  return "unknown";
}

namespace {

Eigen::Vector3d centroid(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) sum += p;
  return points.empty() ? sum : Eigen::Vector3d(sum / static_cast<double>(points.size()));
}

}  // namespace

std::optional<StopReason> budget_spent(const Budget& budget, int evaluations,
                                       std::chrono::steady_clock::time_point start) {
  if (budget.max_evaluations > 0 && evaluations >= budget.max_evaluations)
    return StopReason::evaluations;
  if (budget.max_seconds > 0.0 && ms_since(start) >= 1000.0 * budget.max_seconds)
    return StopReason::time;
  return std::nullopt;
}

double overlap_score(const metrics::AlignmentMetrics& metrics,
                     const std::vector<Eigen::Vector3d>& model,
                     const std::vector<Eigen::Vector3d>& scene,
                     const Eigen::Isometry3d& T_scene_model) {
  // Omega = F - RMSE_inlier where the aligned clouds overlap (paper Sec. III-C-2).
  if (metrics.fitness_1 > 0.0) return metrics.fitness_1 - metrics.rmse_inlier;
  // Omega_D- = -|| centroid(P_M,T) - centroid(P) || where they do not.
  return -(T_scene_model * centroid(model) - centroid(scene)).norm();
}

std::vector<Eigen::Isometry3d> centroid_starts(const Eigen::Vector3d& model_centroid,
                                               const std::vector<Eigen::Vector3d>& cloud,
                                               const Eigen::Matrix3d& R, const Eigen::Vector3d& up,
                                               int turns) {
  std::vector<Eigen::Isometry3d> starts;
  if (cloud.empty() || turns < 1) return starts;
  const Eigen::Vector3d c = centroid(cloud), axis = up.normalized();
  for (int k = 0; k < turns; ++k) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(2.0 * M_PI * k / turns, axis).toRotationMatrix() * R;
    T.translation() = c - T.linear() * model_centroid;
    starts.push_back(T);
  }
  return starts;
}

}  // namespace posetriage::core::mitigation
