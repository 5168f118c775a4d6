// The reconstruction network (LibTorch); see reconstructor.hpp for the architecture.

#include "core/learning/reconstructor.hpp"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "core/error.hpp"
#include "core/learning/torch_layers.hpp"
#include "core/learning/torch_network.hpp"

namespace posetriage::core::learning {

const char* const kReconstructionNormalisation =
    "scene cloud (camera frame) centred on the centroid of the N points the network sees and "
    "divided by 0.1 m; the "
    "model cloud placed by the initial hypothesis and the clean cloud in the same frame";

namespace {

namespace nn = torch::nn;

// Eq. (propagation): moved points [B, P, 3] for points [B, P, 3], centres [B, I, 3] and their
// displacements d [B, I, 3], inverse-distance weights over the K nearest centres.
torch::Tensor propagate(const torch::Tensor& points, const torch::Tensor& centres,
                        const torch::Tensor& d, int k) {
  const auto [distance, nearest] =
      torch::cdist(points, centres).topk(k, -1, false);  // [B, P, K], nearest first
  const torch::Tensor alpha = 1.0 / distance.clamp_min(1e-9);
  torch::Tensor weights = alpha / alpha.sum(-1, true);
  // A point that is a centre moves by exactly its own displacement.
  const torch::Tensor own =
      torch::zeros_like(weights).index_fill_(-1, torch::zeros({1}, torch::kLong), 1.0);
  weights = torch::where((distance.select(-1, 0) < 1e-9).unsqueeze(-1), own, weights);
  const torch::Tensor neighbour_d = gather_points(d, nearest);  // [B, P, K, 3]
  return points + (weights.unsqueeze(-1) * neighbour_d).sum(2);
}

// Chamfer distance per cloud [B]: mean nearest distance both ways (Euclidean, not squared).
torch::Tensor chamfer(const torch::Tensor& a, const torch::Tensor& b) {
  const torch::Tensor d = torch::cdist(a, b);  // [B, n, m]
  return std::get<0>(d.min(2)).mean(1) + std::get<0>(d.min(1)).mean(1);
}

}  // namespace

struct ReconstructorNet : nn::Module {
  ReconstructorNet(const Architecture& a) : a(a) {
    // Scene encoder: Point-BERT tokens of the distorted cloud, positions re-added at every block.
    first = register_module("first", tokenizer_first());
    second = register_module("second", tokenizer_second(a.width));
    position = register_module(
        "position", nn::Sequential(nn::Linear(3, 128), nn::GELU(), nn::Linear(128, a.width)));
    for (int i = 0; i < a.depth; ++i) {
      encoder.push_back(register_module("encoder" + std::to_string(i),
                                        std::make_shared<Block>(a.width, a.heads, a.drop_path)));
    }
    encoder_norm = register_module("encoder_norm", nn::LayerNorm(nn::LayerNormOptions({a.width})));
    // Model encoder: DGCNN point-wise features (EdgeConv 64-64, both layers joined) -> width.
    edge1 = register_module("edge1", std::make_shared<EdgeConv>(3, 64));
    edge2 = register_module("edge2", std::make_shared<EdgeConv>(64, 64));
    model_features = register_module("model_features", nn::Linear(128, a.width));
    // Fusion: w_ij = Linear(v_i, o_j) as one linear layer on the joined pair, split into its two
    // halves.
    weight_v = register_module("weight_v", nn::Linear(a.width, 1));
    weight_o = register_module("weight_o", nn::Linear(nn::LinearOptions(a.width, 1).bias(false)));
    fuse = register_module("fuse", nn::Linear(2 * a.width, a.width));
    for (int i = 0; i < a.decoder_depth; ++i) {
      decoder.push_back(register_module("decoder" + std::to_string(i),
                                        std::make_shared<Block>(a.width, a.heads, a.drop_path)));
    }
    decoder_norm = register_module("decoder_norm", nn::LayerNorm(nn::LayerNormOptions({a.width})));
    // d_c = Linear(p_c, h_c); zero at the start, so training starts from the identity.
    displacement = register_module("displacement", nn::Linear(a.width + 3, 3));
    torch::NoGradGuard no_grad;
    displacement->weight.zero_();
    displacement->bias.zero_();
  }

