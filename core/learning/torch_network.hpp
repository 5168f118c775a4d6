#pragma once

// The LibTorch side of Network, shared by network.cpp and trainer.cpp only.

#include <torch/torch.h>

#include "core/learning/network.hpp"

namespace posetriage::core::learning {

/// A classifier module: examples [B, ...] -> logits [B, classes].
struct ClassifierNet : torch::nn::Module {
  virtual torch::Tensor forward(torch::Tensor x) = 0;
};

std::shared_ptr<ClassifierNet> make_net(const Architecture& architecture,
                                        const std::vector<std::int64_t>& input_shape, int classes);

/// Keeps large allocations in the heap instead of mmap (called by every Network).
void keep_large_blocks();

/// Writes the weights of `net` and `meta` into one LibTorch archive at `path`, atomically.
void write_model_archive(torch::nn::Module& net, const ModelMeta& meta, const std::string& path);
/// Opens the model file `path` into `archive` and returns its checked metadata; throws
/// core::InputError naming the file if it is not a model file, its format version is not this
/// build's or its kind is not `expected_kind`.
ModelMeta read_model_archive(const std::string& path, const std::string& expected_kind,
                             torch::serialize::InputArchive& archive);
/// Loads the archive's weights into `net` (then evaluation mode); a mismatch names the file.
void load_model_weights(torch::nn::Module& net, torch::serialize::InputArchive& archive,
                        const std::string& path);

/// Copies of every parameter and buffer of `net` (a checkpoint kept in memory).
std::vector<torch::Tensor> snapshot_state(torch::nn::Module& net);
/// Writes a snapshot back into `net` and puts it in evaluation mode.
void restore_state(torch::nn::Module& net, const std::vector<torch::Tensor>& state);

/// Starts epoch `epoch` of a training run: sets the cosine-decayed learning rate on `optimizer`
/// and returns the epoch's training rows (s.epoch_rows, or all `size`), shuffled with `rng`.
std::vector<std::int64_t> begin_epoch(torch::optim::AdamW& optimizer, const TrainSettings& s,
                                      int epoch, std::int64_t size, std::mt19937_64& rng);

struct Network::Impl {
  Architecture architecture;
  std::vector<std::int64_t> input_shape;
  int classes = 0;
  std::shared_ptr<ClassifierNet> net;
  /// A view of n examples as a tensor [n, input_shape...] (no copy).
  torch::Tensor batch(const float* x, std::int64_t n) const;
};

}  // namespace posetriage::core::learning
