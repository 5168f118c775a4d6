// The reconstruction network: the propagation formula on hand-made cases, the Chamfer distance's
// known answers, a few training steps that lower the loss, exact file round trips, and refusal
// of bad sizes and foreign files.

#include "core/learning/reconstructor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "core/error.hpp"
#include "tests/support/small_reconstructor.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::core::learning {
namespace {

Architecture small() { return testing::small_reconstructor(); }

TEST(Propagation, MatchesTheInverseDistanceFormula) {
  // Three centres on the x axis with known displacements, points between and beside them.
  const std::vector<float> centres{0, 0, 0, 1, 0, 0, 3, 0, 0};
  const std::vector<float> d{0.1f, 0, 0, 0, 0.2f, 0, 0, 0, -0.3f};
  const std::vector<float> points{0.25f, 0, 0, 2, 1, 0, -1, 0.5f, 0.5f};
  for (int k = 1; k <= 3; ++k) {
    const std::vector<float> moved = propagate_displacements(points, centres, d, k);
    for (int p = 0; p < 3; ++p) {
      const Eigen::Vector3d q(points[3 * p], points[3 * p + 1], points[3 * p + 2]);
      // The k nearest centres by brute force, alpha = 1 / distance.
      std::vector<std::pair<double, int>> by_distance;
      for (int c = 0; c < 3; ++c)
        by_distance.push_back({(q - Eigen::Vector3d(centres[3 * c], 0, 0)).norm(), c});
      std::sort(by_distance.begin(), by_distance.end());
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      double total = 0.0;
      for (int j = 0; j < k; ++j) {
        const int c = by_distance[j].second;
        sum += Eigen::Vector3d(d[3 * c], d[3 * c + 1], d[3 * c + 2]) / by_distance[j].first;
        total += 1.0 / by_distance[j].first;
      }
      const Eigen::Vector3d expected = q + sum / total;
      for (int i = 0; i < 3; ++i)
        EXPECT_NEAR(moved[3 * p + i], expected[i], 1e-5) << "k " << k << " point " << p;
    }
  }
}

TEST(Propagation, ACentreMovesByItsOwnDisplacement) {
  const std::vector<float> centres{0, 0, 0, 1, 0, 0};
  const std::vector<float> d{0.1f, 0.2f, 0.3f, -1, -1, -1};
  const std::vector<float> moved = propagate_displacements({1, 0, 0, 0, 0, 0}, centres, d, 2);
  EXPECT_FLOAT_EQ(moved[0], 0.0f);
  EXPECT_FLOAT_EQ(moved[1], -1.0f);
  EXPECT_FLOAT_EQ(moved[3], 0.1f);
  EXPECT_FLOAT_EQ(moved[5], 0.3f);
  EXPECT_THROW(propagate_displacements({0, 0, 0}, centres, d, 3), InputError);
}

TEST(Chamfer, KnownAnswers) {
  const std::vector<float> a{0, 0, 0, 1, 0, 0};
  EXPECT_NEAR(chamfer_distance(a, a), 0.0, 1e-6);
  // Shifted by 0.5 along y: every nearest distance is 0.5 both ways.
  EXPECT_NEAR(chamfer_distance(a, {0, 0.5f, 0, 1, 0.5f, 0}), 1.0, 1e-6);
  // One far outlier in b: D(a->b) = 0, D(b->a) = (0 + 0 + 3) / 3.
  EXPECT_NEAR(chamfer_distance(a, {0, 0, 0, 1, 0, 0, 4, 0, 0}), 1.0, 1e-6);
  EXPECT_THROW(chamfer_distance({}, a), InputError);
}

// Clouds on the faces of random boxes; the distorted cloud is the clean one moved by `shift`.
CloudPairs boxes(int n, int points, int model_points, std::uint64_t seed,
                 const Eigen::Vector3f& shift = {0, 0, 0.3f}) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  CloudPairs c;
  c.points = points;
  c.model_points = model_points;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3f half(0.5f + 0.3f * u(rng), 0.4f + 0.2f * u(rng), 0.3f + 0.1f * u(rng));
    const auto surface = [&] {
      Eigen::Vector3f v(u(rng), u(rng), u(rng));
      int axis = 0;
      v.cwiseAbs().maxCoeff(&axis);
      v[axis] = v[axis] > 0 ? 1.0f : -1.0f;
      return Eigen::Vector3f(v.cwiseProduct(half));
    };
    for (int p = 0; p < points; ++p) {
      const Eigen::Vector3f v = surface();
      for (int k = 0; k < 3; ++k) {
        c.clean.push_back(v[k]);
        c.scene.push_back(v[k] + shift[k]);
      }
    }
    for (int p = 0; p < model_points; ++p) {
      const Eigen::Vector3f v = surface();
      for (int k = 0; k < 3; ++k) c.model.push_back(v[k]);
    }
  }
  return c;
}