  // Centres [B, I, 3] and their displacements [B, I, 3] for scene x [B, N, 3] and model m [B, M,
  // 3].
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& x, const torch::Tensor& m) {
    // V = Tr_enc(MLP o PointNet o kNN(P, C)).
    torch::Tensor centres;
    torch::Tensor tokens = group_tokens(x, a.groups, a.group_size, first, second, centres);
    const torch::Tensor pos = position->forward(centres);
    for (auto& b : encoder) tokens = b->forward(tokens + pos);
    const torch::Tensor v = encoder_norm->forward(tokens);  // [B, I, W]
    // O = DGCNN o FPS(P_M): point-wise features of the model cloud at J farthest points.
    const torch::Tensor mt = m.transpose(1, 2).contiguous();
    const torch::Tensor f1 = edge1->forward(mt, a.knn);
    const torch::Tensor f2 = edge2->forward(f1, a.knn);
    const torch::Tensor features =
        model_features->forward(torch::cat({f1, f2}, 1).transpose(1, 2));            // [B, M, W]
    const torch::Tensor o = gather_points(features, farthest_points(m, a.proxies));  // [B, J, W]
    // w_ij = Linear(v_i, o_j); u_i = Linear(v_i, sum_j w_ij o_j) (the sum divided by J to keep its
    // scale).
    const torch::Tensor w =
        weight_v->forward(v) + weight_o->forward(o).transpose(1, 2);  // [B, I, J]
    const torch::Tensor summed = torch::matmul(w, o) / static_cast<double>(a.proxies);
    torch::Tensor u = fuse->forward(torch::cat({v, summed}, 2));
    // H = Tr_dec(U); d_c = Linear(p_c, h_c).
    for (auto& b : decoder) u = b->forward(u + pos);
    const torch::Tensor h = decoder_norm->forward(u);
    return {centres, displacement->forward(torch::cat({centres, h}, 2))};
  }

  Architecture a;
  nn::Sequential first{nullptr}, second{nullptr}, position{nullptr};
  std::vector<std::shared_ptr<Block>> encoder, decoder;
  nn::LayerNorm encoder_norm{nullptr}, decoder_norm{nullptr};
  std::shared_ptr<EdgeConv> edge1, edge2;
  nn::Linear model_features{nullptr}, weight_v{nullptr}, weight_o{nullptr}, fuse{nullptr},
      displacement{nullptr};
};

struct Reconstructor::Impl {
  Architecture architecture;
  int points = 0, model_points = 0;
  std::shared_ptr<ReconstructorNet> net;

  torch::Tensor clouds(const float* x, std::int64_t n, int count) const {
    return torch::from_blob(const_cast<float*>(x), {n, count, 3}, torch::kFloat32);
  }
  // Reconstructed clouds [B, N, 3] of scene [B, N, 3] and model [B, M, 3].
  torch::Tensor run(const torch::Tensor& scene, const torch::Tensor& model) {
    const auto [centres, d] = net->forward(scene, model);
    return propagate(scene, centres, d, architecture.propagation);
  }
};

std::int64_t CloudPairs::size() const {
  return points > 0
             ? static_cast<std::int64_t>(scene.size() / (3 * static_cast<std::size_t>(points)))
             : 0;
}

CloudPairs CloudPairs::subset(const std::vector<std::int64_t>& rows) const {
  CloudPairs out;
  out.points = points;
  out.model_points = model_points;
  const std::size_t n = 3 * static_cast<std::size_t>(points),
                    m = 3 * static_cast<std::size_t>(model_points);
  for (const std::int64_t r : rows) {
    const std::size_t i = static_cast<std::size_t>(r);
    out.scene.insert(out.scene.end(), scene.begin() + i * n, scene.begin() + (i + 1) * n);
    out.clean.insert(out.clean.end(), clean.begin() + i * n, clean.begin() + (i + 1) * n);
    out.model.insert(out.model.end(), model.begin() + i * m, model.begin() + (i + 1) * m);
  }
  return out;
}

