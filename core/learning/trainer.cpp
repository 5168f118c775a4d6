#include <dlfcn.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "core/error.hpp"
#include "core/learning/network.hpp"
#include "core/learning/torch_network.hpp"

namespace posetriage::core::learning {

namespace {

double accuracy(const std::vector<std::int64_t>& predicted,
                const std::vector<std::int64_t>& truth) {
  if (truth.empty()) return 0.0;
  std::size_t right = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) right += predicted[i] == truth[i];
  return static_cast<double>(right) / static_cast<double>(truth.size());
}

void check(const Network& network, const Examples& e, const char* what) {
  if (e.shape != network.input_shape())
    throw InputError(what, "examples do not have the network's input shape");
  if (static_cast<std::int64_t>(e.x.size()) != e.size() * e.width())
    throw InputError(what, "examples are truncated");
  for (const std::int64_t y : e.y) {
    if (y < 0 || y >= network.classes())
      throw InputError(what, "label " + std::to_string(y) + " out of range");
  }
  for (const float v : e.x) {
    if (!std::isfinite(v)) throw InputError(what, "examples hold non-finite values");
  }
}

}  // namespace

std::vector<torch::Tensor> snapshot_state(torch::nn::Module& net) {
  std::vector<torch::Tensor> state;
  for (const auto& p : net.parameters()) state.push_back(p.detach().clone());
  for (const auto& b : net.buffers()) state.push_back(b.detach().clone());
  return state;
}

void restore_state(torch::nn::Module& net, const std::vector<torch::Tensor>& state) {
  torch::NoGradGuard no_grad;
  std::size_t k = 0;
  for (auto& p : net.parameters()) p.copy_(state[k++]);
  for (auto& b : net.buffers()) b.copy_(state[k++]);
  net.eval();
}

std::vector<std::int64_t> begin_epoch(torch::optim::AdamW& optimizer, const TrainSettings& s,
                                      int epoch, std::int64_t size, std::mt19937_64& rng) {
  // Cosine decay of the learning rate over the epochs.
  const double lr = s.learning_rate * 0.5 * (1.0 + std::cos(M_PI * epoch / s.epochs));
  for (auto& group : optimizer.param_groups())
    static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lr);
  std::vector<std::int64_t> rows;
  if (s.epoch_rows) {
    rows = s.epoch_rows(epoch, rng);
  } else {
    rows.resize(static_cast<std::size_t>(size));
    std::iota(rows.begin(), rows.end(), 0);
  }
  std::shuffle(rows.begin(), rows.end(), rng);
  return rows;
}

