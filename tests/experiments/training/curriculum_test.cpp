// The curriculum over several --data folders: shares interpolate linearly between the
// configured points, the drawn examples follow them, empty folders get none, bad schedules are
// refused.

#include "experiments/training/curriculum.hpp"

#include <gtest/gtest.h>

#include <set>

#include "core/error.hpp"

namespace posetriage::experiments::training {
namespace {

// The paper's schedule in miniature: synthetic only at first, half real from epoch 10 on.
std::vector<config::CurriculumPoint> schedule() { return {{0, {1.0, 0.0}}, {10, {0.5, 0.5}}}; }

std::vector<std::vector<std::int64_t>> folders() {
  std::vector<std::vector<std::int64_t>> f(2);
  for (std::int64_t i = 0; i < 300; ++i) f[0].push_back(i);
  for (std::int64_t i = 300; i < 340; ++i) f[1].push_back(i);  // a small "real" folder
  return f;
}

TEST(Curriculum, WeightsInterpolateLinearlyAndHoldOutsideThePoints) {
  for (int epoch = 0; epoch <= 14; ++epoch) {
    const std::vector<double> w = curriculum_weights(epoch, schedule(), folders());
    const double t = std::min(1.0, epoch / 10.0);
    EXPECT_NEAR(w[0], 1.0 - 0.5 * t, 1e-12) << "epoch " << epoch;
    EXPECT_NEAR(w[1], 0.5 * t, 1e-12) << "epoch " << epoch;
  }
}

TEST(Curriculum, DrawnExamplesFollowTheSharesAndComeFromTheirFolders) {
  std::mt19937_64 rng(3);
  for (const int epoch : {0, 4, 10, 20}) {
    const std::vector<std::int64_t> rows =
        curriculum_rows(epoch, rng, schedule(), 4000, folders(), 340);
    ASSERT_EQ(rows.size(), 4000u);
    std::size_t second = 0;
    for (const std::int64_t r : rows) {
      ASSERT_TRUE(r >= 0 && r < 340);
      second += r >= 300;
    }
    const double expected = 0.5 * std::min(1.0, epoch / 10.0);
    EXPECT_NEAR(static_cast<double>(second) / rows.size(), expected, 0.03) << "epoch " << epoch;
  }
  // The small folder is reused (reshuffled) once used up: 2,000 draws from 40 examples cover all.
  const std::vector<std::int64_t> rows = curriculum_rows(20, rng, schedule(), 4000, folders(), 340);
  std::set<std::int64_t> real;
  for (const std::int64_t r : rows) {
    if (r >= 300) real.insert(r);
  }
  EXPECT_EQ(real.size(), 40u);
  // epoch_size 0: the training set's size.
  EXPECT_EQ(curriculum_rows(0, rng, schedule(), 0, folders(), 340).size(), 340u);
}

TEST(Curriculum, SameSeedSameEpoch) {
  std::mt19937_64 a(9), b(9);
  EXPECT_EQ(curriculum_rows(5, a, schedule(), 500, folders(), 340),
            curriculum_rows(5, b, schedule(), 500, folders(), 340));
}

TEST(Curriculum, EmptyFoldersGetNothingAndBadSchedulesAreRefused) {
  auto f = folders();
  f[1].clear();
  std::mt19937_64 rng(1);
  for (const std::int64_t r : curriculum_rows(15, rng, schedule(), 1000, f, 300)) EXPECT_LT(r, 300);
  f[0].clear();
  EXPECT_THROW(curriculum_rows(15, rng, schedule(), 1000, f, 0),
               core::InputError);  // no weighted folder has examples
  EXPECT_THROW(curriculum_weights(0, {{0, {1.0, 0.0, 0.0}}}, folders()),
               core::InputError);  // three weights, two folders
  EXPECT_THROW(curriculum_weights(0, {}, folders()), core::InputError);
}

}  // namespace
}  // namespace posetriage::experiments::training
