#pragma once

// What the learned stages see, computed one way for training data (the generator, the learning
// loaders) and for the live loop (the triage pipeline): the target cloud cut from a capture,
// the failure detector's features of an ICP estimate, and the attributor's normalised cloud.

#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <vector>

#include "core/geometry/point_cloud.hpp"
#include "core/metrics/alignment.hpp"

namespace posetriage::core::pipeline {

/// F@1cm, F@2cm, RMSE_inlier, D(P_M->P), D(P->P_M), then the ICP correction
/// T_icp * T_init^-1 (scene frame): translation (m) and the first two columns of its rotation.
constexpr int kDetectorFeatures = 14;
using DetectorFeatures = std::array<float, kDetectorFeatures>;
extern const std::array<const char*, kDetectorFeatures> kDetectorFeatureNames;

/// The features of an ICP run that started at T_init and ended at T_icp with `metrics`.
DetectorFeatures detector_features(const AlignmentMetrics& metrics, const Eigen::Isometry3d& T_icp,
                                   const Eigen::Isometry3d& T_init);

/// How a workspace crop becomes the target cloud every stage works on.
struct TargetCloudConfig {
  std::size_t points = 2048;       ///< N: farthest point sampling to this many (all if fewer)
  double isolated_radius = 0.005;  ///< m: points with fewer than isolated_neighbours others
  int isolated_neighbours = 6;     ///<   this close are dropped first (flying pixels, speckle)
};

/// Drops isolated points, then keeps N in farthest-point order from the first point, so any
/// prefix of the result is itself a farthest point sample. `kept` (optional) gets the number of
/// points left after the first step.
PointCloud target_cloud(const PointCloud& crop, const TargetCloudConfig& config,
                        std::size_t* kept = nullptr);

/// How attributor inputs are prepared, for model files and reports.
extern const char* const kCloudNormalisation;

/// Centres `cloud` (points x 3 floats) on its centroid and scales it into the unit sphere.
void normalise_cloud(float* cloud, int points);

/// The attributor's input from a scene cloud: the first `points` of its farthest-point order
/// (from its first point), normalised, as points x 3 floats. Fewer points than asked are
/// repeated cyclically (the network takes a fixed size). Empty for an empty cloud.
std::vector<float> attributor_input(const PointCloud& cloud, int points);

}  // namespace posetriage::core::pipeline
