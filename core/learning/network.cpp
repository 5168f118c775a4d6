// The networks (LibTorch). Point-cloud inputs are [B, N, C] (x, y, z, then C - 3 features per
// point); feature inputs [B, F].

#include "core/learning/network.hpp"

#include <torch/torch.h>

#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/learning/torch_layers.hpp"
#include "core/learning/torch_network.hpp"

namespace posetriage::core::learning {

namespace {

namespace nn = torch::nn;

// Floats per point a cloud network takes at most (x, y, z and per-point features).
constexpr std::int64_t kMaxPointChannels = 16;

// ----- failure detector -----------------------------------------------------------------

struct MlpNet : ClassifierNet {
  MlpNet(std::int64_t inputs, const Architecture& a, int classes) {
    std::int64_t width = inputs;
    for (std::size_t i = 0; i < a.hidden.size(); ++i) {
      layers->push_back(nn::Linear(width, a.hidden[i]));
      layers->push_back(nn::ReLU());
      width = a.hidden[i];
    }
    if (a.dropout > 0.0) layers->push_back(nn::Dropout(a.dropout));
    layers->push_back(nn::Linear(width, classes));
    register_module("layers", layers);
  }
  torch::Tensor forward(torch::Tensor x) override { return layers->forward(x); }
  nn::Sequential layers;
};

// ----- PointNet: shared MLP 64-64-128-1024, max-pool, 512-256 head ----------------------

nn::Sequential classifier_head(std::int64_t in, const std::vector<std::int64_t>& hidden,
                               double dropout, int classes, bool leaky) {
  nn::Sequential s;
  for (const std::int64_t h : hidden) {
    s->push_back(nn::Linear(nn::LinearOptions(in, h).bias(false)));
    s->push_back(nn::BatchNorm1d(h));
    if (leaky) {
      s->push_back(nn::LeakyReLU(nn::LeakyReLUOptions().negative_slope(0.2)));
    } else {
      s->push_back(nn::ReLU());
    }
    if (dropout > 0.0) s->push_back(nn::Dropout(dropout));
    in = h;
  }
  s->push_back(nn::Linear(in, classes));
  return s;
}

struct PointNetNet : ClassifierNet {
  PointNetNet(const Architecture& a, std::int64_t channels, int classes)
      : features(shared_mlp({channels, 64, 64, 128, 1024})),
        head(classifier_head(1024, {512, 256}, a.dropout, classes, false)) {
    register_module("features", features);
    register_module("head", head);
  }
  torch::Tensor forward(torch::Tensor x) override {
    const std::int64_t B = x.size(0), N = x.size(1), C = x.size(2);
    const torch::Tensor f =
        features->forward(x.reshape({B * N, C})).view({B, N, -1});  // [B, N, 1024]
    return head->forward(std::get<0>(f.max(1)));
  }
  nn::Sequential features, head;
};

// ----- DGCNN: EdgeConv 64-64-128-256 on kNN graphs recomputed per layer, 1024-d embedding ---

struct DgcnnNet : ClassifierNet {
  DgcnnNet(const Architecture& a, std::int64_t channels, int classes) : k(a.knn) {
    const std::int64_t widths[] = {channels, 64, 64, 128, 256};
    for (int i = 0; i < 4; ++i) {
      edges.push_back(register_module("edge" + std::to_string(i),
                                      std::make_shared<EdgeConv>(widths[i], widths[i + 1])));
    }
    embed = register_module(
        "embed", nn::Sequential(nn::Conv1d(nn::Conv1dOptions(512, 1024, 1).bias(false)),
                                nn::BatchNorm1d(1024),
                                nn::LeakyReLU(nn::LeakyReLUOptions().negative_slope(0.2))));
    head = register_module("head", classifier_head(2048, {512, 256}, a.dropout, classes, true));
  }
  torch::Tensor forward(torch::Tensor x) override {
    torch::Tensor f = x.transpose(1, 2).contiguous();
    std::vector<torch::Tensor> layers;
    for (auto& e : edges) {
      f = e->forward(f, k);
      layers.push_back(f);
    }
    const torch::Tensor g = embed->forward(torch::cat(layers, 1));  // [B, 1024, N]
    return head->forward(torch::cat({std::get<0>(g.max(2)), g.mean(2)}, 1));
  }
  int k;
  std::vector<std::shared_ptr<EdgeConv>> edges;
  nn::Sequential embed{nullptr}, head{nullptr};
};

// ----- PointBERT-style transformer ------------------------------------------------------

struct PointBertNet : ClassifierNet {
  PointBertNet(const Architecture& a, std::int64_t channels, int classes)
      : groups(a.groups), group_size(a.group_size) {
    if (a.width % a.heads != 0)
      throw InputError("architecture", "width must be a multiple of heads");
    // Mini-PointNet tokenizer (per group), on the local x, y, z and the point's other channels.
    first = register_module("first", tokenizer_first(channels));
    second = register_module("second", tokenizer_second(a.width));
    position = register_module(
        "position", nn::Sequential(nn::Linear(3, 128), nn::GELU(), nn::Linear(128, a.width)));
    cls_token = register_parameter("cls_token", torch::zeros({1, 1, a.width}));
    cls_position = register_parameter("cls_position", torch::randn({1, 1, a.width}) * 0.02);
    for (int i = 0; i < a.depth; ++i) {
      const double drop = a.depth > 1 ? a.drop_path * i / (a.depth - 1) : a.drop_path;
      blocks.push_back(register_module("block" + std::to_string(i),
                                       std::make_shared<Block>(a.width, a.heads, drop)));
    }
    norm = register_module("norm", nn::LayerNorm(nn::LayerNormOptions({a.width})));
    head = register_module("head", classifier_head(2 * a.width, {256}, 0.5, classes, false));
  }
  torch::Tensor forward(torch::Tensor x) override {
    const std::int64_t B = x.size(0);
    torch::Tensor centres;
    torch::Tensor tokens = group_tokens(x, groups, group_size, first, second, centres);
    const torch::Tensor pos = position->forward(centres);
    tokens = torch::cat({cls_token.expand({B, -1, -1}), tokens}, 1);
    const torch::Tensor positions = torch::cat({cls_position.expand({B, -1, -1}), pos}, 1);
    for (auto& b : blocks)
      tokens = b->forward(tokens + positions);  // positions re-added at every block
    tokens = norm->forward(tokens);
    const torch::Tensor summary =
        torch::cat({tokens.select(1, 0), std::get<0>(tokens.slice(1, 1).max(1))}, 1);
    return head->forward(summary);
  }
  int groups, group_size;
  nn::Sequential first{nullptr}, second{nullptr}, position{nullptr}, head{nullptr};
  torch::Tensor cls_token, cls_position;
  std::vector<std::shared_ptr<Block>> blocks;
  nn::LayerNorm norm{nullptr};
};

nlohmann::json architecture_json(const Architecture& a) {
  return {{"name", a.name},
          {"hidden", a.hidden},
          {"dropout", a.dropout},
          {"knn", a.knn},
          {"groups", a.groups},
          {"group_size", a.group_size},
          {"width", a.width},
          {"depth", a.depth},
          {"heads", a.heads},
          {"drop_path", a.drop_path},
          {"decoder_depth", a.decoder_depth},
          {"proxies", a.proxies},
          {"propagation", a.propagation}};
}

Architecture architecture_from(const nlohmann::json& j) {
  Architecture a;
  a.name = j.at("name").get<std::string>();
  a.hidden = j.at("hidden").get<std::vector<int>>();
  a.dropout = j.at("dropout").get<double>();
  a.knn = j.at("knn").get<int>();
  a.groups = j.at("groups").get<int>();
  a.group_size = j.at("group_size").get<int>();
  a.width = j.at("width").get<int>();
  a.depth = j.at("depth").get<int>();
  a.heads = j.at("heads").get<int>();
  a.drop_path = j.at("drop_path").get<double>();
  // Added with the reconstructor; classifier files written before it do not carry them.
  a.decoder_depth = j.value("decoder_depth", a.decoder_depth);
  a.proxies = j.value("proxies", a.proxies);
  a.propagation = j.value("propagation", a.propagation);
  return a;
}

}  // namespace

std::string ModelMeta::to_json() const {
  return nlohmann::json{{"kind", kind},
                        {"format_version", format_version},
                        {"architecture", architecture_json(architecture)},
                        {"classes", classes},
                        {"input_shape", input_shape},
                        {"input", input},
                        {"feature_mean", feature_mean},
                        {"feature_std", feature_std},
                        {"normalisation", normalisation},
                        {"threshold", threshold},
                        {"label_source", label_source},
                        {"training_config", training_config},
                        {"data_hash", data_hash},
                        {"created_by", created_by},
                        {"training_report", training_report}}
      .dump(2);
}

ModelMeta ModelMeta::from_json(const std::string& text) {
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    ModelMeta m;
    m.kind = j.at("kind").get<std::string>();
    m.format_version = j.at("format_version").get<int>();
    m.architecture = architecture_from(j.at("architecture"));
    m.classes = j.at("classes").get<std::vector<std::string>>();
    m.input_shape = j.at("input_shape").get<std::vector<std::int64_t>>();
    // Recorded since the residual input; files written before it take the scene cloud alone.
    m.input = j.value("input", std::string("cloud"));
    // JSON has no NaN or infinity: they were written as null.
    for (const char* key : {"feature_mean", "feature_std", "threshold"}) {
      const nlohmann::json& v = j.at(key);
      for (const auto& x : v.is_array() ? v : nlohmann::json::array({v})) {
        if (!x.is_number())
          throw InputError("model file",
                           std::string(key) + " holds a value that is not a finite number");
      }
    }
    m.feature_mean = j.at("feature_mean").get<std::vector<float>>();
    m.feature_std = j.at("feature_std").get<std::vector<float>>();
    m.normalisation = j.at("normalisation").get<std::string>();
    m.threshold = j.at("threshold").get<double>();
    m.label_source = j.at("label_source").get<std::string>();
    m.training_config = j.at("training_config").get<std::string>();
    m.data_hash = j.at("data_hash").get<std::string>();
    m.created_by = j.at("created_by").get<std::string>();
    m.training_report = j.at("training_report").get<std::string>();
    return m;
  } catch (const nlohmann::json::exception& e) {
    throw InputError("model file", std::string("its metadata record does not parse: ") + e.what());
  }
}

