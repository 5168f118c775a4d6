// Building blocks shared by the LibTorch networks (see torch_layers.hpp).

#include <cmath>

#include "core/learning/torch_layers.hpp"

namespace posetriage::core::learning {

namespace nn = torch::nn;

nn::Sequential shared_mlp(const std::vector<std::int64_t>& widths) {
  nn::Sequential s;
  for (std::size_t i = 1; i < widths.size(); ++i) {
    s->push_back(nn::Linear(nn::LinearOptions(widths[i - 1], widths[i]).bias(false)));
    s->push_back(nn::BatchNorm1d(widths[i]));
    s->push_back(nn::ReLU());
  }
  return s;
}

torch::Tensor knn(const torch::Tensor& x, int k) {
  const torch::Tensor inner = -2.0 * torch::matmul(x.transpose(2, 1), x);
  const torch::Tensor xx = (x * x).sum(1, true);
  const torch::Tensor negative_distance = -xx - inner - xx.transpose(2, 1);
  return std::get<1>(negative_distance.topk(k, -1));
}

torch::Tensor edge_features(const torch::Tensor& x, int k) {
  const std::int64_t B = x.size(0), C = x.size(1), N = x.size(2);
  const torch::Tensor idx =
      (knn(x, k) + torch::arange(B, x.options().dtype(torch::kLong)).view({-1, 1, 1}) * N).view(-1);
  const torch::Tensor points = x.transpose(2, 1).contiguous();  // [B, N, C]
  const torch::Tensor neighbours = points.view({B * N, C}).index_select(0, idx).view({B, N, k, C});
  const torch::Tensor centre = points.view({B, N, 1, C}).expand({B, N, k, C});
  return torch::cat({neighbours - centre, centre}, 3).permute({0, 3, 1, 2}).contiguous();
}

torch::Tensor farthest_points(const torch::Tensor& x, int count) {
  const std::int64_t B = x.size(0), N = x.size(1);
  torch::NoGradGuard no_grad;
  torch::Tensor idx = torch::zeros({B, count}, x.options().dtype(torch::kLong));
  torch::Tensor distance = torch::full({B, N}, 1e10, x.options());
  torch::Tensor farthest = torch::zeros({B}, x.options().dtype(torch::kLong));
  const torch::Tensor batch = torch::arange(B, x.options().dtype(torch::kLong));
  for (int i = 0; i < count; ++i) {
    idx.select(1, i).copy_(farthest);
    const torch::Tensor c = x.index({batch, farthest}).unsqueeze(1);  // [B, 1, 3]
    distance = torch::minimum(distance, (x - c).pow(2).sum(-1));
    farthest = distance.argmax(-1);
  }
  return idx;
}

torch::Tensor gather_points(const torch::Tensor& x, const torch::Tensor& idx) {
  const std::int64_t B = x.size(0), N = x.size(1), C = x.size(2);
  std::vector<std::int64_t> batch_shape(idx.dim(), 1);
  batch_shape[0] = B;
  const torch::Tensor flat =
      (idx + torch::arange(B, idx.options()).view(batch_shape) * N).reshape(-1);
  std::vector<std::int64_t> shape(idx.sizes().begin(), idx.sizes().end());
  shape.push_back(C);
  return x.reshape({B * N, C}).index_select(0, flat).view(shape);
}

torch::Tensor drop_path(const torch::Tensor& x, double p, bool training) {
  if (!training || p <= 0.0) return x;
  const torch::Tensor keep = torch::bernoulli(torch::full({x.size(0), 1, 1}, 1.0 - p, x.options()));
  return x * keep / (1.0 - p);
}

EdgeConv::EdgeConv(std::int64_t in, std::int64_t out) {
  conv = register_module("conv", nn::Conv2d(nn::Conv2dOptions(2 * in, out, 1).bias(false)));
  bn = register_module("bn", nn::BatchNorm2d(out));
}

torch::Tensor EdgeConv::forward(const torch::Tensor& x, int k) {
  const torch::Tensor e = torch::leaky_relu(bn->forward(conv->forward(edge_features(x, k))), 0.2);
  return std::get<0>(e.max(-1));  // [B, out, N]
}

Block::Block(int width, int heads, double drop) : heads(heads), drop(drop) {
  norm1 = register_module("norm1", nn::LayerNorm(nn::LayerNormOptions({width})));
  qkv = register_module("qkv", nn::Linear(width, 3 * width));
  proj = register_module("proj", nn::Linear(width, width));
  norm2 = register_module("norm2", nn::LayerNorm(nn::LayerNormOptions({width})));
  mlp = register_module("mlp", nn::Sequential(nn::Linear(width, 2 * width), nn::GELU(),
                                              nn::Linear(2 * width, width)));
}

torch::Tensor Block::attention(const torch::Tensor& x) {
  const std::int64_t B = x.size(0), T = x.size(1), C = x.size(2), h = heads;
  const torch::Tensor q =
      qkv->forward(x).view({B, T, 3, h, C / h}).permute({2, 0, 3, 1, 4});  // [3, B, h, T, d]
  const torch::Tensor a =
      torch::softmax(torch::matmul(q[0], q[1].transpose(-2, -1)) / std::sqrt(double(C / h)), -1);
  return proj->forward(torch::matmul(a, q[2]).transpose(1, 2).reshape({B, T, C}));
}

torch::Tensor Block::forward(torch::Tensor x) {
  x = x + drop_path(attention(norm1->forward(x)), drop, is_training());
  return x + drop_path(mlp->forward(norm2->forward(x)), drop, is_training());
}

nn::Sequential tokenizer_first(std::int64_t channels) { return shared_mlp({channels, 64, 128}); }

nn::Sequential tokenizer_second(int width) {
  return nn::Sequential(nn::Linear(256, 256), nn::BatchNorm1d(256), nn::ReLU(),
                        nn::Linear(256, width));
}

torch::Tensor group_tokens(const torch::Tensor& x, int groups, int group_size,
                           nn::Sequential& first, nn::Sequential& second, torch::Tensor& centres) {
  const std::int64_t B = x.size(0), G = groups, K = group_size, C = x.size(2);
  // Groups: FPS centres of the x, y, z, their K nearest points, in the centre's local frame.
  const torch::Tensor xyz = C == 3 ? x : x.slice(2, 0, 3).contiguous();
  centres = gather_points(xyz, farthest_points(xyz, groups));  // [B, G, 3]
  const torch::Tensor near = std::get<1>(torch::cdist(centres, xyz).topk(K, -1, false));  // [B,G,K]
  torch::Tensor local = gather_points(x, near);  // [B, G, K, C]
  if (C == 3) {
    local = local - centres.unsqueeze(2);
  } else {
    local = torch::cat({local.slice(3, 0, 3) - centres.unsqueeze(2), local.slice(3, 3)}, 3);
  }
  // Mini-PointNet per group: point features, the group's max joined to each, max again.
  const torch::Tensor f =
      first->forward(local.reshape({B * G * K, C})).view({B * G, K, -1});  // [BG, K, 128]
  const torch::Tensor pooled = std::get<0>(f.max(1, true)).expand({-1, K, -1});
  const torch::Tensor joined = torch::cat({pooled, f}, 2).reshape({B * G * K, -1});
  return std::get<0>(second->forward(joined).view({B * G, K, -1}).max(1)).view({B, G, -1});
}

}  // namespace posetriage::core::learning
