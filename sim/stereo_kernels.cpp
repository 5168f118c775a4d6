#include "sim/stereo_kernels.hpp"

#include <algorithm>
#include <utility>

// Each kernel is compiled twice, for the x86-64 baseline and for x86-64-v3 (AVX2), and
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

// Population count of a 16-bit word, up to the step that leaves one count per byte (at most 8
// each), so that the counts of several words can be added before the last step.
POSETRIAGE_INLINE Cost byte_counts(Cost x) {
  x = static_cast<Cost>(x - ((x >> 1) & 0x5555));
  x = static_cast<Cost>((x & 0x3333) + ((x >> 2) & 0x3333));
  return static_cast<Cost>((x + (x >> 4)) & 0x0f0f);
}

// Hamming distance of two census codes of at most 48 bits, each as three 16-bit words: plain
// 16-bit lane arithmetic, which vectorises on every x86-64 (there is no vector POPCNT in AVX2).
POSETRIAGE_INLINE Cost hamming48(Cost a0, Cost a1, Cost a2, Cost b0, Cost b1, Cost b2) {
  const Cost bytes =
      static_cast<Cost>(byte_counts(a0 ^ b0) + byte_counts(a1 ^ b1) + byte_counts(a2 ^ b2));
  return static_cast<Cost>((bytes + (bytes >> 8)) & 0x3f);
}

POSETRIAGE_INLINE Cost min_of(const Cost* __restrict s, int n) {
  Cost m = 0xffff;
  for (int d = 0; d < n; ++d) m = std::min(m, s[d]);
  return m;
}

// One SGM path step, Hirschmueller (2008) Eq. (13):
// L(p, d) = C(p, d) + min(L(q, d), L(q, d -+ 1) + P1, min_k L(q, k) + P2) - min_k L(q, k),
// with q the previous pixel on the path; `prev_min` is min_k L(q, k). `prev` has room for one
// more entry at either end, set here to min_k L(q, k) + P2 (which the P1 term never beats), so
// that one loop covers every d. Writes L(p) to `out`, stores it to (kAdd false) or adds it to
// (kAdd true) `sum`, and returns min_k L(p, k). Costs stay below 2^16 (validate() bounds them),
// so 16-bit lanes cannot overflow.
template <bool kAdd>
POSETRIAGE_INLINE Cost path_step(const Cost* __restrict cost, Cost* __restrict prev, Cost prev_min,
                                 Cost* __restrict out, Cost* __restrict sum, int D, Cost p1,
                                 Cost p2) {
  const Cost jump = static_cast<Cost>(prev_min + p2);
  prev[-1] = jump;
  prev[D] = jump;
  Cost m = 0xffff;
  for (int d = 0; d < D; ++d) {
    const Cost best = std::min(std::min(prev[d], jump),
                               static_cast<Cost>(std::min(prev[d - 1], prev[d + 1]) + p1));
    const Cost x = static_cast<Cost>(cost[d] + best - prev_min);
    out[d] = x;
    sum[d] = kAdd ? static_cast<Cost>(sum[d] + x) : x;
    m = std::min(m, x);
  }
  return m;
}

// The first pixel of a path: L(p, d) = C(p, d).
template <bool kAdd>
POSETRIAGE_INLINE Cost path_start(const Cost* __restrict cost, Cost* __restrict out,
                                  Cost* __restrict sum, int D) {
  for (int d = 0; d < D; ++d) {
    out[d] = cost[d];
    sum[d] = kAdd ? static_cast<Cost>(sum[d] + cost[d]) : cost[d];
  }
  return min_of(cost, D);
}

