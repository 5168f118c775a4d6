#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/learning/network.hpp"
#include "core/pipeline/features.hpp"

namespace posetriage::experiments::config {

/// One point of the curriculum: from `epoch` on (linearly towards the next point), the share of
/// each --data folder among the examples of an epoch.
struct CurriculumPoint {
  int epoch = 0;
  std::vector<double> weights;
};

/// configs/train_detector.yaml, configs/train_attributor.yaml and configs/train_reconstructor.yaml.
struct TrainConfig {
  std::string kind;  ///< detector, attributor or reconstructor
  core::learning::Architecture architecture;
  // Labels.
  std::string label_source = "grasp";  ///< detector: grasp (outcome of the grasp) or adds
  double adds_threshold = 0.01;        ///< m, detector with adds: success below it
  std::vector<std::string> classes{"noise", "bad_init",
                                   "occlusion"};  ///< attributor; add "none" for 4 classes
  int points = 1024;  ///< attributor, reconstructor: N of the input cloud
  /// attributor (labels.input): the scene cloud alone (the paper's) or with each point's residual
  /// to the model at the ICP estimate
  core::pipeline::AttributorInput input = core::pipeline::AttributorInput::cloud;
  /// detector (labels.features): the paper's absolute metrics, the scale-free ones, or both with
  /// the object's diameter
  core::pipeline::DetectorInput features = core::pipeline::DetectorInput::metrics;
  int model_points = 512;                   ///< reconstructor: M of the model cloud
  std::vector<std::string> cases{"noise"};  ///< reconstructor: the error cases it learns from
  // Split.
  double validation = 0.15, test = 0.15;    ///< shares of the seen objects' samples
  std::vector<std::string> unseen_objects;  ///< never trained on; evaluated on their own
  std::uint64_t split_seed = 1;
  // Training.
  int epochs = 30, batch_size = 64;
  double learning_rate = 1e-3, weight_decay = 1e-4;
  std::uint64_t seed = 1;
  int threads = 1;
  /// A model file of the same kind and shape whose weights training starts from (fine-tuning;
  /// relative to the working directory); empty: from the seeded initialisation.
  std::string init;
  // Augmentation (attributor): rotation about the table normal, scale, jitter, point dropout.
  double rotate = 3.14159265358979;  ///< rad, uniform in [-rotate, rotate]
  double scale = 0.1;                ///< uniform factor in [1 - scale, 1 + scale]
  double jitter = 0.01;              ///< sigma (normalised units), clipped at 3 sigma
  double dropout = 0.1;              ///< at most this share of points replaced by copies of others
  // Curriculum over several --data folders; empty: every training example every epoch.
  std::vector<CurriculumPoint> curriculum;
  int epoch_size = 0;  ///< examples per epoch under a curriculum; 0: the training set's size
  // Detector threshold on P(success), chosen on validation data to minimise the cost.
  double false_accept_cost = 1.0;  ///< a failing grasp executed
  double false_reject_cost = 1.0;  ///< a needless mitigation

  std::string yaml;  ///< the effective config
};

/// Reads a training config for `kind`; throws core::InputError naming the file and key.
TrainConfig load_train_config(const std::string& file, const std::string& kind);
/// The same from YAML text (a model file's training config); `where` names it in errors.
TrainConfig parse_train_config(const std::string& yaml, const std::string& where,
                               const std::string& kind);
/// The effective config as YAML text.
std::string to_yaml(const TrainConfig& config);

}  // namespace posetriage::experiments::config
