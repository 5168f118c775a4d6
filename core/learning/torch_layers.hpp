#pragma once

// Building blocks shared by the LibTorch networks (classifiers and the reconstructor); included
// by the core/learning .cpp files only. Point clouds are [B, N, 3] (or [B, N, C], x, y, z first).

#include <torch/torch.h>

#include <vector>

namespace posetriage::core::learning {

/// A per-point MLP as matrix products: x [M, C_in] (points of every cloud stacked) -> [M, C_out],
/// each layer Linear, BatchNorm over the points, ReLU. (Conv1d with 1-wide kernels computes the
/// same but takes a much slower path in LibTorch's CPU build.)
torch::nn::Sequential shared_mlp(const std::vector<std::int64_t>& widths);

/// Indices [B, N, k] of each point's k nearest neighbours in feature space x [B, C, N].
torch::Tensor knn(const torch::Tensor& x, int k);

/// Edge features [B, 2C, N, k]: (x_j - x_i, x_i) for the k neighbours j of every point i.
torch::Tensor edge_features(const torch::Tensor& x, int k);

/// Farthest point sampling: indices [B, count], starting from point 0 of every cloud.
torch::Tensor farthest_points(const torch::Tensor& x, int count);

/// Gathers rows idx [B, ...] of x [B, N, C] -> [B, ..., C].
torch::Tensor gather_points(const torch::Tensor& x, const torch::Tensor& idx);

/// Stochastic depth: in training, each example skips the branch with probability p.
torch::Tensor drop_path(const torch::Tensor& x, double p, bool training);

/// DGCNN's EdgeConv: a shared 1x1 convolution over edge features, max over the k neighbours.
struct EdgeConv : torch::nn::Module {
  EdgeConv(std::int64_t in, std::int64_t out);
  torch::Tensor forward(const torch::Tensor& x, int k);  ///< [B, in, N] -> [B, out, N]
  torch::nn::Conv2d conv{nullptr};
  torch::nn::BatchNorm2d bn{nullptr};
};

/// A pre-norm transformer block: x + attention(norm(x)), then x + MLP(norm(x)), with drop-path.
struct Block : torch::nn::Module {
  Block(int width, int heads, double drop);
  torch::Tensor attention(const torch::Tensor& x);
  torch::Tensor forward(torch::Tensor x);
  int heads;
  double drop;
  torch::nn::LayerNorm norm1{nullptr}, norm2{nullptr};
  torch::nn::Linear qkv{nullptr}, proj{nullptr};
  torch::nn::Sequential mlp{nullptr};
};

/// Point-BERT's tokenizer, first half: a shared MLP C-64-128 over the points of every group (their
/// x, y, z in the centre's frame, then their C - 3 other channels).
torch::nn::Sequential tokenizer_first(std::int64_t channels = 3);
/// Second half: over [group max, point feature] (256) -> 256 -> width, then max over the group.
torch::nn::Sequential tokenizer_second(int width);

/// Point-BERT's grouping and tokens: `groups` FPS centres of clouds x [B, N, C] (by their x, y, z;
/// written to `centres`, [B, G, 3]), each with its `group_size` nearest points in the centre's
/// frame (other channels as they are), one token [B, G, width] per group from the two halves
/// above.
torch::Tensor group_tokens(const torch::Tensor& x, int groups, int group_size,
                           torch::nn::Sequential& first, torch::nn::Sequential& second,
                           torch::Tensor& centres);

}  // namespace posetriage::core::learning