std::int64_t Examples::width() const {
  std::int64_t w = 1;
  for (const std::int64_t s : shape) w *= s;
  return w;
}

Examples Examples::subset(const std::vector<std::int64_t>& rows) const {
  Examples out;
  out.shape = shape;
  const std::int64_t w = width();
  out.x.reserve(rows.size() * static_cast<std::size_t>(w));
  for (const std::int64_t r : rows) {
    out.x.insert(out.x.end(), x.begin() + r * w, x.begin() + (r + 1) * w);
    out.y.push_back(y[static_cast<std::size_t>(r)]);
  }
  return out;
}

std::shared_ptr<ClassifierNet> make_net(const Architecture& a,
                                        const std::vector<std::int64_t>& shape, int classes) {
  if (classes < 2) throw InputError("architecture", "a classifier needs at least 2 classes");
  if (a.name == "mlp") {
    if (shape.size() != 1 || shape[0] < 1)
      throw InputError("architecture", "mlp takes a feature vector [F]");
    return std::make_shared<MlpNet>(shape[0], a, classes);
  }
  if (shape.size() != 2 || shape[1] < 3 || shape[1] > kMaxPointChannels || shape[0] < 32) {
    throw InputError("architecture", a.name + " takes a cloud [N, C] with N >= 32 and 3 <= C <= " +
                                         std::to_string(kMaxPointChannels));
  }
  const std::int64_t channels = shape[1];
  if (a.name == "pointnet") return std::make_shared<PointNetNet>(a, channels, classes);
  if (a.name == "dgcnn") {
    if (a.knn < 2 || a.knn >= shape[0]) throw InputError("architecture.knn", "must be in [2, N)");
    return std::make_shared<DgcnnNet>(a, channels, classes);
  }
  if (a.name == "pointbert") {
    if (a.groups < 2 || a.groups > shape[0] || a.group_size < 2 || a.group_size > shape[0] ||
        a.depth < 1 || a.heads < 1 || a.width < 8) {
      throw InputError("architecture",
                       "pointbert needs 2 <= groups, group_size <= N, depth >= 1, heads >= 1");
    }
    return std::make_shared<PointBertNet>(a, channels, classes);
  }
  throw InputError("architecture.name",
                   "must be mlp, pointnet, dgcnn or pointbert, got '" + a.name + "'");
}