double mean_chamfer(const CloudPairs& c, const std::vector<float>& clouds) {
  const std::size_t w = 3 * static_cast<std::size_t>(c.points);
  double sum = 0.0;
  for (std::int64_t i = 0; i < c.size(); ++i) {
    sum += chamfer_distance(
        std::vector<float>(clouds.begin() + i * w, clouds.begin() + (i + 1) * w),
        std::vector<float>(c.clean.begin() + i * w, c.clean.begin() + (i + 1) * w));
  }
  return sum / static_cast<double>(c.size());
}

TEST(Reconstructor, StartsAtTheIdentityAndTrainingLowersTheChamferDistance) {
  set_threads(1);
  const CloudPairs train_set = boxes(32, 64, 32, 1), validation = boxes(8, 64, 32, 2);
  Architecture a = small();
  a.groups = 8;
  Reconstructor net(a, 64, 32, 7);
  // Zero-initialised displacement head: the untrained network returns its input.
  const std::vector<float> out =
      net.reconstruct(validation.scene.data(), validation.model.data(), validation.size());
  for (std::size_t i = 0; i < out.size(); ++i) ASSERT_FLOAT_EQ(out[i], validation.scene[i]);
  const double before = mean_chamfer(validation, validation.scene);
  TrainSettings s;
  s.epochs = 12;
  s.batch_size = 8;
  s.learning_rate = 3e-3;
  const TrainResult r = train_reconstructor(net, train_set, validation, s);
  ASSERT_EQ(r.epochs.size(), 12u);
  EXPECT_LT(r.epochs.back().loss, 0.7 * r.epochs.front().loss);
  // The kept weights are the best epoch's, and they undo most of the shift on unseen clouds.
  const double after = mean_chamfer(
      validation,
      net.reconstruct(validation.scene.data(), validation.model.data(), validation.size()));
  EXPECT_NEAR(after, r.best_val_loss, 1e-5);
  EXPECT_LT(after, 0.5 * before) << "validation Chamfer of the input " << before;
}

TEST(Reconstructor, FilesRoundTripAndForeignFilesAreRefused) {
  const testing::TempDir dir;
  Reconstructor net(small(), 128, 64, 3);
  ModelMeta meta;
  meta.kind = "reconstructor";
  meta.architecture = small();
  meta.input_shape = {128, 3, 64};
  const std::string path = (dir.path() / "r.pt").string();
  net.save(path, meta);
  ModelMeta read;
  const Reconstructor back = Reconstructor::load(path, &read);
  EXPECT_EQ(back.points(), 128);
  EXPECT_EQ(back.model_points(), 64);
  EXPECT_EQ(read.architecture.proxies, 8);
  const CloudPairs c = boxes(2, 128, 64, 5);
  EXPECT_EQ(net.reconstruct(c.scene.data(), c.model.data(), 2),
            back.reconstruct(c.scene.data(), c.model.data(), 2));
  // A classifier file is not a reconstructor; metadata that does not describe it is not written.
  Network classifier(Architecture{}, {4}, 2, 1);
  ModelMeta cm;
  cm.kind = "detector";
  cm.classes = {"fail", "success"};
  cm.input_shape = {4};
  classifier.save((dir.path() / "d.pt").string(), cm);
  EXPECT_THROW(Reconstructor::load((dir.path() / "d.pt").string(), nullptr), InputError);
  meta.input_shape = {256, 3, 64};
  EXPECT_THROW(net.save((dir.path() / "bad.pt").string(), meta), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "bad.pt"));
  std::ofstream(dir.path() / "junk.pt") << "not a model";
  EXPECT_THROW(Reconstructor::load((dir.path() / "junk.pt").string(), nullptr), InputError);
}

TEST(Reconstructor, RefusesSizesItCannotTake) {
  Architecture a = small();
  EXPECT_THROW(Reconstructor(a, 8, 64, 1), InputError);  // N < 32
  a.groups = 500;
  EXPECT_THROW(Reconstructor(a, 128, 64, 1), InputError);  // more centres than points
  a = small();
  a.proxies = 100;
  EXPECT_THROW(Reconstructor(a, 128, 64, 1), InputError);  // more proxies than model points
  a = small();
  a.propagation = 0;
  EXPECT_THROW(Reconstructor(a, 128, 64, 1), InputError);
  a = small();
  a.name = "pointbert";
  EXPECT_THROW(Reconstructor(a, 128, 64, 1), InputError);
  // The metric form: the network input must have exactly N points, the model at least M.
  const Reconstructor net(small(), 128, 64, 1);
  const std::vector<Eigen::Vector3d> cloud(128, Eigen::Vector3d(0.1, 0.2, 0.7));
  EXPECT_THROW(
      net.reconstruct(cloud, std::vector<Eigen::Vector3d>(100), std::vector<Eigen::Vector3d>(64)),
      InputError);
  EXPECT_THROW(net.reconstruct(cloud, cloud, std::vector<Eigen::Vector3d>(10)), InputError);
}

}  // namespace
}  // namespace posetriage::core::learning
