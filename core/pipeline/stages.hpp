#pragma once

// The two judging stages of the triage loop as interfaces, so the pipeline, its tests and the
// benchmark's oracle run without LibTorch: a failure detector on the alignment features of an
// estimate, and an error-source attributor on the cloud it was fitted to.

#include <Eigen/Geometry>
#include <array>
#include <string>

#include "core/error_case.hpp"
#include "core/geometry/point_cloud.hpp"
#include "core/pipeline/features.hpp"

namespace posetriage::core::registration {
class ModelIndex;
}

namespace posetriage::core::pipeline {

/// Predicts whether a grasp with an estimate would succeed.
class FailureDetector {
 public:
  virtual ~FailureDetector() = default;
  /// P(success) of the estimate whose features these are.
  virtual double success_probability(const DetectorFeatures& features) const = 0;
  /// The estimate is accepted at success_probability() >= threshold().
  virtual double threshold() const = 0;
};

/// Class probabilities indexed by core::ErrorCase (none, noise, bad_init, occlusion).
using CaseProbabilities = std::array<double, 4>;

/// The estimate an attributor judges: the target's model and where ICP placed it.
struct JudgedEstimate {
  const registration::ModelIndex* model = nullptr;  ///< the target's model (nullptr: not known)
  Eigen::Isometry3d T_scene_model = Eigen::Isometry3d::Identity();  ///< the estimate
  double diameter = 0.0;  ///< m, the model's diameter (0: model->diameter())
};

/// Says why an estimate failed.
class ErrorAttributor {
 public:
  virtual ~ErrorAttributor() = default;
  /// Probabilities of the error sources for the target cloud `scene` (scene frame, m) and the
  /// estimate fitted to it. A model without a class leaves its probability 0. An attributor whose
  /// input needs the model throws core::InputError when `estimate` has none.
  virtual CaseProbabilities probabilities(const geometry::PointCloud& scene,
                                          const JudgedEstimate& estimate) const = 0;
  virtual std::string name() const = 0;
};

/// The benchmark's upper bound: attribution by the ground-truth case of the scene.
class OracleAttributor : public ErrorAttributor {
 public:
  explicit OracleAttributor(ErrorCase truth) : truth_(truth) {}
  CaseProbabilities probabilities(const geometry::PointCloud&,
                                  const JudgedEstimate&) const override {
    CaseProbabilities p{};
    p[static_cast<std::size_t>(truth_)] = 1.0;
    return p;
  }
  std::string name() const override { return "oracle"; }

 private:
  ErrorCase truth_;
};

}  // namespace posetriage::core::pipeline