// Activations of point networks are tens to hundreds of MB. glibc serves such blocks with mmap and
// returns them on free, so every batch page-faults its buffers in again (measured: one PointNet
// epoch 127 s with 44 % system time, against 22 s with the heap kept). Keep them in the heap.
void keep_large_blocks() {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_TOP_PAD, 512 << 20);
}

Network::Network(const Architecture& architecture, const std::vector<std::int64_t>& input_shape,
                 int classes, std::uint64_t seed)
    : impl_(std::make_unique<Impl>()) {
  keep_large_blocks();
  torch::manual_seed(seed);
  impl_->architecture = architecture;
  impl_->input_shape = input_shape;
  impl_->classes = classes;
  impl_->net = make_net(architecture, input_shape, classes);
  impl_->net->eval();
}

Network::~Network() = default;
Network::Network(Network&&) noexcept = default;
Network& Network::operator=(Network&&) noexcept = default;

torch::Tensor Network::Impl::batch(const float* x, std::int64_t n) const {
  std::vector<std::int64_t> shape{n};
  shape.insert(shape.end(), input_shape.begin(), input_shape.end());
  return torch::from_blob(const_cast<float*>(x), shape, torch::kFloat32);
}

std::vector<float> Network::logits(const float* x, std::int64_t n) const {
  torch::NoGradGuard no_grad;
  impl_->net->eval();
  const torch::Tensor out = impl_->net->forward(impl_->batch(x, n)).contiguous();
  return std::vector<float>(out.data_ptr<float>(), out.data_ptr<float>() + out.numel());
}

