#pragma once

// Learned models without LibTorch in the header: the failure detector (an MLP on alignment
// features) and the error-source attributors (PointNet, DGCNN, a PointBERT-style transformer) on
// scene clouds of C floats per point (x, y, z first). Only network.cpp and trainer.cpp include
// LibTorch.

#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace posetriage::core::learning {

/// Hyperparameters of one architecture; the model file stores them, so a file rebuilds its net.
struct Architecture {
  std::string name = "mlp";         ///< mlp, pointnet, dgcnn or pointbert
  std::vector<int> hidden{64, 64};  ///< mlp: widths of the hidden layers
  double dropout = 0.1;             ///< mlp, pointnet, dgcnn heads: before the last layer
  int knn = 20;                     ///< dgcnn: neighbours of EdgeConv
  // pointbert: FPS centres x kNN groups -> mini-PointNet tokens -> transformer.
  int groups = 64, group_size = 32;
  int width = 128, depth = 4, heads = 4;
  double drop_path = 0.1;
  // reconstructor (with groups, group_size, width, depth = encoder blocks, heads, knn on the model
  // cloud):
  int decoder_depth = 2;  ///< transformer decoder blocks
  int proxies = 64;       ///< J model-cloud proxies picked by FPS
  int propagation = 3;    ///< K nearest centres whose displacements move a point
};

/// What a model file says about itself; loading checks it against what the caller expects.
struct ModelMeta {
  static constexpr int kFormatVersion = 1;
  std::string kind;  ///< "detector", "attributor" or "reconstructor"
  int format_version = kFormatVersion;
  Architecture architecture;
  std::vector<std::string> classes;
  std::vector<std::int64_t> input_shape;  ///< one example: [F] features or [N, C] points
  /// attributor: what each point carries (core/pipeline AttributorInput: "cloud" = x, y, z;
  /// "cloud_residual" = x, y, z, residual); files written before it was recorded are "cloud"
  std::string input = "cloud";
  std::vector<float> feature_mean, feature_std;  ///< detector: standardisation of the features
  std::string normalisation;                     ///< how inputs are prepared (documented text)
  double threshold = 0.5;                        ///< detector: accept when P(success) >= threshold
  std::string label_source;                      ///< detector: "grasp" or "adds"
  std::string training_config;                   ///< the training config, YAML
  std::string data_hash;                         ///< of the training data (dataset identities)
  std::string created_by;                        ///< revision of the code that trained it
  std::string training_report;  ///< JSON written by the trainer's caller (history, split)

  std::string to_json() const;
  /// Throws core::InputError("model file", ...) for a record that does not parse.
  static ModelMeta from_json(const std::string& text);
};

/// Examples as one flat float array: n examples of `shape` each, with integer labels.
struct Examples {
  std::vector<std::int64_t> shape;  ///< one example
  std::vector<float> x;
  std::vector<std::int64_t> y;
  std::int64_t size() const { return static_cast<std::int64_t>(y.size()); }
  std::int64_t width() const;  ///< floats per example
  /// The examples at `rows`, in that order.
  Examples subset(const std::vector<std::int64_t>& rows) const;
};

/// One dense layer: y = W x + b, W row-major [outputs x inputs].
struct DenseLayer {
  int inputs = 0, outputs = 0;
  std::vector<float> weight, bias;
};

/// The evaluation-mode forward pass of an `mlp` network in plain C++: ReLU after every layer but
/// the last (dropout is the identity there), then the softmax. For one example of a few dozen
/// features it costs about a microsecond, where a LibTorch call costs a fifth of a millisecond;
/// it computes what the LibTorch module does up to float rounding.
class MlpForward {
 public:
  /// Throws core::InputError("mlp", ...) for no layers or layers whose sizes do not chain.
  explicit MlpForward(std::vector<DenseLayer> layers);
  /// Class probabilities of one example of inputs() floats into `out` (classes() floats).
  void probabilities(const float* x, float* out) const;
  int inputs() const { return layers_.front().inputs; }
  int classes() const { return layers_.back().outputs; }

 private:
  std::vector<DenseLayer> layers_;
  int widest_ = 0;
};

/// A classifier network of one architecture.
class Network {
 public:
  /// A fresh network with weights drawn from `seed`. Throws core::InputError for an unknown
  /// architecture or an input shape it cannot take.
  Network(const Architecture& architecture, const std::vector<std::int64_t>& input_shape,
          int classes, std::uint64_t seed);
  ~Network();
  Network(Network&&) noexcept;
  Network& operator=(Network&&) noexcept;

  /// Logits [n, classes] of n examples (evaluation mode, no gradients).
  std::vector<float> logits(const float* x, std::int64_t n) const;
  /// Class probabilities [n, classes].
  std::vector<float> probabilities(const float* x, std::int64_t n) const;
  std::int64_t parameters() const;
  /// An `mlp` network's dense layers in order (for MlpForward); empty for other architectures.
  std::vector<DenseLayer> dense_layers() const;
  int classes() const;
  const std::vector<std::int64_t>& input_shape() const;
  const Architecture& architecture() const;

  /// Writes weights and `meta` (whose architecture, classes and input shape must be this
  /// network's) into one LibTorch archive, atomically.
  void save(const std::string& path, const ModelMeta& meta) const;
  /// Reads a model file; throws core::InputError naming the file if it is not one, if its
  /// format version is not this build's or if its kind is not `expected_kind`.
  static Network load(const std::string& path, const std::string& expected_kind, ModelMeta* meta);

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// One epoch of training, as the progress callback sees it.
struct EpochReport {
  int epoch = 0, epochs = 0;
  double loss = 0.0;            ///< mean training loss
  double train_accuracy = 0.0;  ///< on the training batches as seen (augmented)
  double val_accuracy = 0.0;    ///< on the validation set
  double val_loss = 0.0;        ///< reconstructor: mean Chamfer distance on the validation set
  double seconds = 0.0;
  bool best = false;  ///< the best validation accuracy so far: kept
};

struct TrainSettings {
  int epochs = 30;
  int batch_size = 64;
  double learning_rate = 1e-3;
  double weight_decay = 1e-4;
  std::vector<float>
      class_weights;  ///< per class; empty: inverse class frequency of the training set
  std::uint64_t seed = 1;
  int threads = 0;  ///< intra-op threads; 0 keeps LibTorch's default
  /// Changes training example `row` in place (a copy) before it is batched (augmentation).
  std::function<void(float* example, std::int64_t row, std::mt19937_64& rng)> augment;
  /// The training examples of epoch e (curriculum mixing); empty: all of `train` every epoch.
  std::function<std::vector<std::int64_t>(int epoch, std::mt19937_64& rng)> epoch_rows;
  /// Per-batch progress (batches done, batches in the epoch, running loss).
  std::function<void(int, int, double)> on_batch;
  std::function<void(const EpochReport&)> on_epoch;
};

struct TrainResult {
  std::vector<EpochReport> epochs;
  int best_epoch = 0;
  double best_val_accuracy = 0.0;
  double best_val_loss = 0.0;  ///< reconstructor
};

/// AdamW with cosine decay and class-weighted cross-entropy; after the last epoch `network`
/// holds the weights of the epoch with the best validation accuracy. Deterministic for a seed
/// and a thread count.
TrainResult train(Network& network, const Examples& train, const Examples& validation,
                  const TrainSettings& settings);

/// LibTorch's intra-op threads for what follows (training, inference).
void set_threads(int threads);

/// Predicted classes of every example.
std::vector<std::int64_t> predict(const Network& network, const Examples& examples,
                                  int batch_size = 64);

}  // namespace posetriage::core::learning