Reconstructor::Reconstructor(const Architecture& a, int points, int model_points,
                             std::uint64_t seed)
    : impl_(std::make_unique<Impl>()) {
  if (a.name != "reconstructor")
    throw InputError("architecture.name", "must be reconstructor, got '" + a.name + "'");
  const auto require = [](bool ok, const std::string& key, const std::string& what) {
    if (!ok) throw InputError("architecture." + key, what);
  };
  require(points >= 32, "points", "the scene cloud needs at least 32 points");
  require(a.groups >= 2 && a.groups <= points, "groups", "must be in [2, N]");
  require(a.group_size >= 2 && a.group_size <= points, "group_size", "must be in [2, N]");
  require(a.propagation >= 1 && a.propagation <= a.groups, "propagation", "must be in [1, groups]");
  require(a.width >= 8 && a.heads >= 1 && a.width % a.heads == 0, "width",
          "must be >= 8 and a multiple of heads");
  require(a.depth >= 1 && a.decoder_depth >= 1, "depth",
          "encoder and decoder need at least one block each");
  require(model_points >= 16, "model_points", "the model cloud needs at least 16 points");
  require(a.knn >= 2 && a.knn < model_points, "knn", "must be in [2, model_points)");
  require(a.proxies >= 1 && a.proxies <= model_points, "proxies", "must be in [1, model_points]");
  keep_large_blocks();
  torch::manual_seed(seed);
  impl_->architecture = a;
  impl_->points = points;
  impl_->model_points = model_points;
  impl_->net = std::make_shared<ReconstructorNet>(a);
  impl_->net->eval();
}

Reconstructor::~Reconstructor() = default;
Reconstructor::Reconstructor(Reconstructor&&) noexcept = default;
Reconstructor& Reconstructor::operator=(Reconstructor&&) noexcept = default;

int Reconstructor::points() const { return impl_->points; }
int Reconstructor::model_points() const { return impl_->model_points; }
const Architecture& Reconstructor::architecture() const { return impl_->architecture; }
std::int64_t Reconstructor::parameters() const {
  std::int64_t n = 0;
  for (const auto& p : impl_->net->parameters()) n += p.numel();
  return n;
}

std::vector<float> Reconstructor::reconstruct(const float* scene, const float* model,
                                              std::int64_t n) const {
  torch::NoGradGuard no_grad;
  impl_->net->eval();
  const torch::Tensor out = impl_
                                ->run(impl_->clouds(scene, n, impl_->points),
                                      impl_->clouds(model, n, impl_->model_points))
                                .contiguous();
  return std::vector<float>(out.data_ptr<float>(), out.data_ptr<float>() + out.numel());
}