std::vector<float> Network::probabilities(const float* x, std::int64_t n) const {
  torch::NoGradGuard no_grad;
  impl_->net->eval();
  const torch::Tensor out = torch::softmax(impl_->net->forward(impl_->batch(x, n)), 1).contiguous();
  return std::vector<float>(out.data_ptr<float>(), out.data_ptr<float>() + out.numel());
}

std::int64_t Network::parameters() const {
  std::int64_t n = 0;
  for (const auto& p : impl_->net->parameters()) n += p.numel();
  return n;
}
std::vector<DenseLayer> Network::dense_layers() const {
  std::vector<DenseLayer> layers;
  const auto* mlp = dynamic_cast<const MlpNet*>(impl_->net.get());
  if (mlp == nullptr) return layers;
  for (const auto& module : mlp->layers->children()) {
    const auto* linear = module->as<nn::Linear>();
    if (linear == nullptr) continue;
    DenseLayer d;
    const torch::Tensor w = linear->weight.detach().contiguous();
    const torch::Tensor b = linear->bias.detach().contiguous();
    d.outputs = static_cast<int>(w.size(0));
    d.inputs = static_cast<int>(w.size(1));
    d.weight.assign(w.data_ptr<float>(), w.data_ptr<float>() + w.numel());
    d.bias.assign(b.data_ptr<float>(), b.data_ptr<float>() + b.numel());
    layers.push_back(std::move(d));
  }
  return layers;
}

MlpForward::MlpForward(std::vector<DenseLayer> layers) : layers_(std::move(layers)) {
  if (layers_.empty()) throw InputError("mlp", "has no layers");
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    const DenseLayer& l = layers_[i];
    if (l.inputs < 1 || l.outputs < 1 ||
        l.weight.size() != static_cast<std::size_t>(l.inputs) * l.outputs ||
        l.bias.size() != static_cast<std::size_t>(l.outputs) ||
        (i > 0 && l.inputs != layers_[i - 1].outputs)) {
      throw InputError("mlp", "layer " + std::to_string(i) + " does not fit its neighbours");
    }
    widest_ = std::max({widest_, l.inputs, l.outputs});
  }
}

void MlpForward::probabilities(const float* x, float* out) const {
  std::vector<float> a(x, x + inputs()), b(static_cast<std::size_t>(widest_));
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    const DenseLayer& l = layers_[i];
    const bool last = i + 1 == layers_.size();
    for (int o = 0; o < l.outputs; ++o) {
      const float* w = l.weight.data() + static_cast<std::size_t>(o) * l.inputs;
      float sum = l.bias[static_cast<std::size_t>(o)];
      for (int k = 0; k < l.inputs; ++k) sum += w[k] * a[static_cast<std::size_t>(k)];
      b[static_cast<std::size_t>(o)] = last ? sum : std::max(sum, 0.0f);
    }
    a.assign(b.begin(), b.begin() + l.outputs);
  }
  // Softmax, shifted by the largest logit.
  const float top = *std::max_element(a.begin(), a.end());
  float total = 0.0f;
  for (int c = 0; c < classes(); ++c)
    total += out[c] = std::exp(a[static_cast<std::size_t>(c)] - top);
  for (int c = 0; c < classes(); ++c) out[c] /= total;
}

int Network::classes() const { return impl_->classes; }
const std::vector<std::int64_t>& Network::input_shape() const { return impl_->input_shape; }
const Architecture& Network::architecture() const { return impl_->architecture; }

void write_model_archive(torch::nn::Module& net, const ModelMeta& meta, const std::string& path) {
  torch::serialize::OutputArchive archive;
  net.save(archive);
  archive.write("posetriage_meta", c10::IValue(meta.to_json()));
  const std::string partial = path + ".partial";
  try {
    archive.save_to(partial);
  } catch (const c10::Error& e) {
    std::error_code ec;
    std::filesystem::remove(partial, ec);
    throw InputError(path, std::string("cannot write the model: ") +
                               std::string(e.what_without_backtrace()).substr(0, 200));
  }
  std::error_code ec;
  std::filesystem::rename(partial, path, ec);
  if (ec) {
    std::filesystem::remove(partial, ec);
    throw InputError(path, "cannot write the model: " + ec.message());
  }
}

