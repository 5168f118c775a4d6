#include "sim/stereo_matcher.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <utility>

#include "core/error.hpp"

namespace posetriage::sim {
namespace {

// A rectified pair of a random-dot scene with a known disparity per pixel: the right image at
// (x - d, y) shows what the left shows at (x, y). Nearer surfaces (larger d) win.
struct Pair {
  GrayImage left, right;
  std::vector<float> truth;
};

Pair make_pair(int w, int h, const std::vector<float>& disparity, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> grey(0, 255);
  // A texture twice as wide, sampled by both views at their own x.
  std::vector<std::uint8_t> texture_far(static_cast<std::size_t>(w) * h),
      texture_near(texture_far.size());
  for (auto& t : texture_far) t = static_cast<std::uint8_t>(grey(rng));
  for (auto& t : texture_near) t = static_cast<std::uint8_t>(grey(rng));
  Pair p;
  p.left = {w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h)};
  p.right = p.left;
  p.truth = disparity;
  const float d_far = *std::min_element(disparity.begin(), disparity.end());
  std::vector<float> right_depth(static_cast<std::size_t>(w) * h, -1.0f);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      const bool near = disparity[i] > d_far;
      p.left.pixels[i] = near ? texture_near[i] : texture_far[i];
    }
    // Right view: each left pixel lands at x - d; nearer ones overwrite farther ones.
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      const int xr = x - static_cast<int>(disparity[i]);
      if (xr < 0) continue;
      const std::size_t j = static_cast<std::size_t>(y) * w + xr;
      if (disparity[i] > right_depth[j]) {
        right_depth[j] = disparity[i];
        p.right.pixels[j] = p.left.pixels[i];
      }
    }
    // Right pixels nothing landed on see fresh background texture.
    for (int x = 0; x < w; ++x) {
      const std::size_t j = static_cast<std::size_t>(y) * w + x;
      if (right_depth[j] < 0.0f) p.right.pixels[j] = static_cast<std::uint8_t>(grey(rng));
    }
  }
  return p;
}

TEST(StereoMatcher, RecoversAConstantDisparity) {
  const int w = 200, h = 120;
  for (float d : {5.0f, 17.0f, 40.0f}) {
    const Pair p = make_pair(w, h, std::vector<float>(static_cast<std::size_t>(w) * h, d), 3);
    StereoMatcherConfig config;
    config.max_disparity = 64;
    const std::vector<float> got = match_stereo(p.left, p.right, config);
    int valid = 0, correct = 0, interior = 0;
    for (int y = 8; y < h - 8; ++y) {
      for (int x = 70; x < w - 8; ++x) {
        const float g = got[static_cast<std::size_t>(y) * w + x];
        ++interior;
        valid += g > 0.0f;
        correct += std::abs(g - d) < 0.25f;
      }
    }
    EXPECT_GT(valid, 0.95 * interior) << d;
    EXPECT_GT(correct, 0.95 * interior) << d;
  }
}

// A dot texture (like the projector's) seen by both views with a sub-pixel disparity d: every
// pixel integrates the bilinear interpolant of the texture over its area (quadratic B-spline
// weights), the right view shifted by d.
Pair make_subpixel_pair(int w, int h, double d, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::bernoulli_distribution dot(0.12);
  const int tw = w + 80;
  std::vector<float> texture(static_cast<std::size_t>(tw) * h, 0.0f);
  for (auto& t : texture) t = dot(rng) ? 1.0f : 0.0f;
  // Each dot a small blob: a 3 x 3 binomial blur, as the projector's.
  std::vector<float> blurred(texture.size(), 0.0f);
  for (int y = 1; y + 1 < h; ++y) {
    for (int x = 1; x + 1 < tw; ++x) {
      float sum = 0.0f;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          sum += (dx == 0 ? 2.0f : 1.0f) * (dy == 0 ? 2.0f : 1.0f) *
                 texture[static_cast<std::size_t>(y + dy) * tw + x + dx];
        }
      }
      blurred[static_cast<std::size_t>(y) * tw + x] = sum / 4.0f;
    }
  }
  texture.swap(blurred);
  const auto sample = [&](double x, int y) {
    const int x0 = static_cast<int>(std::floor(x + 0.5));
    const double t = x - x0;
    const double wx[3] = {0.5 * (0.5 - t) * (0.5 - t), 0.75 - t * t, 0.5 * (0.5 + t) * (0.5 + t)};
    double sum = 0.0;
    for (int dy = -1; dy <= 1; ++dy) {
      const int yy = std::clamp(y + dy, 0, h - 1);
      const double wy = dy == 0 ? 0.75 : 0.125;
      for (int k = 0; k < 3; ++k)
        sum += wy * wx[k] * texture[static_cast<std::size_t>(yy) * tw + x0 - 1 + k];
    }
    return static_cast<std::uint8_t>(std::lround(20.0 + 200.0 * sum));
  };
  Pair p;
  p.left = {w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h)};
  p.right = p.left;
  p.truth.assign(static_cast<std::size_t>(w) * h, static_cast<float>(d));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      p.left.pixels[static_cast<std::size_t>(y) * w + x] = sample(x + 2.0, y);
      p.right.pixels[static_cast<std::size_t>(y) * w + x] = sample(x + 2.0 + d, y);
    }
  }
  return p;
}

