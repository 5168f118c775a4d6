#pragma once

// What the learned stages see, computed one way for training data (the generator, the learning
// loaders) and for the live loop (the triage pipeline): the target cloud cut from a capture,
// the failure detector's features of an ICP estimate, and the attributor's normalised cloud.

#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/geometry/camera.hpp"
#include "core/geometry/point_cloud.hpp"
#include "core/metrics/alignment.hpp"

namespace posetriage::core::geometry {
class KdTree;
}

namespace posetriage::core::pipeline {

/// Every feature an ICP estimate offers the failure detector, in this order: F@1cm, F@2cm,
/// RMSE_inlier, D(P_M->P), D(P->P_M), the ICP correction T_icp * T_init^-1 (scene frame):
/// translation (m) and the first two columns of its rotation (the paper's 14); then the model's
/// diameter (m) and the lengths among them divided by it (RMSE_inlier, the two mean distances,
/// the correction's translation x, y, z). A detector takes the subset of its input kind.
constexpr int kDetectorFeatures = 21;
using DetectorFeatures = std::array<float, kDetectorFeatures>;
extern const std::array<const char*, kDetectorFeatures> kDetectorFeatureNames;

/// The features of an ICP run that started at T_init and ended at T_icp with `metrics`, on a
/// model of diameter `diameter` (m, > 0; the relative features are 0 otherwise).
DetectorFeatures detector_features(const metrics::AlignmentMetrics& metrics,
                                   const Eigen::Isometry3d& T_icp, const Eigen::Isometry3d& T_init,
                                   double diameter);

/// Which features a detector takes (recorded in its model file as `input`).
enum class DetectorInput {
  metrics,        ///< the paper's 14: metrics and correction, absolute (m)
  scale_free,     ///< the fitness shares, the lengths divided by the diameter, the rotation: 14
  metrics_scale,  ///< all 21: the paper's, the diameter and the relative lengths
};
std::string_view to_string(DetectorInput input);
/// The kind named `name`; nullopt for any other name.
std::optional<DetectorInput> detector_input_from_string(std::string_view name);
/// The kinds' names as a user reads them ("metrics, scale_free or metrics_scale").
extern const char* const kDetectorInputNames;
/// Positions into DetectorFeatures of the features `input` takes, in the order it takes them.
const std::vector<int>& detector_feature_indices(DetectorInput input);

/// How a workspace crop becomes the target cloud every stage works on.
struct TargetCloudConfig {
  std::size_t points = 2048;       ///< N: farthest point sampling to this many (all if fewer)
  double isolated_radius = 0.005;  ///< m: points with fewer than isolated_neighbours others
  int isolated_neighbours = 6;     ///<   this close are dropped first (flying pixels, speckle)
};

/// Drops isolated points, then keeps N in farthest-point order from the first point, so any
/// prefix of the result is itself a farthest point sample. `kept` (optional) gets the number of
/// points left after the first step.
geometry::PointCloud target_cloud(const geometry::PointCloud& crop, const TargetCloudConfig& config,
                                  std::size_t* kept = nullptr);
/// The same for a crop of a depth image whose points lie on their pixels' rays through `camera`
/// (crop_depth_to_region; `pixel[i]` is point i's pixel): the same points, the isolated ones
/// found through the image's pixel neighbourhoods. Without `kept`, only the points the sampling
/// is about to pick are tested first (geometry::farthest_non_isolated_points).
geometry::PointCloud target_cloud(const geometry::PointCloud& crop,
                                  const std::vector<std::uint32_t>& pixel,
                                  const geometry::PinholeCamera& camera,
                                  const TargetCloudConfig& config, std::size_t* kept = nullptr);

/// How attributor inputs are prepared, for model files and reports.
extern const char* const kCloudNormalisation;

/// Centres `cloud` (points x 3 floats) on its centroid and scales it into the unit sphere.
void normalise_cloud(float* cloud, int points);

/// What the attributor takes per point (recorded in its model file as `input`).
enum class AttributorInput {
  cloud,           ///< the paper's: x, y, z of the normalised scene cloud
  cloud_residual,  ///< x, y, z, then the point's residual to the model placed at the estimate
};
std::string_view to_string(AttributorInput input);
/// The kind named `name` ("cloud", "cloud_residual"); nullopt for any other name.
std::optional<AttributorInput> attributor_input_from_string(std::string_view name);
/// Floats per point of `input`: 3 or 4.
int attributor_channels(AttributorInput input);
/// The kinds' names as a user reads them ("cloud or cloud_residual").
extern const char* const kAttributorInputNames;

/// Residuals above this share of the object's diameter are clipped to it (a point that far from
/// the model says "off" whatever its distance).
constexpr double kResidualClip = 0.25;

/// How the residual channel is computed, for model files and reports.
extern const char* const kResidualNormalisation;

/// The target's model as the estimate places it: what the residual channel needs.
struct ModelPlacement {
  const geometry::KdTree* model = nullptr;  ///< model cloud P_M, object frame, m
  Eigen::Isometry3d T_scene_model = Eigen::Isometry3d::Identity();  ///< the estimate judged
  double diameter = 0.0;  ///< m, geometry::point_set_diameter of P_M (> 0)
};

/// r_i = min(min_{p_m in P_M} ||T_scene_model^-1 p_i - p_m|| / diameter,
/// kResidualClip) for every scene point p_i (scene frame, m). Unitless, in [0, kResidualClip].
std::vector<float> model_residuals(const std::vector<Eigen::Vector3d>& scene_points,
                                   const ModelPlacement& placement);

/// The attributor's input from scene points already in attributor order (the first N of the
/// farthest-point order; scene frame, m): per point x, y, z normalised (normalise_cloud), then for
/// cloud_residual the model residual; points x attributor_channels(input) floats. `placement` is
/// required for cloud_residual (asserted) and ignored for cloud. Training and the live loop both
/// come here.
std::vector<float> attributor_features(const std::vector<Eigen::Vector3d>& ordered,
                                       AttributorInput input, const ModelPlacement* placement);

/// The attributor's input from a scene cloud: the first `points` of its farthest-point order
/// (from its first point), as attributor_features. Fewer points than asked are repeated
/// cyclically (the network takes a fixed size). Empty for an empty cloud.
std::vector<float> attributor_input(const geometry::PointCloud& cloud, int points,
                                    AttributorInput input = AttributorInput::cloud,
                                    const ModelPlacement* placement = nullptr);

}  // namespace posetriage::core::pipeline
