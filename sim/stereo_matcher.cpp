#include "sim/stereo_matcher.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace posetriage::sim {

namespace {

using Cost = std::uint16_t;

// Population count without relying on a hardware instruction (no -march here).
inline Cost popcount(std::uint64_t x) {
  x = x - ((x >> 1) & 0x5555555555555555ULL);
  x = (x & 0x3333333333333333ULL) + ((x >> 2) & 0x3333333333333333ULL);
  x = (x + (x >> 4)) & 0x0f0f0f0f0f0f0f0fULL;
  return static_cast<Cost>((x * 0x0101010101010101ULL) >> 56);
}

// Census transform: one bit per window pixel, set where it is darker than the centre. Pixels
// whose window leaves the image get no code (they never match).
std::vector<std::uint64_t> census(const GrayImage& image, int window, std::vector<std::uint8_t>& valid) {
  const int r = window / 2;
  std::vector<std::uint64_t> codes(image.pixels.size(), 0);
  valid.assign(image.pixels.size(), 0);
  for (int v = r; v < image.height - r; ++v) {
    for (int u = r; u < image.width - r; ++u) {
      const std::uint8_t centre = image.at(u, v);
      std::uint64_t code = 0;
      for (int dv = -r; dv <= r; ++dv) {
        for (int du = -r; du <= r; ++du) {
          if (du == 0 && dv == 0) continue;
          code = (code << 1) | (image.at(u + du, v + dv) < centre ? 1u : 0u);
        }
      }
      const std::size_t i = static_cast<std::size_t>(v) * image.width + u;
      codes[i] = code;
      valid[i] = 1;
    }
  }
  return codes;
}

// Box sums of `in` ([y][x][d]) over a window x window neighbourhood, clamped at the borders,
// back into `in`; `horizontal` is working memory.
void aggregate(std::vector<Cost>& in, std::vector<Cost>& horizontal, int w, int h, int D, int window) {
  const int r = window / 2;
  std::vector<std::uint32_t> row_sum(static_cast<std::size_t>(w) * D);
  horizontal.resize(in.size());
  std::vector<Cost>& out = in;
  // Along x: a running window sum per disparity.
  for (int y = 0; y < h; ++y) {
    const Cost* src = &in[static_cast<std::size_t>(y) * w * D];
    Cost* dst = &horizontal[static_cast<std::size_t>(y) * w * D];
    std::vector<std::uint32_t> sum(D, 0);
    for (int x = -r; x < w + r; ++x) {
      const int add = x + r, drop = x - r - 1;
      if (add < w) {
        for (int d = 0; d < D; ++d) sum[d] += src[static_cast<std::size_t>(add) * D + d];
      }
      if (drop >= 0) {
        for (int d = 0; d < D; ++d) sum[d] -= src[static_cast<std::size_t>(drop) * D + d];
      }
      if (x >= 0 && x < w) {
        for (int d = 0; d < D; ++d) dst[static_cast<std::size_t>(x) * D + d] = static_cast<Cost>(sum[d]);
      }
    }
  }
  // Along y, the same on the row sums.
  const std::size_t row = static_cast<std::size_t>(w) * D;
  std::fill(row_sum.begin(), row_sum.end(), 0u);
  for (int y = -r; y < h + r; ++y) {
    const int add = y + r, drop = y - r - 1;
    if (add < h) {
      for (std::size_t k = 0; k < row; ++k) row_sum[k] += horizontal[add * row + k];
    }
    if (drop >= 0) {
      for (std::size_t k = 0; k < row; ++k) row_sum[k] -= horizontal[drop * row + k];
    }
    if (y >= 0 && y < h) {
      for (std::size_t k = 0; k < row; ++k) out[y * row + k] = static_cast<Cost>(std::min<std::uint32_t>(row_sum[k], 65535u));
    }
  }
}

// One SGM path step: L(p, d) = C(p, d) + min(L(q, d), L(q, d +- 1) + P1, min L(q) + P2) - min L(q),
// with q the previous pixel on the path. `prev` is L(q); `out` receives L(p).
void path_step(const Cost* cost, const Cost* prev, Cost* out, int D, Cost p1, Cost p2) {
  Cost prev_min = prev[0];
  for (int d = 1; d < D; ++d) prev_min = std::min(prev_min, prev[d]);
  // Costs stay far below 2^16 (aggregated Hamming <= 15 x 15 x 49, plus P2), so 16-bit
  // arithmetic cannot overflow and the interior loop vectorises.
  const Cost jump = static_cast<Cost>(prev_min + p2);
  const auto step = [&](int d, Cost left, Cost right) {
    Cost best = std::min(prev[d], jump);
    best = std::min(best, static_cast<Cost>(std::min(left, right) + p1));
    out[d] = static_cast<Cost>(cost[d] + best - prev_min);
  };
  step(0, jump, prev[1]);
  for (int d = 1; d + 1 < D; ++d) step(d, prev[d - 1], prev[d + 1]);
  step(D - 1, prev[D - 2], jump);
}

// Winner takes all over one cost curve (strided), with the uniqueness test and the parabola.
float winner(const Cost* s, std::size_t stride, int D, double uniqueness) {
  int best = 0;
  for (int d = 1; d < D; ++d) {
    if (s[d * stride] < s[best * stride]) best = d;
  }
  Cost second = std::numeric_limits<Cost>::max();
  for (int d = 0; d < D; ++d) {
    if (std::abs(d - best) > 1) second = std::min(second, s[d * stride]);
  }
  if (second != std::numeric_limits<Cost>::max() && s[best * stride] > (1.0 - uniqueness) * second) return 0.0f;
  if (best == 0 || best == D - 1) return static_cast<float>(best);
  const double a = s[(best - 1) * stride], b = s[best * stride], c = s[(best + 1) * stride];
  const double denominator = a - 2.0 * b + c;
  const double offset = denominator > 0.0 ? 0.5 * (a - c) / denominator : 0.0;
  return static_cast<float>(best + std::clamp(offset, -0.5, 0.5));
}

}  // namespace

