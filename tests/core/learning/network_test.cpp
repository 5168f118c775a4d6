// The learned models on small synthetic problems: training lowers the loss and beats chance,
// files round-trip exactly, and bad shapes, values and files are refused with clear errors.

#include "core/learning/network.hpp"

#include "core/learning/torch_network.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "core/error.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::core::learning {
namespace {

// Two Gaussian blobs in 4-d features, class = which blob.
Examples blobs(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> noise(0.0f, 0.6f);
  Examples e;
  e.shape = {4};
  for (int i = 0; i < n; ++i) {
    const int y = i % 2;
    for (int k = 0; k < 4; ++k)
      e.x.push_back((y ? 1.0f : -1.0f) * (k < 2 ? 1.0f : 0.0f) + noise(rng));
    e.y.push_back(y);
  }
  return e;
}

// Clouds of N points on a sphere (class 0), a cube's faces (1) or a flat disc (2), randomly turned.
Examples shapes(int n, int points, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  Examples e;
  e.shape = {points, 3};
  for (int i = 0; i < n; ++i) {
    const int y = i % 3;
    const Eigen::Matrix3f R =
        Eigen::AngleAxisf(3.0f * u(rng),
                          Eigen::Vector3f(u(rng), u(rng), u(rng) + 2.0f).normalized())
            .toRotationMatrix();
    for (int p = 0; p < points; ++p) {
      Eigen::Vector3f v(u(rng), u(rng), u(rng));
      if (y == 0) v.normalize();
      if (y == 1) {
        int axis = 0;
        v.cwiseAbs().maxCoeff(&axis);
        v[axis] = v[axis] > 0 ? 1.0f : -1.0f;
      }
      if (y == 2) v.z() = 0.0f;
      v = R * v;
      for (int k = 0; k < 3; ++k) e.x.push_back(v[k]);
    }
    e.y.push_back(y);
  }
  return e;
}

double accuracy(const Network& net, const Examples& e) {
  const std::vector<std::int64_t> p = predict(net, e);
  int right = 0;
  for (std::size_t i = 0; i < p.size(); ++i) right += p[i] == e.y[i];
  return static_cast<double>(right) / static_cast<double>(p.size());
}

TEST(Learning, TheDetectorMlpLearnsSeparableFeatures) {
  const Examples train_set = blobs(200, 1), validation = blobs(100, 2);
  Architecture a;
  a.hidden = {16, 16};
  Network net(a, {4}, 2, 3);
  TrainSettings s;
  s.epochs = 15;
  s.batch_size = 32;
  s.learning_rate = 0.01;
  s.threads = 1;
  const TrainResult r = train(net, train_set, validation, s);
  ASSERT_EQ(r.epochs.size(), 15u);
  EXPECT_LT(r.epochs.back().loss, 0.6 * r.epochs.front().loss);
  EXPECT_GT(accuracy(net, validation), 0.9);
  EXPECT_DOUBLE_EQ(accuracy(net, validation),
                   r.best_val_accuracy);  // the best epoch's weights are kept
}

// The plain C++ forward pass of an MLP gives LibTorch's probabilities, for trained and fresh
// nets of several depths and widths, with and without dropout, on inputs over a wide range.
TEST(Learning, MlpForwardEqualsTheLibTorchModule) {
  const Examples train_set = blobs(200, 1), validation = blobs(50, 2);
  std::mt19937_64 rng(4);
  std::normal_distribution<float> wide(0.0f, 5.0f);
  for (const std::vector<int>& hidden : {std::vector<int>{}, {16}, {64, 64}, {7, 33, 5}}) {
    for (const double dropout : {0.0, 0.1}) {
      Architecture a;
      a.hidden = hidden;
      a.dropout = dropout;
      Network net(a, {4}, 3, 5);
      if (hidden.size() == 2) {
        TrainSettings s;
        s.epochs = 3;
        s.threads = 1;
        Examples three = train_set;
        for (std::size_t i = 0; i < three.y.size(); i += 5) three.y[i] = 2;
        train(net, three, validation, s);
      }
      const MlpForward forward(net.dense_layers());
      ASSERT_EQ(forward.inputs(), 4);
      ASSERT_EQ(forward.classes(), 3);
      for (int trial = 0; trial < 50; ++trial) {
        const float x[4] = {wide(rng), wide(rng), wide(rng), wide(rng)};
        float p[3];
        forward.probabilities(x, p);
        const std::vector<float> expected = net.probabilities(x, 1);
        for (int c = 0; c < 3; ++c)
          EXPECT_NEAR(p[c], expected[static_cast<std::size_t>(c)], 1e-6) << hidden.size();
      }
    }
  }
  // Point networks have no dense layers to run this way; layers that do not chain are refused.
  Architecture pointnet;
  pointnet.name = "pointnet";
  EXPECT_TRUE(Network(pointnet, {64, 3}, 3, 1).dense_layers().empty());
  EXPECT_THROW(MlpForward({}), InputError);
  std::vector<DenseLayer> layers = Network(Architecture{}, {4}, 2, 1).dense_layers();
  ASSERT_EQ(layers.size(), 3u);
  layers[1].inputs = 65;
  EXPECT_THROW(MlpForward{layers}, InputError);
  layers = Network(Architecture{}, {4}, 2, 1).dense_layers();
  layers[2].bias.pop_back();
  EXPECT_THROW(MlpForward{layers}, InputError);
}

class PointModels : public ::testing::TestWithParam<const char*> {};

TEST_P(PointModels, LearnToTellShapesApartBeyondChance) {
  const Examples train_set = shapes(90, 64, 4), validation = shapes(45, 64, 5);
  Architecture a;
  a.name = GetParam();
  a.knn = 8;
  a.groups = 16;
  a.group_size = 8;
  a.width = 32;
  a.depth = 2;
  a.heads = 2;
  a.dropout = 0.0;
  Network net(a, {64, 3}, 3, 6);
  TrainSettings s;
  s.epochs = 8;
  s.batch_size = 16;
  s.learning_rate = 0.003;
  s.threads = 1;
  int augmented = 0;
  s.augment = [&](float*, std::int64_t row, std::mt19937_64&) {
    EXPECT_LT(row, train_set.size());
    ++augmented;
  };
  const TrainResult r = train(net, train_set, validation, s);
  EXPECT_EQ(augmented, 8 * 90);
  EXPECT_LT(r.epochs.back().loss, r.epochs.front().loss) << GetParam();
  EXPECT_GT(r.best_val_accuracy, 0.6) << GetParam();  // chance: 1/3
}

// Clouds of the same random blob whose 4th channel (a per-point residual) is near 0 (class 0),
// near 0.1 (1) or near 0.2 (2): only that channel tells them apart.
Examples residual_clouds(int n, int points, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), r(0.0f, 0.03f);
  Examples e;
  e.shape = {points, 4};
  for (int i = 0; i < n; ++i) {
    const int y = i % 3;
    for (int p = 0; p < points; ++p) {
      for (int k = 0; k < 3; ++k) e.x.push_back(u(rng));
      e.x.push_back(0.1f * static_cast<float>(y) + r(rng));
    }
    e.y.push_back(y);
  }
  return e;
}