std::vector<Eigen::Vector3d> Reconstructor::reconstruct(
    const std::vector<Eigen::Vector3d>& scene, const std::vector<Eigen::Vector3d>& network_input,
    const std::vector<Eigen::Vector3d>& model_in_scene) const {
  const int N = impl_->points, M = impl_->model_points;
  if (static_cast<int>(network_input.size()) != N) {
    throw InputError("reconstruction", "the network takes " + std::to_string(N) + " points, got " +
                                           std::to_string(network_input.size()));
  }
  if (static_cast<int>(model_in_scene.size()) < M) {
    throw InputError("reconstruction",
                     "the model cloud has fewer than " + std::to_string(M) + " points");
  }
  // Normalise: centre on the network input's centroid, divide by the scale.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : network_input) centre += p;
  centre /= N;
  const auto pack = [&](const std::vector<Eigen::Vector3d>& points, std::size_t count) {
    std::vector<float> out(3 * count);
    for (std::size_t i = 0; i < count; ++i) {
      for (int k = 0; k < 3; ++k)
        out[3 * i + k] = static_cast<float>((points[i][k] - centre[k]) / kReconstructionScale);
    }
    return out;
  };
  std::vector<float> x = pack(network_input, static_cast<std::size_t>(N));
  std::vector<float> m = pack(model_in_scene, static_cast<std::size_t>(M));
  std::vector<float> all = pack(scene, scene.size());
  // Displacements at the centres, propagated to every scene point.
  torch::NoGradGuard no_grad;
  impl_->net->eval();
  const auto [centres, d] =
      impl_->net->forward(impl_->clouds(x.data(), 1, N), impl_->clouds(m.data(), 1, M));
  const torch::Tensor moved =
      propagate(impl_->clouds(all.data(), 1, static_cast<int>(scene.size())), centres, d,
                impl_->architecture.propagation)
          .contiguous();
  const float* p = moved.data_ptr<float>();
  std::vector<Eigen::Vector3d> out(scene.size());
  for (std::size_t i = 0; i < scene.size(); ++i) {
    out[i] = centre + kReconstructionScale * Eigen::Vector3d(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
  }
  return out;
}

void Reconstructor::save(const std::string& path, const ModelMeta& meta) const {
  const std::vector<std::int64_t> shape{impl_->points, 3, impl_->model_points};
  if (meta.kind != "reconstructor" || meta.architecture.name != "reconstructor" ||
      meta.input_shape != shape) {
    throw InputError(path, "the metadata does not describe this reconstructor");
  }
  write_model_archive(*impl_->net, meta, path);
}

Reconstructor Reconstructor::load(const std::string& path, ModelMeta* meta_out) {
  torch::serialize::InputArchive archive;
  const ModelMeta meta = read_model_archive(path, "reconstructor", archive);
  if (meta.input_shape.size() != 3) throw InputError(path, "its input shape is not [N, 3, M]");
  Reconstructor r(meta.architecture, static_cast<int>(meta.input_shape[0]),
                  static_cast<int>(meta.input_shape[2]), 0);
  load_model_weights(*r.impl_->net, archive, path);
  if (meta_out) *meta_out = meta;
  return r;
}

std::vector<float> propagate_displacements(const std::vector<float>& points,
                                           const std::vector<float>& centres,
                                           const std::vector<float>& displacements, int k) {
  const std::int64_t P = static_cast<std::int64_t>(points.size() / 3),
                     I = static_cast<std::int64_t>(centres.size() / 3);
  if (points.size() % 3 || centres.size() % 3 || displacements.size() != centres.size() || k < 1 ||
      k > I) {
    throw InputError("propagation", "points [P, 3], centres and displacements [I, 3], 1 <= k <= I");
  }
  torch::NoGradGuard no_grad;
  const auto view = [](const std::vector<float>& v, std::int64_t n) {
    return torch::from_blob(const_cast<float*>(v.data()), {1, n, 3}, torch::kFloat32);
  };
  const torch::Tensor out =
      propagate(view(points, P), view(centres, I), view(displacements, I), k).contiguous();
  return std::vector<float>(out.data_ptr<float>(), out.data_ptr<float>() + out.numel());
}

double chamfer_distance(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.empty() || b.empty() || a.size() % 3 || b.size() % 3)
    throw InputError("chamfer", "two non-empty clouds [n, 3]");
  torch::NoGradGuard no_grad;
  const torch::Tensor ta = torch::from_blob(const_cast<float*>(a.data()),
                                            {1, static_cast<std::int64_t>(a.size() / 3), 3});
  const torch::Tensor tb = torch::from_blob(const_cast<float*>(b.data()),
                                            {1, static_cast<std::int64_t>(b.size() / 3), 3});
  return chamfer(ta, tb).item<double>();
}

