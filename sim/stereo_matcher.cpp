#include "sim/stereo_matcher.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>

#include "core/error.hpp"
#include "sim/parallel.hpp"
#include "sim/stereo_kernels.hpp"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace posetriage::sim {

namespace {

using stereo::Cost;
using stereo::Winner;

// Columns per chunk of the vertical paths: two volumes' worth of them over all rows stay in
// the L2 cache between the downward and the upward pass.
constexpr int kVerticalChunk = 4;

// Winner takes all with the uniqueness test on the SGM sum, then the sub-pixel offset from the
// aggregated costs round the winner (`reach` disparities); 0 where the winner is not unique.
// Census costs grow about linearly with the shift, so the fit is the equiangular one (a V with
// equal slopes, Shimizu and Okutomi 2001):
// offset = (a(-1) - a(+1)) / (2 (max(a(-1), a(+1)) - a(0))). A parabola on the SGM sum, whose P1
// term favours whole disparities, locked to them (-16 mm at 1.5 m).
float disparity_of(const Winner& win, int reach, double uniqueness) {
  if (win.second != 0xffff && win.best_cost > (1.0 - uniqueness) * win.second) return 0.0f;
  const int best = win.best;
  if (best == 0 || best == reach - 1) return static_cast<float>(best);
  const double before = win.around[0], at = win.around[1], after = win.around[2];
  const double slope = std::max(before, after) - at;
  const double offset = slope > 0.0 ? 0.5 * (before - after) / slope : 0.0;
  return static_cast<float>(best + std::clamp(offset, -0.5, 0.5));
}

// Median of the n valid values of a 3 x 3 window: the (n / 2)-th smallest. A full window goes
// through a fixed exchange network (Paeth's median of 9), the others through insertion sort.
float median_of(float* window, int n) {
  if (n == 9) {
    float* p = window;
    const auto sort2 = [](float& a, float& b) {
      const float lo = std::min(a, b), hi = std::max(a, b);
      a = lo;
      b = hi;
    };
    sort2(p[1], p[2]), sort2(p[4], p[5]), sort2(p[7], p[8]);
    sort2(p[0], p[1]), sort2(p[3], p[4]), sort2(p[6], p[7]);
    sort2(p[1], p[2]), sort2(p[4], p[5]), sort2(p[7], p[8]);
    sort2(p[0], p[3]), sort2(p[5], p[8]), sort2(p[4], p[7]);
    sort2(p[3], p[6]), sort2(p[1], p[4]), sort2(p[2], p[5]);
    sort2(p[4], p[7]), sort2(p[4], p[2]), sort2(p[6], p[4]);
    sort2(p[4], p[2]);
    return p[4];
  }
  for (int i = 1; i < n; ++i) {
    const float v = window[i];
    int j = i;
    for (; j > 0 && window[j - 1] > v; --j) window[j] = window[j - 1];
    window[j] = v;
  }
  return window[n / 2];
}

// A cost volume in 2 MB aligned memory that Linux may back with huge pages: far fewer page
// faults when it is first written and TLB misses on every frame. Not value-initialised: every
// cell is written before it is read.
struct FreeVolume {
  void operator()(Cost* p) const { std::free(p); }
};
using VolumePtr = std::unique_ptr<Cost[], FreeVolume>;

VolumePtr allocate_volume(std::size_t cells) {
  constexpr std::size_t kHugePage = std::size_t{2} << 20;
  const std::size_t bytes = (cells * sizeof(Cost) + kHugePage - 1) / kHugePage * kHugePage;
  void* memory = std::aligned_alloc(kHugePage, bytes);
  if (memory == nullptr) throw std::bad_alloc();
#if defined(__linux__)
  madvise(memory, bytes, MADV_HUGEPAGE);
#endif
  return VolumePtr(static_cast<Cost*>(memory));
}

}  // namespace

// Working memory: the two cost volumes, census codes and per-thread rows.
struct StereoMatcher::Workspace {
  struct Thread {
    std::vector<Cost> ring, raw, right, right_valid, path, winner_costs;
    std::vector<std::uint32_t> winner_keys;
    std::vector<Winner> left_winners, right_winners;
    std::vector<float> right_disparity;
  };
  VolumePtr aggregated, total;
  std::size_t volume_cells = 0;
  std::vector<std::uint64_t> code_left, code_right;
  std::vector<std::uint8_t> valid_left, valid_right;
  std::vector<float> disparity;
  std::vector<Thread> threads;
};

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
  // The four path costs of a pixel, each at most the aggregated cost plus P2, share 16 bits.
  const double area = c.aggregation_window * c.aggregation_window;
  const double largest = c.census_window * c.census_window * area + std::min(c.p2 * area, 16000.0);
  require(4.0 * largest <= 65535.0, "p2",
          "with this aggregation_window the path costs overflow 16 bits");
  require(c.threads >= 1 && c.threads <= 64, "threads", "must be in [1, 64]");
}

StereoMatcher::StereoMatcher(const StereoMatcherConfig& config)
    : config_(config), work_(std::make_unique<Workspace>()) {}

StereoMatcher::~StereoMatcher() = default;

std::vector<float> match_stereo(const GrayImage& left, const GrayImage& right,
                                const StereoMatcherConfig& config) {
  return StereoMatcher(config).match(left, right);
}