TEST_P(PointModels, TakeFourChannelsAndLearnFromTheFourth) {
  Architecture a;
  a.name = GetParam();
  a.knn = 8;
  a.groups = 16;
  a.group_size = 8;
  a.width = 32;
  a.depth = 2;
  a.heads = 2;
  a.dropout = 0.0;
  Network net(a, {32, 4}, 3, 9);
  EXPECT_EQ(net.input_shape(), (std::vector<std::int64_t>{32, 4}));
  // A forward pass: finite logits, and the 4th channel is an input (changing it changes them).
  Examples e = residual_clouds(6, 32, 10);
  const std::vector<float> before = net.logits(e.x.data(), 6);
  ASSERT_EQ(before.size(), 6u * 3);
  for (const float v : before) EXPECT_TRUE(std::isfinite(v));
  for (std::size_t i = 3; i < e.x.size(); i += 4) e.x[i] += 0.5f;
  EXPECT_NE(net.logits(e.x.data(), 6), before) << GetParam();
  // A tiny training on the 4th channel alone beats chance.
  const Examples train_set = residual_clouds(90, 32, 11), validation = residual_clouds(45, 32, 12);
  TrainSettings s;
  s.epochs = 8;
  s.batch_size = 16;
  s.learning_rate = 0.003;
  s.threads = 1;
  const TrainResult r = train(net, train_set, validation, s);
  EXPECT_GT(r.best_val_accuracy, 0.6) << GetParam();  // chance: 1/3
}