ModelMeta read_model_archive(const std::string& path, const std::string& expected_kind,
                             torch::serialize::InputArchive& archive) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, "no such model file");
  c10::IValue record;
  try {
    archive.load_from(path);
    if (!archive.try_read("posetriage_meta", record) || !record.isString()) {
      throw InputError(path, "is a LibTorch archive without a posetriage metadata record");
    }
  } catch (const c10::Error& e) {
    throw InputError(path, "is not a posetriage model file (" +
                               std::string(e.what_without_backtrace()).substr(0, 200) + ")");
  }
  ModelMeta meta;
  try {
    meta = ModelMeta::from_json(record.toStringRef());
  } catch (const InputError& e) {
    throw InputError(path, e.what());
  }
  if (meta.format_version != ModelMeta::kFormatVersion) {
    throw InputError(path, "model format version " + std::to_string(meta.format_version) +
                               ", this build reads " + std::to_string(ModelMeta::kFormatVersion));
  }
  if (meta.kind != expected_kind) {
    throw InputError(path,
                     "holds a " + meta.kind + " model, not the " + expected_kind + " asked for");
  }
  // The normalisation and the decision threshold are used as they are: they must make sense.
  if (!(meta.threshold >= 0.0 && meta.threshold <= 1.0)) {
    throw InputError(path, "its threshold " + std::to_string(meta.threshold) + " is not in [0, 1]");
  }
  if (meta.feature_mean.size() != meta.feature_std.size()) {
    throw InputError(path, "feature_mean and feature_std have different lengths");
  }
  for (std::size_t k = 0; k < meta.feature_std.size(); ++k) {
    if (!std::isfinite(meta.feature_mean[k]) ||
        !(std::isfinite(meta.feature_std[k]) && meta.feature_std[k] > 0.0f)) {
      throw InputError(path, "feature " + std::to_string(k) +
                                 ": the mean must be finite and the scale (feature_std) > 0");
    }
  }
  for (const std::int64_t d : meta.input_shape) {
    if (d < 1 || d > (1 << 20))
      throw InputError(path, "its input shape has a size outside [1, 2^20]");
  }
  return meta;
}

void load_model_weights(torch::nn::Module& net, torch::serialize::InputArchive& archive,
                        const std::string& path) {
  // LibTorch replaces each tensor by the stored one whatever its shape, so the shapes the
  // architecture declares are taken before loading and compared after.
  std::vector<std::pair<std::string, std::vector<std::int64_t>>> declared;
  for (const auto& p : net.named_parameters())
    declared.emplace_back(p.key(), p.value().sizes().vec());
  for (const auto& b : net.named_buffers()) declared.emplace_back(b.key(), b.value().sizes().vec());
  try {
    net.load(archive);
  } catch (const c10::Error& e) {
    throw InputError(path, "its weights do not fit its architecture (" +
                               std::string(e.what_without_backtrace()).substr(0, 200) + ")");
  }
  std::map<std::string, torch::Tensor> loaded;
  for (const auto& p : net.named_parameters()) loaded[p.key()] = p.value();
  for (const auto& b : net.named_buffers()) loaded[b.key()] = b.value();
  for (const auto& [name, shape] : declared) {
    const auto it = loaded.find(name);
    if (it == loaded.end() || it->second.sizes().vec() != shape) {
      throw InputError(path,
                       "weight '" + name + "' does not have the shape its architecture declares");
    }
    if (it->second.is_floating_point() && !torch::isfinite(it->second).all().item<bool>()) {
      throw InputError(path, "weight '" + name + "' holds NaN or infinite values");
    }
  }
  net.eval();
}

void Network::save(const std::string& path, const ModelMeta& meta) const {
  if (static_cast<int>(meta.classes.size()) != impl_->classes ||
      meta.input_shape != impl_->input_shape ||
      meta.architecture.name != impl_->architecture.name) {
    throw InputError(path, "the metadata does not describe this network");
  }
  write_model_archive(*impl_->net, meta, path);
}

Network Network::load(const std::string& path, const std::string& expected_kind,
                      ModelMeta* meta_out) {
  torch::serialize::InputArchive archive;
  const ModelMeta meta = read_model_archive(path, expected_kind, archive);
  Network network(meta.architecture, meta.input_shape, static_cast<int>(meta.classes.size()), 0);
  load_model_weights(*network.impl_->net, archive, path);
  if (meta_out) *meta_out = meta;
  return network;
}

}  // namespace posetriage::core::learning
