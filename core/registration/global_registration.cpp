#include "core/registration/global_registration.hpp"

#include <pcl/features/fpfh.h>
#include <pcl/features/normal_3d.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/sample_consensus_prerejective.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "core/error.hpp"
#include "core/geometry/sampling.hpp"
#include "core/timing.hpp"

namespace posetriage::core::registration {

std::string_view to_string(GlobalRegistrationStatus status) {
  switch (status) {
    case GlobalRegistrationStatus::found:
      return "found";
    case GlobalRegistrationStatus::too_few_points:
      return "too_few_points";
    case GlobalRegistrationStatus::no_features:
      return "no_features";
    case GlobalRegistrationStatus::no_hypothesis:
      return "no_hypothesis";
  }
  return "unknown";
}

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Normals = pcl::PointCloud<pcl::Normal>;
using Features = pcl::PointCloud<pcl::FPFHSignature33>;
using Tree = pcl::search::KdTree<pcl::PointXYZ>;
using Clock = std::chrono::steady_clock;

// Range checks: every message names the field and the value.
template <typename T>
std::string got(T value) {
  std::ostringstream os;
  os << "got " << value;
  return os.str();
}

void require(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw InputError("GlobalRegistrationConfig." + field, what);
}

void require_positive(double value, const std::string& field) {
  require(std::isfinite(value) && value > 0.0, field, "must be finite and > 0, " + got(value));
}

void require_non_negative(double value, const std::string& field) {
  require(std::isfinite(value) && value >= 0.0, field, "must be finite and >= 0, " + got(value));
}

// One described point set: PCL points with one FPFH descriptor each.
struct Described {
  Cloud::Ptr points{new Cloud};
  Features::Ptr features{new Features};
};

Cloud::Ptr to_pcl(const geometry::PointCloud& cloud) {
  Cloud::Ptr out(new Cloud);
  out->reserve(cloud.size());
  for (const Eigen::Vector3d& p : cloud.points) {
    out->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                 static_cast<float>(p.z())));
  }
  return out;
}

// PCA normals within `radius`, each turned to face `viewpoint`; NaN where fewer than three
// neighbours.
Normals::Ptr estimate_normals(const Cloud::Ptr& cloud, double radius,
                              const Eigen::Vector3f& viewpoint) {
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> estimation;
  estimation.setInputCloud(cloud);
  estimation.setSearchMethod(Tree::Ptr(new Tree));
  estimation.setRadiusSearch(radius);
  estimation.setViewPoint(viewpoint.x(), viewpoint.y(), viewpoint.z());
  Normals::Ptr normals(new Normals);
  estimation.compute(*normals);
  return normals;
}

bool finite_normal(const pcl::Normal& n) {
  return std::isfinite(n.normal_x) && std::isfinite(n.normal_y) && std::isfinite(n.normal_z);
}

// A descriptor is usable if it is finite and not empty (a point without neighbours sums to 0).
bool usable(const pcl::FPFHSignature33& f) {
  float sum = 0.0f;
  for (float v : f.histogram) {
    if (!std::isfinite(v)) return false;
    sum += v;
  }
  return sum > 0.0f;
}

// FPFH descriptors of the points with a finite normal; keeps the points whose descriptor is
// usable.
Described describe(const Cloud& cloud, const Normals& normals, double feature_radius) {
  Cloud::Ptr points(new Cloud);
  Normals::Ptr kept_normals(new Normals);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!finite_normal(normals[i])) continue;
    points->push_back(cloud[i]);
    kept_normals->push_back(normals[i]);
  }
  Described out;
  if (points->empty()) return out;

  pcl::FPFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::FPFHSignature33> estimation;
  estimation.setInputCloud(points);
  estimation.setInputNormals(kept_normals);
  estimation.setSearchMethod(Tree::Ptr(new Tree));
  estimation.setRadiusSearch(feature_radius);
  Features features;
  estimation.compute(features);

  for (std::size_t i = 0; i < points->size(); ++i) {
    if (!usable(features[i])) continue;
    out.points->push_back((*points)[i]);
    out.features->push_back(features[i]);
  }
  return out;
}

}  // namespace