TrainResult train_reconstructor(Reconstructor& network, const CloudPairs& train,
                                const CloudPairs& validation, const TrainSettings& s) {
  keep_large_blocks();
  const auto check = [&](const CloudPairs& c, const char* what) {
    if (c.points != network.points() || c.model_points != network.model_points()) {
      throw InputError(what, "clouds do not have the network's sizes");
    }
    const std::size_t n = static_cast<std::size_t>(c.size());
    if (c.scene.size() != n * 3 * c.points || c.clean.size() != c.scene.size() ||
        c.model.size() != n * 3 * c.model_points) {
      throw InputError(what, "scene, clean and model clouds are truncated");
    }
    for (const auto* v : {&c.scene, &c.clean, &c.model}) {
      if (std::any_of(v->begin(), v->end(), [](float x) { return !std::isfinite(x); })) {
        throw InputError(what, "clouds hold non-finite values");
      }
    }
  };
  check(train, "training data");
  check(validation, "validation data");
  if (train.size() < 2) throw InputError("training data", "needs at least 2 examples");
  if (s.epochs < 1 || s.batch_size < 2)
    throw InputError("training", "epochs >= 1 and batch_size >= 2");
  set_threads(s.threads);
  torch::manual_seed(s.seed);
  std::mt19937_64 rng(s.seed);
  Reconstructor::Impl& impl = network.impl();
  auto& net = *impl.net;
  torch::optim::AdamW optimizer(
      net.parameters(), torch::optim::AdamWOptions(s.learning_rate).weight_decay(s.weight_decay));
  const std::int64_t N = train.points, M = train.model_points;

  // Mean validation Chamfer, in batches.
  const auto validate = [&] {
    torch::NoGradGuard no_grad;
    net.eval();
    double sum = 0.0;
    for (std::int64_t at = 0; at < validation.size(); at += s.batch_size) {
      const std::int64_t n = std::min<std::int64_t>(s.batch_size, validation.size() - at);
      const torch::Tensor rec = impl.run(impl.clouds(validation.scene.data() + at * N * 3, n, N),
                                         impl.clouds(validation.model.data() + at * M * 3, n, M));
      sum += chamfer(rec, impl.clouds(validation.clean.data() + at * N * 3, n, N))
                 .sum()
                 .item<double>();
    }
    return validation.size() ? sum / static_cast<double>(validation.size()) : 0.0;
  };

  TrainResult result;
  result.best_val_loss = std::numeric_limits<double>::infinity();
  std::vector<torch::Tensor> best_state;
  // Epoch 0: the untrained network (the identity), the anchor every epoch is compared with.
  if (s.on_epoch) {
    EpochReport report;
    report.epochs = s.epochs;
    report.val_loss = validate();
    s.on_epoch(report);
  }
  for (int epoch = 0; epoch < s.epochs; ++epoch) {
    const auto start = std::chrono::steady_clock::now();
    const std::vector<std::int64_t> rows = begin_epoch(optimizer, s, epoch, train.size(), rng);
    net.train();
    double loss_sum = 0.0;
    std::int64_t seen = 0;
    const std::size_t B = static_cast<std::size_t>(s.batch_size);
    const int batches = static_cast<int>(rows.size() / B) + (rows.size() % B >= 2 ? 1 : 0);
    for (int b = 0; b < batches; ++b) {
      const std::size_t first = static_cast<std::size_t>(b) * B,
                        n = std::min(rows.size() - first, B);
      const CloudPairs batch =
          train.subset(std::vector<std::int64_t>(rows.begin() + first, rows.begin() + first + n));
      const std::int64_t bn = static_cast<std::int64_t>(n);
      optimizer.zero_grad();
      const torch::Tensor rec =
          impl.run(impl.clouds(batch.scene.data(), bn, N), impl.clouds(batch.model.data(), bn, M));
      const torch::Tensor loss = chamfer(rec, impl.clouds(batch.clean.data(), bn, N)).mean();
      loss.backward();
      optimizer.step();
      loss_sum += loss.item<double>() * static_cast<double>(n);
      seen += bn;
      if (s.on_batch) s.on_batch(b + 1, batches, loss_sum / static_cast<double>(seen));
    }
    EpochReport report;
    report.epoch = epoch + 1;
    report.epochs = s.epochs;
    report.loss = seen ? loss_sum / static_cast<double>(seen) : 0.0;
    report.val_loss = validation.size() ? validate() : report.loss;
    report.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    report.best = report.val_loss < result.best_val_loss;
    if (report.best) {
      result.best_val_loss = report.val_loss;
      result.best_epoch = report.epoch;
      best_state = snapshot_state(net);
    }
    result.epochs.push_back(report);
    if (s.on_epoch) s.on_epoch(report);
  }
  restore_state(net, best_state);  // back to the best epoch's weights and statistics
  return result;
}

}  // namespace posetriage::core::learning
