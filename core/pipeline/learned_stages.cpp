#include "core/pipeline/learned_stages.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace posetriage::core::pipeline {

LearnedDetector::LearnedDetector(const std::string& path, double threshold_override)
    : network_(learning::Network::load(path, "detector", &meta_)) {
  if (meta_.input_shape != std::vector<std::int64_t>{kDetectorFeatures} ||
      meta_.feature_mean.size() != static_cast<std::size_t>(kDetectorFeatures) ||
      meta_.feature_std.size() != static_cast<std::size_t>(kDetectorFeatures)) {
    throw InputError(path, "is not a detector of the " + std::to_string(kDetectorFeatures) +
                               " alignment features");
  }
  const auto at = std::find(meta_.classes.begin(), meta_.classes.end(), "success");
  if (meta_.classes.size() != 2 || at == meta_.classes.end()) {
    throw InputError(path, "a detector's classes must be fail and success");
  }
  success_class_ = static_cast<int>(at - meta_.classes.begin());
  threshold_ = threshold_override >= 0.0 ? threshold_override : meta_.threshold;
  if (!(threshold_ >= 0.0 && threshold_ <= 1.0))
    throw InputError(path, "its threshold is not in [0, 1]");
}

double LearnedDetector::success_probability(const DetectorFeatures& features) const {
  std::array<float, kDetectorFeatures> x{};
  for (std::size_t k = 0; k < x.size(); ++k) {
    // A non-finite feature (an estimate that broke) is no evidence of success.
    if (!std::isfinite(features[k])) return 0.0;
    x[k] = (features[k] - meta_.feature_mean[k]) / meta_.feature_std[k];
  }
  return network_.probabilities(x.data(), 1)[static_cast<std::size_t>(success_class_)];
}

LearnedAttributor::LearnedAttributor(const std::string& path)
    : network_(learning::Network::load(path, "attributor", &meta_)) {
  if (meta_.input_shape.size() != 2 || meta_.input_shape[1] != 3 || meta_.input_shape[0] <= 0) {
    throw InputError(path, "an attributor's input must be [N, 3] points");
  }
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

CaseProbabilities LearnedAttributor::probabilities(const PointCloud& scene) const {
  CaseProbabilities out{};
  const std::vector<float> x = attributor_input(scene, points_);
  if (x.empty()) return out;  // nothing to judge: every probability 0 (the pipeline gives up)
  const std::vector<float> p = network_.probabilities(x.data(), 1);
  for (std::size_t k = 0; k < classes_.size(); ++k)
    out[static_cast<std::size_t>(classes_[k])] += p[k];
  return out;
}

}  // namespace posetriage::core::pipeline