INSTANTIATE_TEST_SUITE_P(Architectures, PointModels,
                         ::testing::Values("pointnet", "dgcnn", "pointbert"));

ModelMeta meta_of(const Network& net, const std::string& kind) {
  ModelMeta m;
  m.kind = kind;
  m.architecture = net.architecture();
  for (int c = 0; c < net.classes(); ++c) m.classes.push_back("c" + std::to_string(c));
  m.input_shape = net.input_shape();
  m.feature_mean = {1.0f, 2.0f};
  m.feature_std = {0.5f, 0.25f};
  m.threshold = 0.37;
  m.training_config = "model:\n  architecture: pointbert\n";
  m.data_hash = "abc";
  return m;
}

TEST(Learning, ModelFilesRoundTripAndRefuseWhatTheyAreNot) {
  testing::TempDir dir;
  Architecture a;
  a.name = "pointbert";
  a.groups = 8;
  a.group_size = 8;
  a.width = 32;
  a.depth = 2;
  a.heads = 4;
  const Network net(a, {64, 3}, 3, 7);
  const Examples e = shapes(5, 64, 8);
  const std::string path = dir.file("model.pt");
  net.save(path, meta_of(net, "attributor"));
  ModelMeta meta;
  const Network back = Network::load(path, "attributor", &meta);
  EXPECT_EQ(back.logits(e.x.data(), 5), net.logits(e.x.data(), 5));  // bit-identical outputs
  EXPECT_EQ(meta.classes, meta_of(net, "attributor").classes);
  EXPECT_EQ(meta.threshold, 0.37);
  EXPECT_EQ(meta.feature_std, (std::vector<float>{0.5f, 0.25f}));
  EXPECT_EQ(meta.architecture.groups, 8);
  EXPECT_EQ(meta.input, "cloud");
  EXPECT_EQ(back.parameters(), net.parameters());
  // The wrong kind, another format version, not a model, a truncated file, no file.
  try {
    Network::load(path, "detector", nullptr);
    FAIL();
  } catch (const InputError& err) {
    EXPECT_NE(std::string(err.what()).find("holds a attributor model, not the detector asked for"),
              std::string::npos)
        << err.what();
  }
  ModelMeta future = meta_of(net, "attributor");
  future.format_version = ModelMeta::kFormatVersion + 1;
  net.save(dir.file("future.pt"), future);
  EXPECT_THROW(Network::load(dir.file("future.pt"), "attributor", nullptr), InputError);
  std::ofstream(dir.file("text.pt")) << "not a model";
  EXPECT_THROW(Network::load(dir.file("text.pt"), "attributor", nullptr), InputError);
  {
    std::ifstream in(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(dir.file("cut.pt"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  EXPECT_THROW(Network::load(dir.file("cut.pt"), "attributor", nullptr), InputError);
  EXPECT_THROW(Network::load(dir.file("missing.pt"), "attributor", nullptr), InputError);
  // Metadata that does not describe the network is not written.
  ModelMeta wrong = meta_of(net, "attributor");
  wrong.classes.pop_back();
  EXPECT_THROW(net.save(dir.file("wrong.pt"), wrong), InputError);
}

TEST(Learning, ModelFilesKeepTheirInputKindAndOlderFilesAreCloud) {
  testing::TempDir dir;
  Architecture a;
  a.name = "pointnet";
  const Network net(a, {64, 4}, 3, 7);
  ModelMeta written = meta_of(net, "attributor");
  written.input = "cloud_residual";
  net.save(dir.file("residual.pt"), written);
  ModelMeta meta;
  const Network back = Network::load(dir.file("residual.pt"), "attributor", &meta);
  EXPECT_EQ(meta.input, "cloud_residual");
  EXPECT_EQ(meta.input_shape, (std::vector<std::int64_t>{64, 4}));
  EXPECT_EQ(back.input_shape(), (std::vector<std::int64_t>{64, 4}));
  // A record written before the input kind was: the scene cloud alone.
  {
    std::string json = written.to_json();
    const std::size_t at = json.find("\"input\": \"cloud_residual\",");
    ASSERT_NE(at, std::string::npos) << json;
    json.erase(at, std::string("\"input\": \"cloud_residual\",").size());
    EXPECT_EQ(ModelMeta::from_json(json).input, "cloud");
  }
}

TEST(Learning, ShapesLabelsAndValuesAreChecked) {
  Architecture mlp;
  EXPECT_THROW(Network(mlp, {4, 3}, 2, 1), InputError);  // an mlp takes a vector
  Architecture cloud;
  cloud.name = "pointnet";
  EXPECT_THROW(Network(cloud, {64, 2}, 2, 1), InputError);   // points are at least 3-d
  EXPECT_THROW(Network(cloud, {64, 17}, 2, 1), InputError);  // and carry at most 16 floats
  cloud.name = "transformer";
  EXPECT_THROW(Network(cloud, {64, 3}, 2, 1), InputError);
  Network net(mlp, {4}, 2, 1);
  Examples good = blobs(20, 1);
  Examples wide = good;
  wide.shape = {5};
  TrainSettings s;
  s.epochs = 1;
  EXPECT_THROW(train(net, wide, good, s), InputError);
  Examples bad_label = good;
  bad_label.y[3] = 2;
  EXPECT_THROW(train(net, bad_label, good, s), InputError);
  Examples nan = good;
  nan.x[5] = std::nanf("");
  EXPECT_THROW(train(net, good, nan, s), InputError);
  Examples cut = good;
  cut.x.pop_back();
  EXPECT_THROW(train(net, cut, good, s), InputError);
}

}  // namespace
}  // namespace posetriage::core::learning

namespace posetriage::core::learning {
namespace {

// A model file whose weights or metadata are broken: every one is refused on load, naming the
// file and what is wrong (before this, each loaded silently and the loop decided on NaN).
TEST(Learning, BrokenModelsAreRefusedOnLoad) {
  testing::TempDir dir;
  Architecture a;  // the detector's mlp
  const std::vector<std::int64_t> shape{2};
  const Network net(a, shape, 2, 3);
  ModelMeta meta = meta_of(net, "detector");
  auto refused = [&](const std::string& path, const std::string& expected) {
    try {
      Network::load(path, "detector", nullptr);
      ADD_FAILURE() << path << " loaded";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  // Metadata: a threshold outside [0, 1], a zero or non-finite scale, a non-finite mean.
  for (const double threshold : {9.5, -0.1, std::nan("")}) {
    ModelMeta m = meta;
    m.threshold = threshold;
    net.save(dir.file("threshold.pt"), m);
    refused(dir.file("threshold.pt"), "threshold");
  }
  for (const float scale : {0.0f, -1.0f, std::nanf("")}) {
    ModelMeta m = meta;
    m.feature_std[1] = scale;
    net.save(dir.file("scale.pt"), m);
    refused(dir.file("scale.pt"), "feature_std");
  }
  ModelMeta m = meta;
  m.feature_mean[0] = INFINITY;
  net.save(dir.file("mean.pt"), m);
  refused(dir.file("mean.pt"), "feature_mean");
  // Weights: all NaN, or a tensor of another shape than the architecture's (truncated data).
  {
    const std::shared_ptr<ClassifierNet> raw = make_net(a, shape, 2);
    torch::NoGradGuard no_grad;
    for (auto& p : raw->parameters()) p.fill_(std::nanf(""));
    write_model_archive(*raw, meta, dir.file("nan.pt"));
    refused(dir.file("nan.pt"), "NaN or infinite");
  }
  {
    const std::shared_ptr<ClassifierNet> raw = make_net(a, shape, 2);
    torch::NoGradGuard no_grad;
    raw->parameters().front().set_(torch::zeros({3}));
    write_model_archive(*raw, meta, dir.file("short.pt"));
    refused(dir.file("short.pt"), "does not have the shape");
  }
  // The unbroken file still loads.
  net.save(dir.file("good.pt"), meta);
  EXPECT_NO_THROW(Network::load(dir.file("good.pt"), "detector", nullptr));
}

}  // namespace
}  // namespace posetriage::core::learning
