#pragma once

// The shipped models (posetriage train detector|attributor) behind the stage interfaces. The
// networks stay behind core/learning/network.hpp, so this header pulls in no LibTorch.

#include <memory>
#include <optional>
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
  DetectorInput input() const { return input_; }

 private:
  learning::ModelMeta meta_;  // before network_: the load fills it
  learning::Network network_;
  std::optional<learning::MlpForward> forward_;  // the same net without LibTorch, if an MLP
  DetectorInput input_ = DetectorInput::metrics;
  double threshold_ = 0.5;
  int success_class_ = 1;
};

/// A point-cloud attributor (PointBERT-style, PointNet or DGCNN): its input is the first N of
/// the cloud's farthest-point order, normalised, with the channels of the input kind its model
/// file records (attributor_input; files without one are `cloud`), N from the model file.
class LearnedAttributor : public ErrorAttributor {
 public:
  /// Throws core::InputError naming the file if it is not an attributor model of this build,
  /// names a class that is not an error case, or an input kind this build does not know.
  explicit LearnedAttributor(const std::string& path);
  /// Throws core::InputError naming the file and its input kind if that kind needs the model
  /// and `estimate` has none.
  CaseProbabilities probabilities(const geometry::PointCloud& scene,
                                  const JudgedEstimate& estimate) const override;
  std::string name() const override { return meta_.architecture.name; }
  const learning::ModelMeta& meta() const { return meta_; }
  AttributorInput input() const { return input_; }

 private:
  std::string path_;
  learning::ModelMeta meta_;  // before network_: the load fills it
  learning::Network network_;
  std::vector<ErrorCase> classes_;  ///< the model's outputs, in order
  int points_ = 0;
  AttributorInput input_ = AttributorInput::cloud;
};

/// The detector input kind a model file's metadata records (files without one take `metrics`);
/// throws core::InputError naming `path` for a kind this build does not know or an input shape
/// or standardisation that is not the kind's.
DetectorInput detector_input_of(const learning::ModelMeta& meta, const std::string& path);

/// The input kind a model file's metadata records; throws core::InputError naming `path` and
/// the kind for one this build does not know, or an input shape [N, C] whose C is not the kind's.
AttributorInput attributor_input_of(const learning::ModelMeta& meta, const std::string& path);

}  // namespace posetriage::core::pipeline
