#include "sim/stereo_kernels.hpp"

#include <algorithm>
#include <utility>

// Each kernel is compiled twice, for the x86-64 baseline and for x86-64-v3 (AVX2, POPCNT), and
// the loader picks the one the CPU runs. Both do the same integer arithmetic, so the result does
// not depend on the CPU. -march=native builds and other compilers get one plain version.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__AVX2__)
#define POSETRIAGE_KERNEL __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define POSETRIAGE_KERNEL
#endif

#if defined(__GNUC__)
#define POSETRIAGE_INLINE inline __attribute__((always_inline))
#else
#define POSETRIAGE_INLINE inline
#endif

namespace posetriage::sim::stereo {

namespace {

// Population count; compilers turn this pattern into the POPCNT instruction where there is one.
POSETRIAGE_INLINE Cost popcount(std::uint64_t x) {
  x = x - ((x >> 1) & 0x5555555555555555ULL);
  x = (x & 0x3333333333333333ULL) + ((x >> 2) & 0x3333333333333333ULL);
  x = (x + (x >> 4)) & 0x0f0f0f0f0f0f0f0fULL;
  return static_cast<Cost>((x * 0x0101010101010101ULL) >> 56);
}

POSETRIAGE_INLINE Cost min_of(const Cost* __restrict s, int n) {
  Cost m = 0xffff;
  for (int d = 0; d < n; ++d) m = std::min(m, s[d]);
  return m;
}

POSETRIAGE_INLINE Cost path_cost(Cost cost, Cost same, Cost lower, Cost upper, Cost jump, Cost prev_min, Cost p1) {
  const Cost best = std::min(std::min(same, jump), static_cast<Cost>(std::min(lower, upper) + p1));
  return static_cast<Cost>(cost + best - prev_min);
}

// One SGM path step, Hirschmueller (2008) Eq. (13):
// L(p, d) = C(p, d) + min(L(q, d), L(q, d -+ 1) + P1, min_k L(q, k) + P2) - min_k L(q, k),
// with q the previous pixel on the path; `prev_min` is min_k L(q, k). Writes L(p) to `out`,
// stores it to (kAdd false) or adds it to (kAdd true) `sum`, and returns min_k L(p, k). Costs
// stay below 2^16 (validate() bounds them), so 16-bit lanes cannot overflow.
template <bool kAdd>
POSETRIAGE_INLINE Cost path_step(const Cost* __restrict cost, const Cost* __restrict prev,
                                 Cost prev_min, Cost* __restrict out, Cost* __restrict sum, int D,
                                 Cost p1, Cost p2) {
  const Cost jump = static_cast<Cost>(prev_min + p2);
  Cost v = path_cost(cost[0], prev[0], jump, prev[1], jump, prev_min, p1);
  out[0] = v;
  sum[0] = kAdd ? static_cast<Cost>(sum[0] + v) : v;
  Cost m = v;
  for (int d = 1; d + 1 < D; ++d) {
    const Cost x = path_cost(cost[d], prev[d], prev[d - 1], prev[d + 1], jump, prev_min, p1);
    out[d] = x;
    sum[d] = kAdd ? static_cast<Cost>(sum[d] + x) : x;
    m = std::min(m, x);
  }
  v = path_cost(cost[D - 1], prev[D - 1], prev[D - 2], jump, jump, prev_min, p1);
  out[D - 1] = v;
  sum[D - 1] = kAdd ? static_cast<Cost>(sum[D - 1] + v) : v;
  return std::min(m, v);
}

// The first pixel of a path: L(p, d) = C(p, d).
template <bool kAdd>
POSETRIAGE_INLINE Cost path_start(const Cost* __restrict cost, Cost* __restrict out, Cost* __restrict sum, int D) {
  for (int d = 0; d < D; ++d) {
    out[d] = cost[d];
    sum[d] = kAdd ? static_cast<Cost>(sum[d] + cost[d]) : cost[d];
  }
  return min_of(cost, D);
}

// Hamming costs of row y: raw[x D + d] = popcount(left(x) ^ right(x - d)), no_match where
// either code is invalid or x - d leaves the image.
POSETRIAGE_INLINE void row_costs(const Volume& vol, const std::uint64_t* code_left, const std::uint8_t* valid_left,
                                 const std::uint64_t* code_right, const std::uint8_t* valid_right, int y,
                                 RowScratch& s) {
  const int w = vol.w, D = vol.D;
  const std::size_t offset = static_cast<std::size_t>(y) * w;
  // Right codes reversed, so that right(x - d) runs forwards in d: right(x - d) = rev[w - 1 - x + d].
  for (int j = 0; j < w; ++j) {
    s.right[j] = code_right[offset + w - 1 - j];
    s.right_valid[j] = valid_right[offset + w - 1 - j] ? 0xffff : 0;
  }
  std::fill(s.right + w, s.right + w + D, 0);
  std::fill(s.right_valid + w, s.right_valid + w + D, 0);
  const Cost no_match = vol.no_match;
  for (int x = 0; x < w; ++x) {
    Cost* __restrict c = s.raw + static_cast<std::size_t>(x) * D;
    if (!valid_left[offset + x]) {
      std::fill(c, c + D, no_match);
      continue;
    }
    const std::uint64_t code = code_left[offset + x];
    const std::uint64_t* __restrict rev = s.right + (w - 1 - x);
    const Cost* __restrict mask = s.right_valid + (w - 1 - x);
    for (int d = 0; d < D; ++d) {
      const Cost m = mask[d];
      c[d] = static_cast<Cost>((popcount(code ^ rev[d]) & m) | (no_match & ~m));
    }
  }
}

// Box sum along x of one cost row, clamped at the border: out(x) = sum of in(x') over
// |x' - x| <= r inside the row.
POSETRIAGE_INLINE void box_row(const Cost* __restrict in, int w, int D, int r, Cost* __restrict out) {
  Cost* __restrict sum = out;  // out(0) doubles as the running sum
  std::fill(sum, sum + D, 0);
  for (int x = 0; x <= std::min(r, w - 1); ++x) {
    const Cost* __restrict c = in + static_cast<std::size_t>(x) * D;
    for (int d = 0; d < D; ++d) sum[d] = static_cast<Cost>(sum[d] + c[d]);
  }
  for (int x = 1; x < w; ++x) {
    const Cost* __restrict before = out + static_cast<std::size_t>(x - 1) * D;
    Cost* __restrict o = out + static_cast<std::size_t>(x) * D;
    const Cost* __restrict add = x + r < w ? in + static_cast<std::size_t>(x + r) * D : nullptr;
    const Cost* __restrict drop = x - r - 1 >= 0 ? in + static_cast<std::size_t>(x - r - 1) * D : nullptr;
    if (add && drop) {
      for (int d = 0; d < D; ++d) o[d] = static_cast<Cost>(before[d] + add[d] - drop[d]);
    } else if (add) {
      for (int d = 0; d < D; ++d) o[d] = static_cast<Cost>(before[d] + add[d]);
    } else if (drop) {
      for (int d = 0; d < D; ++d) o[d] = static_cast<Cost>(before[d] - drop[d]);
    } else {
      std::copy(before, before + D, o);
    }
  }
}

// The ring slot of row y's horizontal box sums.
POSETRIAGE_INLINE Cost* ring_row(const RowScratch& s, std::size_t row, int y, int slots) {
  return s.ring + static_cast<std::size_t>(y % slots) * row;
}

// Hamming costs of row y, box-summed along x into its ring slot.
POSETRIAGE_INLINE void box_into_ring(const Volume& vol, const std::uint64_t* code_left, const std::uint8_t* valid_left,
                                     const std::uint64_t* code_right, const std::uint8_t* valid_right, int y, int slots,
                                     RowScratch& s) {
  row_costs(vol, code_left, valid_left, code_right, valid_right, y, s);
  box_row(s.raw, vol.w, vol.D, vol.r, ring_row(s, static_cast<std::size_t>(vol.w) * vol.D, y, slots));
}

POSETRIAGE_INLINE Winner winner(const Cost* __restrict s, int reach) {
  // The first lowest cost: the minimum of (cost, d) pairs packed into one word.
  std::uint32_t key = 0xffffffffu;
  for (int d = 0; d < reach; ++d) key = std::min(key, (static_cast<std::uint32_t>(s[d]) << 16) | static_cast<std::uint32_t>(d));
  Winner result;
  result.best = static_cast<int>(key & 0xffffu);
  result.best_cost = static_cast<Cost>(key >> 16);
  result.second = std::min(min_of(s, std::max(0, result.best - 1)),
                           min_of(s + std::min(reach, result.best + 2), std::max(0, reach - result.best - 2)));
  return result;
}

// The aggregated costs round a winner, consecutive disparities `step` apart in memory.
POSETRIAGE_INLINE void fill_around(Winner& win, const Cost* a, std::size_t step, int reach) {
  for (int k = -1; k <= 1; ++k) {
    const int d = win.best + k;
    win.around[k + 1] = d >= 0 && d < reach ? a[static_cast<std::size_t>(d) * step] : 0;
  }
}

}  // namespace

POSETRIAGE_KERNEL
void census_rows(const std::uint8_t* image, int w, int h, int window, int v0, int v1, std::uint64_t* codes,
                 std::uint8_t* valid) {
  const int r = window / 2;
  for (int v = v0; v < v1; ++v) {
    std::uint64_t* __restrict code = codes + static_cast<std::size_t>(v) * w;
    std::uint8_t* __restrict ok = valid + static_cast<std::size_t>(v) * w;
    std::fill(code, code + w, 0);
    std::fill(ok, ok + w, 0);
    if (v < r || v >= h - r || w <= 2 * r) continue;
    const std::uint8_t* __restrict centre = image + static_cast<std::size_t>(v) * w;
    // One window offset at a time over the whole row, so that the loop over u vectorises.
    for (int dv = -r; dv <= r; ++dv) {
      for (int du = -r; du <= r; ++du) {
        if (du == 0 && dv == 0) continue;
        const std::uint8_t* __restrict other = image + static_cast<std::size_t>(v + dv) * w + du;
        for (int u = r; u < w - r; ++u) code[u] = (code[u] << 1) | static_cast<std::uint64_t>(other[u] < centre[u]);
      }
    }
    std::fill(ok + r, ok + w - r, 1);
  }
}

POSETRIAGE_KERNEL
void aggregate_and_horizontal_paths(const Volume& vol, const std::uint64_t* code_left, const std::uint8_t* valid_left,
                                    const std::uint64_t* code_right, const std::uint8_t* valid_right, int y0, int y1,
                                    RowScratch& s) {
  const int w = vol.w, h = vol.h, D = vol.D, r = vol.r;
  const std::size_t row = static_cast<std::size_t>(w) * D;
  const int slots = 2 * r + 2;
  for (int y = y0; y < y1; ++y) {
    Cost* __restrict a = vol.aggregated + static_cast<std::size_t>(y) * row;
    if (y == y0) {
      // The band's first row: the whole vertical window.
      std::fill(a, a + row, 0);
      for (int yy = std::max(0, y - r); yy <= std::min(h - 1, y + r); ++yy) {
        box_into_ring(vol, code_left, valid_left, code_right, valid_right, yy, slots, s);
        const Cost* __restrict b = ring_row(s, row, yy, slots);
        for (std::size_t k = 0; k < row; ++k) a[k] = static_cast<Cost>(a[k] + b[k]);
      }
    } else {
      // Then a running sum: the row entering the window in, the row leaving it out.
      const Cost* __restrict before = a - row;
      std::copy(before, before + row, a);
      if (y + r < h) {
        box_into_ring(vol, code_left, valid_left, code_right, valid_right, y + r, slots, s);
        const Cost* __restrict b = ring_row(s, row, y + r, slots);
        for (std::size_t k = 0; k < row; ++k) a[k] = static_cast<Cost>(a[k] + b[k]);
      }
      if (y - r - 1 >= 0) {
        const Cost* __restrict b = ring_row(s, row, y - r - 1, slots);
        for (std::size_t k = 0; k < row; ++k) a[k] = static_cast<Cost>(a[k] - b[k]);
      }
    }

    // Left to right stores the path cost, right to left adds its own.
    Cost* t = vol.total + static_cast<std::size_t>(y) * row;
    Cost* prev = s.path;
    Cost* cur = s.path + D;
    Cost m = path_start<false>(a, prev, t, D);
    for (int x = 1; x < w; ++x) {
      m = path_step<false>(a + static_cast<std::size_t>(x) * D, prev, m, cur, t + static_cast<std::size_t>(x) * D,
                           D, vol.p1, vol.p2);
      std::swap(prev, cur);
    }
    const std::size_t last = static_cast<std::size_t>(w - 1) * D;
    m = path_start<true>(a + last, prev, t + last, D);
    for (int x = w - 2; x >= 0; --x) {
      m = path_step<true>(a + static_cast<std::size_t>(x) * D, prev, m, cur, t + static_cast<std::size_t>(x) * D,
                          D, vol.p1, vol.p2);
      std::swap(prev, cur);
    }
  }
}

POSETRIAGE_KERNEL
void vertical_paths(const Volume& vol, int x0, int x1, int chunk, RowScratch& s) {
  const int h = vol.h, D = vol.D;
  const std::size_t row = static_cast<std::size_t>(vol.w) * D;
  constexpr int kMaxChunk = 64;
  chunk = std::clamp(chunk, 1, kMaxChunk);
  Cost mins[kMaxChunk];
  for (int cx = x0; cx < x1; cx += chunk) {
    const int n = std::min(chunk, x1 - cx);
    // Top to bottom, then bottom to top, over the same columns while they are in cache.
    for (const int dy : {1, -1}) {
      Cost* prev = s.path;
      Cost* cur = s.path + static_cast<std::size_t>(chunk) * D;
      int y = dy > 0 ? 0 : h - 1;
      const std::size_t start = static_cast<std::size_t>(y) * row + static_cast<std::size_t>(cx) * D;
      for (int k = 0; k < n; ++k) {
        const std::size_t i = start + static_cast<std::size_t>(k) * D;
        mins[k] = path_start<true>(vol.aggregated + i, prev + static_cast<std::size_t>(k) * D, vol.total + i, D);
      }
      for (int step = 1; step < h; ++step) {
        y += dy;
        const std::size_t base = static_cast<std::size_t>(y) * row + static_cast<std::size_t>(cx) * D;
        for (int k = 0; k < n; ++k) {
          const std::size_t i = base + static_cast<std::size_t>(k) * D, j = static_cast<std::size_t>(k) * D;
          mins[k] = path_step<true>(vol.aggregated + i, prev + j, mins[k], cur + j, vol.total + i, D, vol.p1, vol.p2);
        }
        std::swap(prev, cur);
      }
    }
  }
}

POSETRIAGE_KERNEL
void row_winners(const Cost* total, const Cost* aggregated, int w, int D, Winner* left, Winner* right,
                 Cost* sheared) {
  for (int x = 0; x < w; ++x) {
    const std::size_t i = static_cast<std::size_t>(x) * D;
    const int reach = std::min(D, x + 1);
    left[x] = winner(total + i, reach);
    fill_around(left[x], aggregated + i, 1, reach);
  }
  // The right image's curves lie on the diagonals: right pixel xr at disparity d is left xr + d.
  for (int xr = 0; xr < w; ++xr) {
    const std::size_t i = static_cast<std::size_t>(xr) * D;
    const int reach = std::min(D, w - xr);
    Cost* __restrict out = sheared + i;
    const Cost* __restrict in = total + i;
    for (int d = 0; d < reach; ++d) out[d] = in[static_cast<std::size_t>(d) * (D + 1)];
    right[xr] = winner(out, reach);
    fill_around(right[xr], aggregated + i, D + 1, reach);
  }
}

}  // namespace posetriage::sim::stereo
