#include "core/pipeline/learned_stages.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.hpp"
#include "core/registration/model_index.hpp"

namespace posetriage::core::pipeline {

DetectorInput detector_input_of(const learning::ModelMeta& meta, const std::string& path) {
  // Files written before the input kinds record none (the loader reads "cloud"): the paper's 14.
  const bool unnamed = meta.input.empty() || meta.input == "cloud";
  const std::optional<DetectorInput> input =
      unnamed ? std::optional<DetectorInput>(DetectorInput::metrics)
              : detector_input_from_string(meta.input);
  if (!input) {
    throw InputError(path, "takes detector input '" + meta.input +
                               "', which this build does not know (" + kDetectorInputNames + ")");
  }
  const auto count = static_cast<std::int64_t>(detector_feature_indices(*input).size());
  if (meta.input_shape != std::vector<std::int64_t>{count} ||
      meta.feature_mean.size() != static_cast<std::size_t>(count) ||
      meta.feature_std.size() != static_cast<std::size_t>(count)) {
    throw InputError(path, "is not a detector of the " + std::to_string(count) + " features of " +
                               std::string(to_string(*input)));
  }
  return *input;
}

LearnedDetector::LearnedDetector(const std::string& path, double threshold_override)
    : network_(learning::Network::load(path, "detector", &meta_)) {
  input_ = detector_input_of(meta_, path);
  const auto at = std::find(meta_.classes.begin(), meta_.classes.end(), "success");
  if (meta_.classes.size() != 2 || at == meta_.classes.end()) {
    throw InputError(path, "a detector's classes must be fail and success");
  }
  success_class_ = static_cast<int>(at - meta_.classes.begin());
  threshold_ = threshold_override >= 0.0 ? threshold_override : meta_.threshold;
  if (!(threshold_ >= 0.0 && threshold_ <= 1.0))
    throw InputError(path, "its threshold is not in [0, 1]");
  // An MLP (every shipped detector) runs in plain C++: one example costs microseconds.
  std::vector<learning::DenseLayer> layers = network_.dense_layers();
  if (!layers.empty()) forward_.emplace(std::move(layers));
}

double LearnedDetector::success_probability(const DetectorFeatures& features) const {
  const std::vector<int>& take = detector_feature_indices(input_);
  std::array<float, kDetectorFeatures> x{};
  for (std::size_t k = 0; k < take.size(); ++k) {
    const float v = features[static_cast<std::size_t>(take[k])];
    // A non-finite feature (an estimate that broke) is no evidence of success.
    if (!std::isfinite(v)) return 0.0;
    x[k] = (v - meta_.feature_mean[k]) / meta_.feature_std[k];
  }
  if (forward_) {
    std::array<float, 2> p{};
    forward_->probabilities(x.data(), p.data());
    return p[static_cast<std::size_t>(success_class_)];
  }
  return network_.probabilities(x.data(), 1)[static_cast<std::size_t>(success_class_)];
}

AttributorInput attributor_input_of(const learning::ModelMeta& meta, const std::string& path) {
  const std::optional<AttributorInput> input = attributor_input_from_string(meta.input);
  if (!input) {
    throw InputError(path, "takes attributor input '" + meta.input +
                               "', which this build does not know (" + kAttributorInputNames + ")");
  }
  const int channels = attributor_channels(*input);
  if (meta.input_shape.size() != 2 || meta.input_shape[0] <= 0 || meta.input_shape[1] != channels) {
    throw InputError(path, "an attributor of input " + meta.input + " takes [N, " +
                               std::to_string(channels) + "] points");
  }
  return *input;
}

LearnedAttributor::LearnedAttributor(const std::string& path)
    : path_(path), network_(learning::Network::load(path, "attributor", &meta_)) {
  input_ = attributor_input_of(meta_, path);
  points_ = static_cast<int>(meta_.input_shape[0]);
  for (const std::string& name : meta_.classes) {
    const std::optional<ErrorCase> c = error_case_from_string(name);
    if (!c) throw InputError(path, "class '" + name + "' is not an error case");
    classes_.push_back(*c);
  }
  if (classes_.size() != static_cast<std::size_t>(network_.classes())) {
    throw InputError(path, "names " + std::to_string(classes_.size()) +
                               " classes for a network of " + std::to_string(network_.classes()));
  }
}

CaseProbabilities LearnedAttributor::probabilities(const geometry::PointCloud& scene,
                                                   const JudgedEstimate& estimate) const {
  CaseProbabilities out{};
  if (scene.empty()) return out;  // nothing to judge: every probability 0 (the pipeline gives up)
  // The residual channel needs the model placed at the estimate.
  ModelPlacement placement;
  if (input_ == AttributorInput::cloud_residual) {
    if (estimate.model == nullptr || estimate.model->points().empty() ||
        !estimate.T_scene_model.matrix().allFinite()) {
      throw InputError(path_,
                       "takes input cloud_residual (the scene's residuals to the model at "
                       "the estimate) and was given no model or no finite estimate");
    }
    placement.model = &estimate.model->tree();
    placement.T_scene_model = estimate.T_scene_model;
    placement.diameter = estimate.diameter > 0.0 ? estimate.diameter : estimate.model->diameter();
    if (!(placement.diameter > 0.0))
      throw InputError(path_, "takes input cloud_residual; the model has no extent");
  }
  const std::vector<float> x = attributor_input(scene, points_, input_, &placement);
  const std::vector<float> p = network_.probabilities(x.data(), 1);
  for (std::size_t k = 0; k < classes_.size(); ++k)
    out[static_cast<std::size_t>(classes_[k])] += p[k];
  return out;
}

}  // namespace posetriage::core::pipeline
