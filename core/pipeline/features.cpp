#include "core/pipeline/features.hpp"

#include <algorithm>
#include <cmath>

#include "core/geometry/sampling.hpp"

namespace posetriage::core::pipeline {

const std::array<const char*, kDetectorFeatures> kDetectorFeatureNames{
    "fitness_1", "fitness_2", "rmse_inlier", "d_model_scene", "d_scene_model", "dt_x", "dt_y",
    "dt_z",      "r11",       "r21",         "r31",           "r12",           "r22",  "r32"};

const char* const kCloudNormalisation =
    "scene cloud in the camera frame, the first N points of the stored farthest-point order, "
    "centred on their "
    "centroid and scaled so that the farthest point lies at radius 1";

DetectorFeatures detector_features(const AlignmentMetrics& metrics, const Eigen::Isometry3d& T_icp,
                                   const Eigen::Isometry3d& T_init) {
  const Eigen::Isometry3d correction = T_icp * T_init.inverse();
  DetectorFeatures f{};
  const double m[5] = {metrics.fitness_1, metrics.fitness_2, metrics.rmse_inlier,
                       metrics.d_model_scene, metrics.d_scene_model};
  for (int k = 0; k < 5; ++k) f[static_cast<std::size_t>(k)] = static_cast<float>(m[k]);
  for (int k = 0; k < 3; ++k)
    f[static_cast<std::size_t>(5 + k)] = static_cast<float>(correction.translation()[k]);
  for (int c = 0; c < 2; ++c) {
    for (int r = 0; r < 3; ++r)
      f[static_cast<std::size_t>(8 + 3 * c + r)] = static_cast<float>(correction.linear()(r, c));
  }
  return f;
}

PointCloud target_cloud(const PointCloud& crop, const TargetCloudConfig& config,
                        std::size_t* kept) {
  const PointCloud dense =
      remove_isolated_points(crop, config.isolated_radius, config.isolated_neighbours);
  if (kept != nullptr) *kept = dense.size();
  return select(dense, farthest_point_sampling(dense.points, config.points));
}

void normalise_cloud(float* cloud, int points) {
  double c[3] = {0, 0, 0};
  for (int i = 0; i < points; ++i) {
    for (int k = 0; k < 3; ++k) c[k] += cloud[3 * i + k];
  }
  for (double& v : c) v /= points;
  double radius = 0.0;
  for (int i = 0; i < points; ++i) {
    double r2 = 0.0;
    for (int k = 0; k < 3; ++k) r2 += (cloud[3 * i + k] - c[k]) * (cloud[3 * i + k] - c[k]);
    radius = std::max(radius, r2);
  }
  const double scale = radius > 0.0 ? 1.0 / std::sqrt(radius) : 1.0;
  for (int i = 0; i < points; ++i) {
    for (int k = 0; k < 3; ++k)
      cloud[3 * i + k] = static_cast<float>((cloud[3 * i + k] - c[k]) * scale);
  }
}

std::vector<float> attributor_input(const PointCloud& cloud, int points) {
  if (cloud.empty() || points <= 0) return {};
  const std::vector<std::size_t> order =
      farthest_point_sampling(cloud.points, static_cast<std::size_t>(points));
  std::vector<float> x;
  x.reserve(static_cast<std::size_t>(points) * 3);
  for (int i = 0; i < points; ++i) {
    const Eigen::Vector3d& p = cloud.points[order[static_cast<std::size_t>(i) % order.size()]];
    for (int k = 0; k < 3; ++k) x.push_back(static_cast<float>(p[k]));
  }
  normalise_cloud(x.data(), points);
  return x;
}

}  // namespace posetriage::core::pipeline
