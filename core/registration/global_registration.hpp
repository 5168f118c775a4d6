#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/geometry/point_cloud.hpp"
#include "core/registration/icp.hpp"
#include "core/registration/model_index.hpp"

namespace posetriage::core::registration {

/// Settings of the classical global-registration baseline: FPFH features (Rusu et al. 2009)
/// matched by prerejective RANSAC (Buch et al. 2013, PCL's SampleConsensusPrerejective), then
/// refined by our point-to-point ICP. Defaults suit tabletop objects of 5-25 cm seen by a depth
/// camera about 0.6 m away; they were chosen on partial views of a 16 x 8 x 22 cm box (see
/// tests/core/registration/global_registration_test.cpp). Finer voxels (5 mm) give more
/// accurate RANSAC poses but cost about five times the time per hypothesis, and fewer are found
/// within the same iterations; ICP refines the coarse pose anyway.
struct GlobalRegistrationConfig {
  double voxel_size = 0.01;      ///< m, voxel downsampling of model and scene before features
  double normal_radius = 0.02;   ///< m, neighbourhood of the PCA normal estimate
  double feature_radius = 0.04;  ///< m, neighbourhood of one FPFH descriptor
  int max_iterations = 30000;    ///< RANSAC hypotheses drawn
  int samples = 3;               ///< point pairs per hypothesis (>= 3)
  /// A sample's partner is drawn at random from this many nearest model descriptors.
  int correspondence_randomness = 3;
  /// Polygon prerejection, in [0, 1): a hypothesis is dropped unless, for every edge between its
  /// samples, shorter / longer of that edge and its partner edge in the other cloud is at least
  /// this. Higher also drops right hypotheses (partners are noisy); lower scores more wrong ones.
  double similarity_threshold = 0.8;
  double max_correspondence_distance = 0.02;  ///< m, a scene point within this is an inlier
  /// Fraction of the downsampled scene points that must be inliers to accept a hypothesis,
  /// [0, 1]. The scene is the partial view: a right pose explains most of it. Among accepted
  /// hypotheses PCL keeps the lowest mean squared inlier distance, so too low a fraction lets
  /// a tight fit of part of the view win over a complete one.
  double inlier_fraction = 0.9;
  /// Fewer downsampled scene points with descriptors than this give found = false: RANSAC fits
  /// a handful of points anywhere (>= samples).
  std::size_t min_scene_points = 20;
  std::uint32_t seed = 1;  ///< seeds RANSAC's draws (see GlobalRegistration::register_scene)
  IcpConfig refine = [] {
    IcpConfig c;
    c.max_correspondence_distance = 0.02;  // m, RANSAC leaves the pose within about a voxel
    return c;
  }();                         ///< our ICP from the RANSAC pose
  bool refine_enabled = true;  ///< false returns the RANSAC pose unrefined
};

/// Throws InputError naming the field ("GlobalRegistrationConfig.feature_radius: ...") if a
/// value is out of range or not finite.
void validate(const GlobalRegistrationConfig& config);

/// Why a registration ended as it did.
enum class GlobalRegistrationStatus {
  found,           ///< RANSAC accepted a hypothesis (refined unless refine_enabled is false)
  too_few_points,  ///< the scene had too few finite points after downsampling
  no_features,     ///< too few scene points had a normal and an FPFH descriptor
  no_hypothesis,   ///< no RANSAC hypothesis reached inlier_fraction
};

std::string_view to_string(GlobalRegistrationStatus status);

/// Outcome of one registration. A scene that cannot be registered is reported here, never
/// thrown.
struct GlobalRegistrationResult {
  /// model frame -> scene frame: the refined pose, or the RANSAC pose if refinement is off or
  /// its ICP found too few points / pairs; identity when not found.
  Eigen::Isometry3d T_scene_model = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_scene_model_ransac = Eigen::Isometry3d::Identity();  ///< before ICP
  bool found = false;
  GlobalRegistrationStatus status = GlobalRegistrationStatus::too_few_points;
  std::string message;  ///< why not found (empty when found)
  /// Fraction of the downsampled scene points (with features) within
  /// max_correspondence_distance of the model at T_scene_model_ransac.
  double inlier_fraction = 0.0;
  std::size_t scene_points = 0;  ///< scene points with features (downsampled), RANSAC's input
  double features_ms = 0.0;      ///< scene downsampling, normals and FPFH
  double ransac_ms = 0.0;        ///< SampleConsensusPrerejective::align
  double refine_ms = 0.0;        ///< ICP (its scene preparation included)
  double time_ms = 0.0;          ///< the whole of register_scene
  bool refined = false;          ///< refinement ran and its pose was taken
  IcpResult refinement;          ///< the ICP run (default when it did not run)
};

/// The global-registration baseline for one object model. The constructor prepares the model
/// once: downsampled cloud, normals, FPFH descriptors and the kd-tree RANSAC scores against, plus
/// an owned ModelIndex over all model points for the ICP refinement; each register_scene() then
/// only processes the scene.
///
/// Thread safety: register_scene() is const and leaves the object unchanged, but RANSAC draws from
/// the process-wide C generator (std::rand), which it reseeds. Call it from one thread at a time,
/// and keep other std::rand users of the process off while it runs, else runs are not repeatable.
class GlobalRegistration {
 public:
  /// `model_points` in the object frame, m, dense enough to fill every voxel of the surface
  /// (e.g. geometry::sample_surface with about 4 points per voxel_size^2 of area). `model_normals`
  /// is empty or one outward unit normal per point (geometry::sample_surface gives face normals);
  /// if empty, normals are estimated within normal_radius and turned away from the model's
  /// centroid, which is only right for shapes that are star-shaped about it. Throws InputError for
  /// a bad config, fewer than `samples` finite model points, normals of the wrong count, or a model
  /// without features.
  GlobalRegistration(const std::vector<Eigen::Vector3d>& model_points,
                     const std::vector<Eigen::Vector3d>& model_normals,
                     const GlobalRegistrationConfig& config = {},
                     const ModelIndexConfig& index_config = {});
  ~GlobalRegistration();
  GlobalRegistration(GlobalRegistration&&) noexcept;
  GlobalRegistration& operator=(GlobalRegistration&&) noexcept;

  /// Registers the model to a scene cloud in the camera frame (m; the camera at the origin,
  /// towards which scene normals are turned), segmented to the object or nearly so. Non-finite
  /// points are dropped. RANSAC is seeded with `seed`: the same scene and seed give the same
  /// result.
  GlobalRegistrationResult register_scene(const geometry::PointCloud& scene_camera_frame,
                                          std::uint32_t seed) const;
  /// The same, seeded with config().seed.
  GlobalRegistrationResult register_scene(const geometry::PointCloud& scene_camera_frame) const {
    return register_scene(scene_camera_frame, config_.seed);
  }

  const GlobalRegistrationConfig& config() const { return config_; }
  /// The index the refinement runs on (all model points).
  const ModelIndex& model_index() const { return index_; }
  /// Model points that carry a descriptor (downsampled), RANSAC's target.
  std::size_t model_feature_points() const;
  /// Wall time of the model preparation (downsampling, normals, FPFH, trees), ms.
  double prepare_ms() const { return prepare_ms_; }

 private:
  struct Model;  // the PCL side: clouds, descriptors, kd-tree

  GlobalRegistrationConfig config_;
  ModelIndex index_;
  std::unique_ptr<Model> model_;
  double prepare_ms_ = 0.0;
};

}  // namespace posetriage::core::registration