void validate(const GlobalRegistrationConfig& c) {
  require_positive(c.voxel_size, "voxel_size");
  require_positive(c.normal_radius, "normal_radius");
  require_positive(c.feature_radius, "feature_radius");
  require(c.max_iterations > 0, "max_iterations", "must be > 0, " + got(c.max_iterations));
  require(c.samples >= 3, "samples", "must be >= 3, " + got(c.samples));
  require(c.correspondence_randomness >= 1, "correspondence_randomness",
          "must be >= 1, " + got(c.correspondence_randomness));
  require(std::isfinite(c.similarity_threshold) && c.similarity_threshold >= 0.0 &&
              c.similarity_threshold < 1.0,
          "similarity_threshold", "must be in [0, 1), " + got(c.similarity_threshold));
  require_positive(c.max_correspondence_distance, "max_correspondence_distance");
  require(std::isfinite(c.inlier_fraction) && c.inlier_fraction >= 0.0 && c.inlier_fraction <= 1.0,
          "inlier_fraction", "must be in [0, 1], " + got(c.inlier_fraction));
  require(c.min_scene_points >= static_cast<std::size_t>(c.samples), "min_scene_points",
          "must be >= samples (" + std::to_string(c.samples) + "), " + got(c.min_scene_points));
  // The refinement's ICP settings.
  require_positive(c.refine.max_correspondence_distance, "refine.max_correspondence_distance");
  require(c.refine.max_iterations >= 0, "refine.max_iterations",
          "must be >= 0, " + got(c.refine.max_iterations));
  require_non_negative(c.refine.translation_tolerance, "refine.translation_tolerance");
  require_non_negative(c.refine.rotation_tolerance, "refine.rotation_tolerance");
  require_non_negative(c.refine.relative_rmse_tolerance, "refine.relative_rmse_tolerance");
  require_non_negative(c.refine.voxel_size, "refine.voxel_size");
  require(c.refine.min_correspondences >= 3, "refine.min_correspondences",
          "must be >= 3, " + got(c.refine.min_correspondences));
}

struct GlobalRegistration::Model {
  Described described;       // downsampled model points with descriptors, object frame
  Tree::Ptr tree{new Tree};  // over described.points, reused by every RANSAC run
};

namespace {

// The model points (finite ones, checked) before ModelIndex takes them.
std::vector<Eigen::Vector3d> checked_model_points(const std::vector<Eigen::Vector3d>& points,
                                                  const std::vector<Eigen::Vector3d>& normals,
                                                  const GlobalRegistrationConfig& config) {
  validate(config);
  if (!normals.empty() && normals.size() != points.size()) {
    throw InputError("GlobalRegistration model_normals",
                     "expected none or one per model point (" + std::to_string(points.size()) +
                         "), got " + std::to_string(normals.size()));
  }
  const auto finite = std::count_if(points.begin(), points.end(),
                                    [](const Eigen::Vector3d& p) { return p.allFinite(); });
  if (finite < config.samples || finite != static_cast<std::ptrdiff_t>(points.size())) {
    throw InputError("GlobalRegistration model_points",
                     "need at least " + std::to_string(config.samples) +
                         " points, all finite; got " + std::to_string(points.size()) + " (" +
                         std::to_string(points.size() - finite) + " not finite)");
  }
  return points;
}

}  // namespace

GlobalRegistration::GlobalRegistration(const std::vector<Eigen::Vector3d>& model_points,
                                       const std::vector<Eigen::Vector3d>& model_normals,
                                       const GlobalRegistrationConfig& config,
                                       const ModelIndexConfig& index_config)
    : config_(config),
      index_(checked_model_points(model_points, model_normals, config), index_config),
      model_(std::make_unique<Model>()) {
  const auto start = Clock::now();
  // Downsample; given normals are averaged per voxel, missing ones estimated and turned away
  // from the centroid (PCL turns them towards a viewpoint: flip them).
  geometry::PointCloud input{model_points, model_normals};
  const geometry::PointCloud down = geometry::voxel_downsample(input, config_.voxel_size);
  const Cloud::Ptr cloud = to_pcl(down);
  Normals::Ptr normals;
  if (down.has_normals()) {
    normals.reset(new Normals);
    for (const Eigen::Vector3d& n : down.normals) {
      normals->push_back(pcl::Normal(static_cast<float>(n.x()), static_cast<float>(n.y()),
                                     static_cast<float>(n.z())));
    }
  } else {
    const Eigen::Vector3d c = geometry::centroid(down.points);
    normals = estimate_normals(cloud, config_.normal_radius, c.cast<float>());
    for (pcl::Normal& n : *normals) {
      n.normal_x = -n.normal_x;
      n.normal_y = -n.normal_y;
      n.normal_z = -n.normal_z;
    }
  }
  // Descriptors, then the kd-tree RANSAC scores hypotheses with.
  model_->described = describe(*cloud, *normals, config_.feature_radius);
  if (model_->described.points->size() < static_cast<std::size_t>(config_.samples)) {
    throw InputError("GlobalRegistration model_points",
                     "only " + std::to_string(model_->described.points->size()) +
                         " model points got an FPFH descriptor (voxel_size " +
                         std::to_string(config_.voxel_size) + " m, normal_radius " +
                         std::to_string(config_.normal_radius) +
                         " m): the model is too sparse "
                         "or too small for these radii");
  }
  model_->tree->setInputCloud(model_->described.points);
  prepare_ms_ = ms_since(start) + index_.build_ms();
}