void validate(const StereoMatcherConfig& c) {
  const auto require = [](bool ok, const std::string& key, const std::string& message) {
    if (!ok) throw core::InputError("stereo." + key, message);
  };
  require(c.max_disparity >= 16 && c.max_disparity <= 512, "max_disparity", "must be in [16, 512]");
  require(c.census_window >= 3 && c.census_window <= 7 && c.census_window % 2 == 1, "census_window",
          "must be 3, 5 or 7");
  require(c.aggregation_window >= 1 && c.aggregation_window <= 15 && c.aggregation_window % 2 == 1,
          "aggregation_window", "must be odd, 1 to 15");
  require(c.p1 >= 0.0 && c.p2 >= c.p1, "p2", "must be >= p1 >= 0");
  require(c.uniqueness >= 0.0 && c.uniqueness < 1.0, "uniqueness", "must be in [0, 1)");
  require(c.lr_max_difference >= 0, "lr_max_difference", "must be >= 0");
}

std::vector<float> match_stereo(const GrayImage& left, const GrayImage& right, const StereoMatcherConfig& config) {
  return StereoMatcher(config).match(left, right);
}

std::vector<float> StereoMatcher::match(const GrayImage& left, const GrayImage& right) {
  const StereoMatcherConfig& config = config_;
  assert(left.width == right.width && left.height == right.height);
  const int w = left.width, h = left.height, D = config.max_disparity;
  const std::size_t pixels = static_cast<std::size_t>(w) * h;
  std::vector<std::uint8_t> valid_left, valid_right;
  const std::vector<std::uint64_t> code_left = census(left, config.census_window, valid_left);
  const std::vector<std::uint64_t> code_right = census(right, config.census_window, valid_right);

  // Matching cost: Hamming distance of census codes; impossible matches cost the maximum.
  const Cost no_match = static_cast<Cost>(config.census_window * config.census_window);
  std::vector<Cost>& cost = cost_;
  cost.assign(pixels * D, no_match);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      if (!valid_left[i]) continue;
      Cost* c = &cost[i * D];
      for (int d = 0; d < D && d <= x; ++d) {
        if (valid_right[i - d]) c[d] = popcount(code_left[i] ^ code_right[i - d]);
      }
    }
  }
  aggregate(cost, scratch_, w, h, D, config.aggregation_window);

  // Semi-global matching over four paths: left to right, right to left, down, up.
  const double area = config.aggregation_window * config.aggregation_window;
  const Cost p1 = static_cast<Cost>(std::min(config.p1 * area, 16000.0));
  const Cost p2 = static_cast<Cost>(std::min(config.p2 * area, 16000.0));
  std::vector<Cost>& total = total_;
  total.assign(pixels * D, 0);
  std::vector<Cost>& line = line_;
  line.resize(static_cast<std::size_t>(std::max(w, h)) * D);
  const auto run_path = [&](int start_x, int start_y, int dx, int dy, int steps, int lines) {
    for (int l = 0; l < lines; ++l) {
      int x = dx != 0 ? start_x : l, y = dy != 0 ? start_y : l;
      for (int s = 0; s < steps; ++s, x += dx, y += dy) {
        const std::size_t i = static_cast<std::size_t>(y) * w + x;
        Cost* L = &line[static_cast<std::size_t>(s) * D];
        if (s == 0) {
          std::copy_n(&cost[i * D], D, L);
        } else {
          path_step(&cost[i * D], &line[static_cast<std::size_t>(s - 1) * D], L, D, p1, p2);
        }
        Cost* t = &total[i * D];
        for (int d = 0; d < D; ++d) t[d] = static_cast<Cost>(t[d] + L[d]);
      }
    }
  };
  run_path(0, 0, 1, 0, w, h);
  run_path(w - 1, 0, -1, 0, w, h);
  run_path(0, 0, 0, 1, h, w);
  run_path(0, h - 1, 0, -1, h, w);

  // Left and right disparities from the same volume: right pixel x at disparity d is left x + d.
  std::vector<float> disparity(pixels, 0.0f), right_disparity(pixels, 0.0f);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      const int reach = std::min(D, x + 1);
      if (valid_left[i] && reach > 2) disparity[i] = winner(&total[i * D], 1, reach, config.uniqueness);
      const int reach_right = std::min(D, w - x);
      if (valid_right[i] && reach_right > 2) {
        right_disparity[i] = winner(&total[i * D], D + 1, reach_right, config.uniqueness);
      }
    }
  }
  // Left-right consistency.
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      float& d = disparity[static_cast<std::size_t>(y) * w + x];
      const int xr = x - static_cast<int>(std::lround(d));
      if (d <= 0.0f || xr < 0 ||
          std::abs(right_disparity[static_cast<std::size_t>(y) * w + xr] - d) > config.lr_max_difference) {
        d = 0.0f;
      }
    }
  }
  if (!config.median) return disparity;
  // 3x3 median of the valid neighbours of every valid pixel.
  std::vector<float> filtered = disparity;
  for (int y = 1; y + 1 < h; ++y) {
    for (int x = 1; x + 1 < w; ++x) {
      if (disparity[static_cast<std::size_t>(y) * w + x] <= 0.0f) continue;
      float window[9];
      int n = 0;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const float d = disparity[static_cast<std::size_t>(y + dy) * w + x + dx];
          if (d > 0.0f) window[n++] = d;
        }
      }
      std::nth_element(window, window + n / 2, window + n);
      filtered[static_cast<std::size_t>(y) * w + x] = window[n / 2];
    }
  }
  return filtered;
}

}  // namespace posetriage::sim