// Hamming costs of row y: raw[x D + d] = popcount(left(x) ^ right(x - d)), no_match where
// either code is invalid or x - d leaves the image.
POSETRIAGE_INLINE void row_costs(const Volume& vol, const std::uint64_t* code_left,
                                 const std::uint8_t* valid_left, const std::uint64_t* code_right,
                                 const std::uint8_t* valid_right, int y, RowScratch& s) {
  const int w = vol.w, D = vol.D;
  const std::size_t offset = static_cast<std::size_t>(y) * w;
  // Right codes reversed, so that right(x - d) runs forwards in d: right(x - d) = rev[w - 1 - x +
  // d].
  const std::size_t plane = static_cast<std::size_t>(w) + D;
  Cost* __restrict rev0 = s.right;
  Cost* __restrict rev1 = s.right + plane;
  Cost* __restrict rev2 = s.right + 2 * plane;
  for (int j = 0; j < w; ++j) {
    const std::uint64_t code = code_right[offset + w - 1 - j];
    rev0[j] = static_cast<Cost>(code);
    rev1[j] = static_cast<Cost>(code >> 16);
    rev2[j] = static_cast<Cost>(code >> 32);
    s.right_valid[j] = valid_right[offset + w - 1 - j] ? 0xffff : 0;
  }
  for (std::size_t j = w; j < plane; ++j) rev0[j] = rev1[j] = rev2[j] = s.right_valid[j] = 0;
  const Cost no_match = vol.no_match;
  for (int x = 0; x < w; ++x) {
    Cost* __restrict c = s.raw + static_cast<std::size_t>(x) * D;
    if (!valid_left[offset + x]) {
      std::fill(c, c + D, no_match);
      continue;
    }
    const std::uint64_t code = code_left[offset + x];
    const Cost l0 = static_cast<Cost>(code), l1 = static_cast<Cost>(code >> 16),
               l2 = static_cast<Cost>(code >> 32);
    const std::size_t first = static_cast<std::size_t>(w - 1 - x);
    const Cost* __restrict r0 = rev0 + first;
    const Cost* __restrict r1 = rev1 + first;
    const Cost* __restrict r2 = rev2 + first;
    const Cost* __restrict mask = s.right_valid + first;
    for (int d = 0; d < D; ++d) {
      const Cost m = mask[d];
      c[d] = static_cast<Cost>((hamming48(l0, l1, l2, r0[d], r1[d], r2[d]) & m) | (no_match & ~m));
    }
  }
}

// Box sum along x of one cost row, clamped at the border: out(x) = sum of in(x') over
// |x' - x| <= r inside the row.
POSETRIAGE_INLINE void box_row(const Cost* __restrict in, int w, int D, int r,
                               Cost* __restrict out) {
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
    const Cost* __restrict drop =
        x - r - 1 >= 0 ? in + static_cast<std::size_t>(x - r - 1) * D : nullptr;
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
POSETRIAGE_INLINE void box_into_ring(const Volume& vol, const std::uint64_t* code_left,
                                     const std::uint8_t* valid_left,
                                     const std::uint64_t* code_right,
                                     const std::uint8_t* valid_right, int y, int slots,
                                     RowScratch& s) {
  row_costs(vol, code_left, valid_left, code_right, valid_right, y, s);
  box_row(s.raw, vol.w, vol.D, vol.r,
          ring_row(s, static_cast<std::size_t>(vol.w) * vol.D, y, slots));
}

POSETRIAGE_INLINE Winner winner(const Cost* __restrict s, int reach) {
  // The first lowest cost: the minimum of (cost, d) pairs packed into one word.
  std::uint32_t key = 0xffffffffu;
  for (int d = 0; d < reach; ++d)
    key = std::min(key, (static_cast<std::uint32_t>(s[d]) << 16) | static_cast<std::uint32_t>(d));
  Winner result;
  result.best = static_cast<int>(key & 0xffffu);
  result.best_cost = static_cast<Cost>(key >> 16);
  result.second =
      std::min(min_of(s, std::max(0, result.best - 1)),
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
void census_rows(const std::uint8_t* image, int w, int h, int window, int v0, int v1,
                 std::uint64_t* codes, std::uint8_t* valid) {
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
        for (int u = r; u < w - r; ++u)
          code[u] = (code[u] << 1) | static_cast<std::uint64_t>(other[u] < centre[u]);
      }
    }
    std::fill(ok + r, ok + w - r, 1);
  }
}