void set_threads(int threads) {
  if (threads <= 0) return;
  torch::set_num_threads(threads);
  // LibTorch's thread count does not reach OpenBLAS's own pool; ask it directly where it is the
  // BLAS.
  using SetThreads = void (*)(int);
  if (auto* f = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads")))
    f(threads);
}

std::vector<std::int64_t> predict(const Network& network, const Examples& examples,
                                  int batch_size) {
  std::vector<std::int64_t> out;
  out.reserve(static_cast<std::size_t>(examples.size()));
  const std::int64_t w = examples.width(), classes = network.classes();
  for (std::int64_t start = 0; start < examples.size(); start += batch_size) {
    const std::int64_t n = std::min<std::int64_t>(batch_size, examples.size() - start);
    const std::vector<float> logits = network.logits(examples.x.data() + start * w, n);
    for (std::int64_t i = 0; i < n; ++i) {
      const auto row = logits.begin() + i * classes;
      out.push_back(std::max_element(row, row + classes) - row);
    }
  }
  return out;
}

TrainResult train(Network& network, const Examples& train_set, const Examples& validation,
                  const TrainSettings& s) {
  keep_large_blocks();
  check(network, train_set, "training data");
  check(network, validation, "validation data");
  if (train_set.size() < 2) throw InputError("training data", "needs at least 2 examples");
  if (s.epochs < 1 || s.batch_size < 2)
    throw InputError("training", "epochs >= 1 and batch_size >= 2");
  set_threads(s.threads);
  torch::manual_seed(s.seed);
  std::mt19937_64 rng(s.seed);
  const int classes = network.classes();

  // Class weights: given, or the inverse class frequency of the training set (mean 1).
  std::vector<float> weights = s.class_weights;
  if (weights.empty()) {
    std::vector<double> count(static_cast<std::size_t>(classes), 0.0);
    for (const std::int64_t y : train_set.y) count[static_cast<std::size_t>(y)] += 1.0;
    for (int c = 0; c < classes; ++c) {
      weights.push_back(count[static_cast<std::size_t>(c)] > 0
                            ? static_cast<float>(train_set.size() /
                                                 (classes * count[static_cast<std::size_t>(c)]))
                            : 0.0f);
    }
  }
  if (static_cast<int>(weights.size()) != classes)
    throw InputError("training.class_weights", "one weight per class");
  const torch::Tensor class_weights = torch::tensor(weights, torch::kFloat32);

  auto& net = *network.impl().net;
  torch::optim::AdamW optimizer(
      net.parameters(), torch::optim::AdamWOptions(s.learning_rate).weight_decay(s.weight_decay));
  const std::int64_t w = train_set.width();
  std::vector<std::int64_t> batch_shape{0};
  batch_shape.insert(batch_shape.end(), train_set.shape.begin(), train_set.shape.end());

  TrainResult result;
  result.best_val_accuracy = -1.0;
  torch::serialize::OutputArchive best_archive;
  std::vector<torch::Tensor> best_state;
  std::vector<float> batch;
  for (int epoch = 0; epoch < s.epochs; ++epoch) {
    const auto start = std::chrono::steady_clock::now();
    const std::vector<std::int64_t> rows = begin_epoch(optimizer, s, epoch, train_set.size(), rng);
    net.train();
    double loss_sum = 0.0;
    std::int64_t seen = 0, right = 0;
    const int batches = static_cast<int>(rows.size() / static_cast<std::size_t>(s.batch_size)) +
                        (rows.size() % static_cast<std::size_t>(s.batch_size) >= 2 ? 1 : 0);
    for (int b = 0; b < batches; ++b) {
      const std::size_t first =
          static_cast<std::size_t>(b) * static_cast<std::size_t>(s.batch_size);
      const std::size_t n = std::min(rows.size() - first, static_cast<std::size_t>(s.batch_size));
      batch.resize(n * static_cast<std::size_t>(w));
      std::vector<std::int64_t> labels(n);
      for (std::size_t i = 0; i < n; ++i) {
        const std::int64_t r = rows[first + i];
        std::copy(train_set.x.begin() + r * w, train_set.x.begin() + (r + 1) * w,
                  batch.begin() + static_cast<std::ptrdiff_t>(i) * w);
        if (s.augment) s.augment(batch.data() + i * static_cast<std::size_t>(w), r, rng);
        labels[i] = train_set.y[static_cast<std::size_t>(r)];
      }
      batch_shape[0] = static_cast<std::int64_t>(n);
      const torch::Tensor x = torch::from_blob(batch.data(), batch_shape, torch::kFloat32);
      const torch::Tensor y = torch::tensor(labels, torch::kLong);
      optimizer.zero_grad();
      const torch::Tensor logits = net.forward(x);
      const torch::Tensor loss = torch::nn::functional::cross_entropy(
          logits, y, torch::nn::functional::CrossEntropyFuncOptions().weight(class_weights));
      loss.backward();
      optimizer.step();
      loss_sum += loss.item<double>() * static_cast<double>(n);
      right += (logits.argmax(1) == y).sum().item<std::int64_t>();
      seen += static_cast<std::int64_t>(n);
      if (s.on_batch) s.on_batch(b + 1, batches, loss_sum / static_cast<double>(seen));
    }
    EpochReport report;
    report.epoch = epoch + 1;
    report.epochs = s.epochs;
    report.loss = seen ? loss_sum / static_cast<double>(seen) : 0.0;
    report.train_accuracy = seen ? static_cast<double>(right) / static_cast<double>(seen) : 0.0;
    report.val_accuracy = validation.size() ? accuracy(predict(network, validation), validation.y)
                                            : report.train_accuracy;
    report.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    report.best = report.val_accuracy > result.best_val_accuracy;
    if (report.best) {
      result.best_val_accuracy = report.val_accuracy;
      result.best_epoch = report.epoch;
      best_state = snapshot_state(net);
    }
    result.epochs.push_back(report);
    if (s.on_epoch) s.on_epoch(report);
  }
  restore_state(net, best_state);
  return result;
}

}  // namespace posetriage::core::learning
