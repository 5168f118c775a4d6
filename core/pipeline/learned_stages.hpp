#pragma once

// The shipped models (posetriage train detector|attributor) behind the stage interfaces. The
// networks stay behind core/learning/network.hpp, so this header pulls in no LibTorch.

#include <memory>
#include <string>
#include <vector>

#include "core/learning/network.hpp"
#include "core/pipeline/stages.hpp"

namespace posetriage::core::pipeline {

/// The MLP failure detector: standardises the features as its model file says and accepts at
/// the threshold chosen when it was trained (or `threshold_override` when >= 0).
class LearnedDetector : public FailureDetector {
 public:
  /// Throws core::InputError naming the file if it is not a detector model of this build.
  explicit LearnedDetector(const std::string& path, double threshold_override = -1.0);
  double success_probability(const DetectorFeatures& features) const override;
  double threshold() const override { return threshold_; }
  const learning::ModelMeta& meta() const { return meta_; }

 private:
  learning::ModelMeta meta_;  // before network_: the load fills it
  learning::Network network_;
  double threshold_ = 0.5;
  int success_class_ = 1;
};

/// A point-cloud attributor (PointBERT-style, PointNet or DGCNN): its input is the first N of
/// the cloud's farthest-point order, normalised (attributor_input), N from the model file.
class LearnedAttributor : public ErrorAttributor {
 public:
  /// Throws core::InputError naming the file if it is not an attributor model of this build or
  /// names a class that is not an error case.
  explicit LearnedAttributor(const std::string& path);
  CaseProbabilities probabilities(const PointCloud& scene) const override;
  std::string name() const override { return meta_.architecture.name; }
  const learning::ModelMeta& meta() const { return meta_; }

 private:
  learning::ModelMeta meta_;  // before network_: the load fills it
  learning::Network network_;
  std::vector<ErrorCase> classes_;  ///< the model's outputs, in order
  int points_ = 0;
};

}  // namespace posetriage::core::pipeline