std::vector<float> StereoMatcher::match(const GrayImage& left, const GrayImage& right) {
  const StereoMatcherConfig& config = config_;
  assert(left.width == right.width && left.height == right.height);
  assert(config.threads >= 1);
  Workspace& work = *work_;
  const int w = left.width, h = left.height, D = config.max_disparity;
  const std::size_t pixels = static_cast<std::size_t>(w) * h;
  const std::size_t row = static_cast<std::size_t>(w) * D;
  const int threads = config.threads;
  const double area = config.aggregation_window * config.aggregation_window;

  // The volumes grow to the largest frame seen.
  stereo::Volume vol;
  vol.w = w;
  vol.h = h;
  vol.D = D;
  vol.r = config.aggregation_window / 2;
  vol.no_match = static_cast<Cost>(config.census_window * config.census_window);
  vol.p1 = static_cast<Cost>(std::min(config.p1 * area, 16000.0));
  vol.p2 = static_cast<Cost>(std::min(config.p2 * area, 16000.0));
  if (work.volume_cells < pixels * D) {
    work.aggregated.reset();
    work.total.reset();
    work.aggregated = allocate_volume(pixels * D);
    work.total = allocate_volume(pixels * D);
    work.volume_cells = pixels * D;
  }
  vol.aggregated = work.aggregated.get();
  vol.total = work.total.get();
  work.code_left.resize(pixels);
  work.code_right.resize(pixels);
  work.valid_left.resize(pixels);
  work.valid_right.resize(pixels);
  work.disparity.resize(pixels);
  work.threads.resize(threads);
  for (Workspace::Thread& t : work.threads) {
    t.ring.resize((2 * vol.r + 2) * row);
    t.raw.resize(row);
    t.right.resize(3 * (w + D));
    t.right_valid.resize(w + D);
    t.path.resize(2 * kVerticalChunk * (D + 2));
    t.winner_keys.resize(w);
    t.winner_costs.resize(2 * w);
    t.left_winners.resize(w);
    t.right_winners.resize(w);
    t.right_disparity.resize(w);
  }
  const auto scratch = [&](int thread) {
    Workspace::Thread& t = work.threads[thread];
    return stereo::RowScratch{t.ring.data(), t.raw.data(), t.right.data(), t.right_valid.data(),
                              t.path.data()};
  };

  // Census codes of both images, by row bands.
  parallel_bands(threads, h, [&](int v0, int v1, int) {
    stereo::census_rows(left.pixels.data(), w, h, config.census_window, v0, v1,
                        work.code_left.data(), work.valid_left.data());
    stereo::census_rows(right.pixels.data(), w, h, config.census_window, v0, v1,
                        work.code_right.data(), work.valid_right.data());
  });
  // Hamming costs, box aggregation and the two horizontal SGM paths, by row bands; then the two
  // vertical paths, by column bands.
  parallel_bands(threads, h, [&](int y0, int y1, int thread) {
    stereo::RowScratch s = scratch(thread);
    stereo::aggregate_and_horizontal_paths(vol, work.code_left.data(), work.valid_left.data(),
                                           work.code_right.data(), work.valid_right.data(), y0, y1,
                                           s);
  });
  parallel_bands(threads, w, [&](int x0, int x1, int thread) {
    stereo::RowScratch s = scratch(thread);
    stereo::vertical_paths(vol, x0, x1, kVerticalChunk, s);
  });

  // Left and right disparities from the same volume (right pixel x at disparity d is left
  // x + d), then the left-right consistency check, row by row.
  std::vector<float>& disparity = work.disparity;
  parallel_bands(threads, h, [&](int y0, int y1, int thread) {
    Workspace::Thread& t = work.threads[thread];
    for (int y = y0; y < y1; ++y) {
      const Cost* total = vol.total + static_cast<std::size_t>(y) * row;
      const Cost* aggregated = vol.aggregated + static_cast<std::size_t>(y) * row;
      stereo::row_winners(total, aggregated, w, D, t.left_winners.data(), t.right_winners.data(),
                          t.winner_keys.data(), t.winner_costs.data());
      const std::size_t offset = static_cast<std::size_t>(y) * w;
      for (int x = 0; x < w; ++x) {
        const int reach = std::min(D, x + 1);
        disparity[offset + x] = work.valid_left[offset + x] && reach > 2
                                    ? disparity_of(t.left_winners[x], reach, config.uniqueness)
                                    : 0.0f;
        const int reach_right = std::min(D, w - x);
        t.right_disparity[x] =
            work.valid_right[offset + x] && reach_right > 2
                ? disparity_of(t.right_winners[x], reach_right, config.uniqueness)
                : 0.0f;
      }
      for (int x = 0; x < w; ++x) {
        float& d = disparity[offset + x];
        const int xr = x - static_cast<int>(std::lround(d));
        if (d <= 0.0f || xr < 0 || std::abs(t.right_disparity[xr] - d) > config.lr_max_difference) {
          d = 0.0f;
        }
      }
    }
  });
  if (!config.median) return disparity;

  // 3x3 median of the valid neighbours of every valid pixel.
  std::vector<float> filtered = disparity;
  parallel_bands(threads, h, [&](int y0, int y1, int) {
    for (int y = std::max(1, y0); y < std::min(h - 1, y1); ++y) {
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
        filtered[static_cast<std::size_t>(y) * w + x] = median_of(window, n);
      }
    }
  });
  return filtered;
}

}  // namespace posetriage::sim
