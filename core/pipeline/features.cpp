#include "core/pipeline/features.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <optional>

#include "core/geometry/kdtree.hpp"
#include "core/geometry/sampling.hpp"

namespace posetriage::core::pipeline {

const std::array<const char*, kDetectorFeatures> kDetectorFeatureNames{"fitness_1",
                                                                       "fitness_2",
                                                                       "rmse_inlier",
                                                                       "d_model_scene",
                                                                       "d_scene_model",
                                                                       "dt_x",
                                                                       "dt_y",
                                                                       "dt_z",
                                                                       "r11",
                                                                       "r21",
                                                                       "r31",
                                                                       "r12",
                                                                       "r22",
                                                                       "r32",
                                                                       "diameter",
                                                                       "rmse_inlier_rel",
                                                                       "d_model_scene_rel",
                                                                       "d_scene_model_rel",
                                                                       "dt_x_rel",
                                                                       "dt_y_rel",
                                                                       "dt_z_rel"};

const char* const kCloudNormalisation =
    "scene cloud in the camera frame, the first N points of the stored farthest-point order, "
    "centred on their "
    "centroid and scaled so that the farthest point lies at radius 1";

DetectorFeatures detector_features(const metrics::AlignmentMetrics& metrics,
                                   const Eigen::Isometry3d& T_icp, const Eigen::Isometry3d& T_init,
                                   double diameter) {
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
  f[14] = static_cast<float>(diameter);
  const double scale = diameter > 0.0 ? 1.0 / diameter : 0.0;
  for (int k = 0; k < 3; ++k)
    f[static_cast<std::size_t>(15 + k)] = static_cast<float>(m[2 + k] * scale);
  for (int k = 0; k < 3; ++k) {
    f[static_cast<std::size_t>(18 + k)] = static_cast<float>(correction.translation()[k] * scale);
  }
  return f;
}

std::string_view to_string(DetectorInput input) {
  switch (input) {
    case DetectorInput::metrics:
      return "metrics";
    case DetectorInput::scale_free:
      return "scale_free";
    case DetectorInput::metrics_scale:
      break;
  }
  return "metrics_scale";
}

std::optional<DetectorInput> detector_input_from_string(std::string_view name) {
  if (name == "metrics") return DetectorInput::metrics;
  if (name == "scale_free") return DetectorInput::scale_free;
  if (name == "metrics_scale") return DetectorInput::metrics_scale;
  return std::nullopt;
}

const char* const kDetectorInputNames = "metrics, scale_free or metrics_scale";

const std::vector<int>& detector_feature_indices(DetectorInput input) {
  static const std::vector<int> metrics{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13};
  static const std::vector<int> scale_free{0, 1, 15, 16, 17, 18, 19, 20, 8, 9, 10, 11, 12, 13};
  static const std::vector<int> all = [] {
    std::vector<int> v(kDetectorFeatures);
    for (int k = 0; k < kDetectorFeatures; ++k) v[static_cast<std::size_t>(k)] = k;
    return v;
  }();
  switch (input) {
    case DetectorInput::metrics:
      return metrics;
    case DetectorInput::scale_free:
      return scale_free;
    case DetectorInput::metrics_scale:
      break;
  }
  return all;
}

namespace {

// The second step of target_cloud, after the isolated points are gone.
geometry::PointCloud farthest_points(const geometry::PointCloud& dense,
                                     const TargetCloudConfig& config, std::size_t* kept) {
  if (kept != nullptr) *kept = dense.size();
  return select(dense, geometry::farthest_point_sampling(dense.points, config.points));
}

}  // namespace

geometry::PointCloud target_cloud(const geometry::PointCloud& crop, const TargetCloudConfig& config,
                                  std::size_t* kept) {
  return farthest_points(
      geometry::remove_isolated_points(crop, config.isolated_radius, config.isolated_neighbours),
      config, kept);
}

geometry::PointCloud target_cloud(const geometry::PointCloud& crop,
                                  const std::vector<std::uint32_t>& pixel,
                                  const geometry::PinholeCamera& camera,
                                  const TargetCloudConfig& config, std::size_t* kept) {
  if (kept == nullptr && crop.size() > config.points) {
    // Farthest point sampling picks N of the crop's points: the isolated-point test need not
    // run for every point before it (the same picks).
    const std::optional<std::vector<std::size_t>> picks = geometry::farthest_non_isolated_points(
        crop, pixel, camera, config.isolated_radius, config.isolated_neighbours, config.points);
    if (picks) return select(crop, *picks);
  }
  return farthest_points(
      geometry::remove_isolated_points(crop, pixel, camera, config.isolated_radius,
                                       config.isolated_neighbours),
      config, kept);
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

std::string_view to_string(AttributorInput input) {
  return input == AttributorInput::cloud ? "cloud" : "cloud_residual";
}

std::optional<AttributorInput> attributor_input_from_string(std::string_view name) {
  if (name == "cloud") return AttributorInput::cloud;
  if (name == "cloud_residual") return AttributorInput::cloud_residual;
  return std::nullopt;
}

int attributor_channels(AttributorInput input) { return input == AttributorInput::cloud ? 3 : 4; }

const char* const kAttributorInputNames = "cloud or cloud_residual";

const char* const kResidualNormalisation =
    "4th channel: each scene point's distance to the nearest point of the model cloud placed at "
    "the ICP estimate, divided by the model cloud's diameter, clipped at 0.25";

std::vector<float> model_residuals(const std::vector<Eigen::Vector3d>& scene_points,
                                   const ModelPlacement& placement) {
  assert(placement.model != nullptr && placement.model->size() > 0 && placement.diameter > 0.0 &&
         "model_residuals needs a model cloud and its diameter");
  // Scene points into the model frame, then the exact nearest model point of each.
  const Eigen::Isometry3d T_model_scene = placement.T_scene_model.inverse();
  std::vector<float> r;
  r.reserve(scene_points.size());
  for (const Eigen::Vector3d& p : scene_points) {
    const double d = std::sqrt(placement.model->nearest(T_model_scene * p).squared_distance);
    r.push_back(static_cast<float>(std::min(d / placement.diameter, kResidualClip)));
  }
  return r;
}

std::vector<float> attributor_features(const std::vector<Eigen::Vector3d>& ordered,
                                       AttributorInput input, const ModelPlacement* placement) {
  const int n = static_cast<int>(ordered.size());
  // x, y, z normalised into the unit sphere.
  std::vector<float> xyz;
  xyz.reserve(3 * ordered.size());
  for (const Eigen::Vector3d& p : ordered) {
    for (int k = 0; k < 3; ++k) xyz.push_back(static_cast<float>(p[k]));
  }
  normalise_cloud(xyz.data(), n);
  if (input == AttributorInput::cloud) return xyz;
  // Then each point's residual to the placed model, in the point's fourth float.
  assert(placement != nullptr && "cloud_residual needs the model placed at the estimate");
  const std::vector<float> r = model_residuals(ordered, *placement);
  std::vector<float> x;
  x.reserve(4 * ordered.size());
  for (int i = 0; i < n; ++i) {
    x.insert(x.end(), xyz.begin() + 3 * i, xyz.begin() + 3 * i + 3);
    x.push_back(r[static_cast<std::size_t>(i)]);
  }
  return x;
}

std::vector<float> attributor_input(const geometry::PointCloud& cloud, int points,
                                    AttributorInput input, const ModelPlacement* placement) {
  if (cloud.empty() || points <= 0) return {};
  const std::vector<std::size_t> order =
      geometry::farthest_point_sampling(cloud.points, static_cast<std::size_t>(points));
  std::vector<Eigen::Vector3d> ordered;
  ordered.reserve(static_cast<std::size_t>(points));
  for (int i = 0; i < points; ++i)
    ordered.push_back(cloud.points[order[static_cast<std::size_t>(i) % order.size()]]);
  return attributor_features(ordered, input, placement);
}

}  // namespace posetriage::core::pipeline