GlobalRegistration::~GlobalRegistration() = default;
GlobalRegistration::GlobalRegistration(GlobalRegistration&&) noexcept = default;
GlobalRegistration& GlobalRegistration::operator=(GlobalRegistration&&) noexcept = default;

std::size_t GlobalRegistration::model_feature_points() const {
  return model_->described.points->size();
}

GlobalRegistrationResult GlobalRegistration::register_scene(
    const geometry::PointCloud& scene_camera_frame, std::uint32_t seed) const {
  const auto start = Clock::now();
  GlobalRegistrationResult result;
  const auto finish = [&](GlobalRegistrationStatus status, std::string message) {
    result.status = status;
    result.found = status == GlobalRegistrationStatus::found;
    result.message = std::move(message);
    result.time_ms = ms_since(start);
    return result;
  };

  // Scene features: finite points, downsampled, normals facing the camera, FPFH.
  geometry::PointCloud scene{scene_camera_frame.points, {}};
  geometry::drop_non_finite(scene);
  const geometry::PointCloud down = geometry::voxel_downsample(scene, config_.voxel_size);
  if (down.size() < config_.min_scene_points) {
    result.features_ms = ms_since(start);
    return finish(GlobalRegistrationStatus::too_few_points,
                  std::to_string(down.size()) + " scene points after downsampling to " +
                      std::to_string(config_.voxel_size) + " m, need " +
                      std::to_string(config_.min_scene_points));
  }
  const Cloud::Ptr cloud = to_pcl(down);
  const Normals::Ptr normals =
      estimate_normals(cloud, config_.normal_radius, Eigen::Vector3f::Zero());
  const Described described = describe(*cloud, *normals, config_.feature_radius);
  result.scene_points = described.points->size();
  result.features_ms = ms_since(start);
  if (described.points->size() < config_.min_scene_points) {
    return finish(GlobalRegistrationStatus::no_features,
                  std::to_string(described.points->size()) + " of " + std::to_string(down.size()) +
                      " scene points got a normal and an FPFH descriptor, need " +
                      std::to_string(config_.min_scene_points));
  }

  // RANSAC: the scene is the source (samples are drawn from what the camera saw, inliers
  // counted over it), the model the target, scored with the model's prebuilt kd-tree. PCL draws
  // with std::rand, hence the reseed.
  const auto ransac_start = Clock::now();
  pcl::SampleConsensusPrerejective<pcl::PointXYZ, pcl::PointXYZ, pcl::FPFHSignature33> ransac;
  ransac.setInputSource(described.points);
  ransac.setSourceFeatures(described.features);
  ransac.setInputTarget(model_->described.points);
  ransac.setTargetFeatures(model_->described.features);
  ransac.setSearchMethodTarget(model_->tree, true);
  ransac.setMaximumIterations(config_.max_iterations);
  ransac.setNumberOfSamples(config_.samples);
  ransac.setCorrespondenceRandomness(config_.correspondence_randomness);
  ransac.setSimilarityThreshold(static_cast<float>(config_.similarity_threshold));
  ransac.setMaxCorrespondenceDistance(config_.max_correspondence_distance);
  ransac.setInlierFraction(static_cast<float>(config_.inlier_fraction));
  std::srand(seed);
  Cloud aligned;
  ransac.align(aligned);
  result.ransac_ms = ms_since(ransac_start);
  if (!ransac.hasConverged()) {
    return finish(GlobalRegistrationStatus::no_hypothesis,
                  "no RANSAC hypothesis out of " + std::to_string(config_.max_iterations) +
                      " explained " + std::to_string(config_.inlier_fraction) + " of the " +
                      std::to_string(described.points->size()) + " scene points within " +
                      std::to_string(config_.max_correspondence_distance) + " m");
  }
  // RANSAC maps the scene into the model frame: T_model_scene.
  Eigen::Isometry3d T_model_scene(ransac.getFinalTransformation().cast<double>());
  result.T_scene_model_ransac = T_model_scene.inverse();
  result.T_scene_model = result.T_scene_model_ransac;
  result.inlier_fraction = static_cast<double>(ransac.getInliers().size()) /
                           static_cast<double>(described.points->size());

  // Refinement: our ICP from the RANSAC pose; its pose is taken unless it could not pair.
  if (config_.refine_enabled) {
    result.refinement = icp(index_, scene, result.T_scene_model_ransac, config_.refine);
    result.refine_ms = result.refinement.time_ms;
    const IcpStatus s = result.refinement.status;
    result.refined = s == IcpStatus::converged || s == IcpStatus::max_iterations;
    if (result.refined) result.T_scene_model = result.refinement.T_scene_model;
  }
  return finish(GlobalRegistrationStatus::found, "");
}

}  // namespace posetriage::core::registration