TEST(StereoMatcher, SubPixelDisparityDoesNotLockToWholePixels) {
  // Measured median errors: 0.000 / -0.033 / 0.000 / +0.040 / -0.030 px, and 78 to 100 % of
  // the pixels within 0.1 px. A parabola through the same three costs locks to whole pixels:
  // -0.11 px at 12.25, +0.12 px at 12.75, and only 36 to 44 % within 0.1 px there.
  const int w = 200, h = 100;
  for (double d : {12.0, 12.25, 12.5, 12.75, 20.4}) {
    const Pair p = make_subpixel_pair(w, h, d, 7);
    StereoMatcherConfig config;
    config.max_disparity = 32;
    const std::vector<float> got = match_stereo(p.left, p.right, config);
    std::vector<double> errors;
    for (int y = 8; y < h - 8; ++y) {
      for (int x = 40; x < w - 8; ++x) {
        const float g = got[static_cast<std::size_t>(y) * w + x];
        if (g > 0.0f) errors.push_back(g - d);
      }
    }
    ASSERT_GT(errors.size(), 0.95 * (h - 16) * (w - 48)) << d;
    std::sort(errors.begin(), errors.end());
    const auto close =
        std::count_if(errors.begin(), errors.end(), [](double e) { return std::abs(e) < 0.1; });
    RecordProperty("median_error_" + std::to_string(d), std::to_string(errors[errors.size() / 2]));
    EXPECT_LT(std::abs(errors[errors.size() / 2]), 0.05) << d;
    EXPECT_GT(close, 0.75 * errors.size()) << d;
  }
}

TEST(StereoMatcher, ForegroundSquareLeavesAnOcclusionBandOnItsLeft) {
  // Background at disparity 10, a square at 30: the 20 px of background left of the square that
  // the right camera cannot see must come out invalid, the square and the rest right.
  const int w = 240, h = 120;
  std::vector<float> disparity(static_cast<std::size_t>(w) * h, 10.0f);
  for (int y = 40; y < 80; ++y) {
    for (int x = 140; x < 190; ++x) disparity[static_cast<std::size_t>(y) * w + x] = 30.0f;
  }
  const Pair p = make_pair(w, h, disparity, 5);
  StereoMatcherConfig config;
  config.max_disparity = 48;
  const std::vector<float> got = match_stereo(p.left, p.right, config);
  int band_invalid = 0, band = 0, square_ok = 0, square = 0;
  for (int y = 45; y < 75; ++y) {
    for (int x = 124; x < 136; ++x) {
      ++band;
      const float g = got[static_cast<std::size_t>(y) * w + x];
      band_invalid += g <= 0.0f || std::abs(g - 10.0f) > 2.0f;
    }
    for (int x = 148; x < 182; ++x) {
      ++square;
      square_ok += std::abs(got[static_cast<std::size_t>(y) * w + x] - 30.0f) < 0.5f;
    }
  }
  EXPECT_GT(band_invalid, 0.8 * band);
  EXPECT_GT(square_ok, 0.9 * square);
}

TEST(StereoMatcher, TexturelessImagesGiveNoMatches) {
  // Uniform grey: every census code is zero, no disparity is unique.
  const GrayImage flat{100, 60, std::vector<std::uint8_t>(6000, 128)};
  StereoMatcherConfig config;
  config.max_disparity = 32;
  const std::vector<float> got = match_stereo(flat, flat, config);
  EXPECT_EQ(std::count_if(got.begin(), got.end(), [](float d) { return d > 0.0f; }), 0);
}

TEST(StereoMatcher, EveryThreadCountGivesTheSameBytes) {
  // A square in front of a background: occlusions, both borders and unique and ambiguous
  // matches; odd sizes so that the bands split unevenly. One matcher is reused across sizes.
  StereoMatcher matcher(StereoMatcherConfig{});
  for (const auto& [w, h] : {std::pair<int, int>{241, 117}, std::pair<int, int>{160, 90}}) {
    std::vector<float> disparity(static_cast<std::size_t>(w) * h, 9.0f);
    for (int y = h / 3; y < 2 * h / 3; ++y) {
      for (int x = w / 2; x < w / 2 + 40; ++x)
        disparity[static_cast<std::size_t>(y) * w + x] = 27.0f;
    }
    const Pair p = make_pair(w, h, disparity, 11);
    StereoMatcherConfig config;
    config.max_disparity = 48;
    matcher.set_config(config);
    const std::vector<float> one = matcher.match(p.left, p.right);
    EXPECT_GT(std::count_if(one.begin(), one.end(), [](float d) { return d > 0.0f; }), w * h / 2);
    for (int threads : {2, 3, 7}) {
      config.threads = threads;
      matcher.set_config(config);
      const std::vector<float> many = matcher.match(p.left, p.right);
      ASSERT_EQ(many.size(), one.size());
      EXPECT_EQ(0, std::memcmp(many.data(), one.data(), one.size() * sizeof(float)))
          << threads << " threads";
    }
  }
}

TEST(StereoMatcher, InvalidConfigNamesTheKey) {
  StereoMatcherConfig c;
  c.max_disparity = 8;
  try {
    validate(c);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.where(), "stereo.max_disparity");
  }
  c = StereoMatcherConfig{};
  c.census_window = 4;
  EXPECT_THROW(validate(c), core::InputError);
  c = StereoMatcherConfig{};
  c.p2 = 1.0;
  EXPECT_THROW(validate(c), core::InputError);
  // A 15 x 15 box with P2 = 32 per unit area would overflow the 16-bit path costs.
  c = StereoMatcherConfig{};
  c.aggregation_window = 15;
  EXPECT_THROW(validate(c), core::InputError);
  c.p2 = 8.0;
  EXPECT_NO_THROW(validate(c));
  c = StereoMatcherConfig{};
  c.threads = 0;
  try {
    validate(c);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.where(), "stereo.threads");
  }
}

}  // namespace
}  // namespace posetriage::sim