POSETRIAGE_KERNEL
void aggregate_and_horizontal_paths(const Volume& vol, const std::uint64_t* code_left,
                                    const std::uint8_t* valid_left, const std::uint64_t* code_right,
                                    const std::uint8_t* valid_right, int y0, int y1,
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
      const bool entering = y + r < h, leaving = y - r - 1 >= 0;
      if (entering)
        box_into_ring(vol, code_left, valid_left, code_right, valid_right, y + r, slots, s);
      const Cost* __restrict in = ring_row(s, row, y + r, slots);
      const Cost* __restrict out = ring_row(s, row, y - r - 1 + slots, slots);
      if (entering && leaving) {
        for (std::size_t k = 0; k < row; ++k) a[k] = static_cast<Cost>(before[k] + in[k] - out[k]);
      } else if (entering) {
        for (std::size_t k = 0; k < row; ++k) a[k] = static_cast<Cost>(before[k] + in[k]);
      } else if (leaving) {
        for (std::size_t k = 0; k < row; ++k) a[k] = static_cast<Cost>(before[k] - out[k]);
      } else {
        std::copy(before, before + row, a);
      }
    }

    // Left to right stores the path cost, right to left adds its own.
    Cost* t = vol.total + static_cast<std::size_t>(y) * row;
    Cost* prev = s.path + 1;
    Cost* cur = s.path + (D + 2) + 1;
    Cost m = path_start<false>(a, prev, t, D);
    for (int x = 1; x < w; ++x) {
      m = path_step<false>(a + static_cast<std::size_t>(x) * D, prev, m, cur,
                           t + static_cast<std::size_t>(x) * D, D, vol.p1, vol.p2);
      std::swap(prev, cur);
    }
    const std::size_t last = static_cast<std::size_t>(w - 1) * D;
    m = path_start<true>(a + last, prev, t + last, D);
    for (int x = w - 2; x >= 0; --x) {
      m = path_step<true>(a + static_cast<std::size_t>(x) * D, prev, m, cur,
                          t + static_cast<std::size_t>(x) * D, D, vol.p1, vol.p2);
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
      const std::size_t stride = static_cast<std::size_t>(D) + 2;
      Cost* prev = s.path + 1;
      Cost* cur = s.path + chunk * stride + 1;
      int y = dy > 0 ? 0 : h - 1;
      const std::size_t start =
          static_cast<std::size_t>(y) * row + static_cast<std::size_t>(cx) * D;
      for (int k = 0; k < n; ++k) {
        const std::size_t i = start + static_cast<std::size_t>(k) * D;
        mins[k] = path_start<true>(vol.aggregated + i, prev + k * stride, vol.total + i, D);
      }
      for (int step = 1; step < h; ++step) {
        y += dy;
        const std::size_t base =
            static_cast<std::size_t>(y) * row + static_cast<std::size_t>(cx) * D;
        for (int k = 0; k < n; ++k) {
          const std::size_t i = base + static_cast<std::size_t>(k) * D, j = k * stride;
          mins[k] = path_step<true>(vol.aggregated + i, prev + j, mins[k], cur + j, vol.total + i,
                                    D, vol.p1, vol.p2);
        }
        std::swap(prev, cur);
      }
    }
  }
}

POSETRIAGE_KERNEL
void row_winners(const Cost* total, const Cost* aggregated, int w, int D, Winner* left,
                 Winner* right, std::uint32_t* keys, Cost* costs) {
  for (int x = 0; x < w; ++x) {
    const std::size_t i = static_cast<std::size_t>(x) * D;
    const int reach = std::min(D, x + 1);
    left[x] = winner(total + i, reach);
    fill_around(left[x], aggregated + i, 1, reach);
  }
  // The right image's curves lie on the diagonals: right pixel xr at disparity d is left
  // x = xr + d. Kept per right pixel in reverse order (j = w - 1 - xr), the right pixels that
  // left pixel x reaches, x - d for d = 0, 1, ..., are consecutive: each left curve updates a
  // run of them with contiguous, vectorising loads and stores. First the winners, as (cost, d)
  // keys, then the runners-up more than one disparity away from them.
  std::uint32_t* __restrict key = keys;
  Cost* __restrict best = costs;
  Cost* __restrict second = costs + w;
  std::fill(key, key + w, 0xffffffffu);
  std::fill(second, second + w, 0xffff);
  for (int x = 0; x < w; ++x) {
    const Cost* __restrict t = total + static_cast<std::size_t>(x) * D;
    std::uint32_t* __restrict k = key + (w - 1 - x);
    const int reach = std::min(D, x + 1);
    for (int d = 0; d < reach; ++d) {
      k[d] =
          std::min(k[d], (static_cast<std::uint32_t>(t[d]) << 16) | static_cast<std::uint32_t>(d));
    }
  }
  for (int j = 0; j < w; ++j) best[j] = static_cast<Cost>(key[j] & 0xffffu);
  for (int x = 0; x < w; ++x) {
    const Cost* __restrict t = total + static_cast<std::size_t>(x) * D;
    const Cost* __restrict b = best + (w - 1 - x);
    Cost* __restrict s = second + (w - 1 - x);
    const int reach = std::min(D, x + 1);
    for (int d = 0; d < reach; ++d) {
      // |d - best| <= 1 exactly where d - best + 1 (16-bit) is 0, 1 or 2.
      const Cost near = static_cast<Cost>(static_cast<Cost>(d - b[d] + 1) <= 2 ? 0xffff : 0);
      s[d] = std::min(s[d], static_cast<Cost>(t[d] | near));
    }
  }
  for (int xr = 0; xr < w; ++xr) {
    const int j = w - 1 - xr;
    Winner& win = right[xr];
    win.best = static_cast<int>(key[j] & 0xffffu);
    win.best_cost = static_cast<Cost>(key[j] >> 16);
    win.second = second[j];
    fill_around(win, aggregated + static_cast<std::size_t>(xr) * D, D + 1, std::min(D, w - xr));
  }
}

}  // namespace posetriage::sim::stereo
