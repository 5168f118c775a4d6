#include "core/geometry/sampling.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <unordered_map>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define POSETRIAGE_FPS_WIDE 1
#endif

#include "core/geometry/morton.hpp"
#include "core/parallel.hpp"

namespace posetriage::core::geometry {

PointCloud sample_surface(const TriangleMesh& mesh, std::size_t count, std::uint64_t seed) {
  assert(!mesh.triangles.empty() && "sampling a mesh without triangles");
  // Cumulative triangle areas: a uniform draw over [0, total) picks a triangle by area.
  std::vector<double> cumulative(mesh.triangles.size());
  std::vector<Eigen::Vector3d> face_normals(mesh.triangles.size());
  double total = 0.0;
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& t = mesh.triangles[i];
    const Eigen::Vector3d cross = (mesh.vertices[t[1]] - mesh.vertices[t[0]])
                                      .cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]);
    const double norm = cross.norm();
    total += 0.5 * norm;
    cumulative[i] = total;
    face_normals[i] = norm > 0.0 ? Eigen::Vector3d(cross / norm) : Eigen::Vector3d::UnitZ();
  }
  assert(total > 0.0 && "mesh has zero area");

  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  PointCloud cloud;
  cloud.points.reserve(count);
  cloud.normals.reserve(count);
  for (std::size_t n = 0; n < count; ++n) {
    const double pick = uniform(rng) * total;
    const std::size_t i = std::min<std::size_t>(
        std::upper_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin(),
        cumulative.size() - 1);
    // Uniform barycentric point: fold the unit square onto the triangle.
    double u = uniform(rng), v = uniform(rng);
    if (u + v > 1.0) {
      u = 1.0 - u;
      v = 1.0 - v;
    }
    const auto& t = mesh.triangles[i];
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    cloud.points.push_back(a + u * (mesh.vertices[t[1]] - a) + v * (mesh.vertices[t[2]] - a));
    cloud.normals.push_back(face_normals[i]);
  }
  return cloud;
}

namespace {

constexpr std::size_t kFpsBlock = 64;  // points per block
constexpr std::size_t kFpsGroup = 8;   // blocks per group

#if defined(__SSE2__)
// The largest (the smallest) of the four lanes of v.
inline float max_across(__m128 v) {
  v = _mm_max_ps(v, _mm_shuffle_ps(v, v, _MM_SHUFFLE(1, 0, 3, 2)));
  v = _mm_max_ps(v, _mm_shuffle_ps(v, v, _MM_SHUFFLE(2, 3, 0, 1)));
  return _mm_cvtss_f32(v);
}
inline float min_across(__m128 v) {
  v = _mm_min_ps(v, _mm_shuffle_ps(v, v, _MM_SHUFFLE(1, 0, 3, 2)));
  v = _mm_min_ps(v, _mm_shuffle_ps(v, v, _MM_SHUFFLE(2, 3, 0, 1)));
  return _mm_cvtss_f32(v);
}
#endif

// Axis-aligned boxes in structure-of-arrays form (lo x, y, z, hi x, y, z), empty until
// extended, for testing a point against four boxes at once.
class BoxList {
 public:
  void reset(std::size_t slots) {
    for (int a = 0; a < 3; ++a) {
      bound_[a].assign(slots, std::numeric_limits<float>::infinity());
      bound_[3 + a].assign(slots, -std::numeric_limits<float>::infinity());
    }
  }
  void extend(std::size_t i, float px, float py, float pz) {
    const float p[3] = {px, py, pz};
    for (int a = 0; a < 3; ++a) {
      bound_[a][i] = std::min(bound_[a][i], p[a]);
      bound_[3 + a][i] = std::max(bound_[3 + a][i], p[a]);
    }
  }
  void extend(std::size_t i, const BoxList& other, std::size_t j) {
    for (int a = 0; a < 3; ++a) {
      bound_[a][i] = std::min(bound_[a][i], other.bound_[a][j]);
      bound_[3 + a][i] = std::max(bound_[3 + a][i], other.bound_[3 + a][j]);
    }
  }
  // Box i extended by the kFpsBlock points at x, y, z.
  void extend_block(std::size_t i, const float* x, const float* y, const float* z) {
    const float* p[3] = {x, y, z};
    for (int a = 0; a < 3; ++a) {
#if defined(__SSE2__)
      __m128 lo = _mm_loadu_ps(p[a]), hi = lo;
      for (std::size_t k = 4; k < kFpsBlock; k += 4) {
        const __m128 v = _mm_loadu_ps(p[a] + k);
        lo = _mm_min_ps(lo, v), hi = _mm_max_ps(hi, v);
      }
      bound_[a][i] = std::min(bound_[a][i], min_across(lo));
      bound_[3 + a][i] = std::max(bound_[3 + a][i], max_across(hi));
#else
      for (std::size_t k = 0; k < kFpsBlock; ++k) {
        bound_[a][i] = std::min(bound_[a][i], p[a][k]);
        bound_[3 + a][i] = std::max(bound_[3 + a][i], p[a][k]);
      }
#endif
    }
  }
  // Bit j set where box i + j is strictly nearer to c (squared gap) than limit[i + j], for
  // j < count (a multiple of 4, at most 64): the boxes whose points a new pick at c can bring
  // closer. An empty box is never nearer.
  std::uint64_t nearer(std::size_t i, std::size_t count, const float c[3],
                       const float* limit) const {
    std::uint64_t mask = 0;
    for (std::size_t j = 0; j < count; j += 4)
      mask |= static_cast<std::uint64_t>(nearer4(i + j, c, limit)) << j;
    return mask;
  }

 private:
  unsigned nearer4(std::size_t i, const float c[3], const float* limit) const {
#if defined(__SSE2__)
    __m128 sum = _mm_setzero_ps();
    for (int a = 0; a < 3; ++a) {
      const __m128 q = _mm_set1_ps(c[a]);
      const __m128 d = _mm_max_ps(_mm_max_ps(_mm_sub_ps(_mm_loadu_ps(&bound_[a][i]), q),
                                             _mm_sub_ps(q, _mm_loadu_ps(&bound_[3 + a][i]))),
                                  _mm_setzero_ps());
      sum = _mm_add_ps(sum, _mm_mul_ps(d, d));
    }
    return static_cast<unsigned>(_mm_movemask_ps(_mm_cmplt_ps(sum, _mm_loadu_ps(limit + i))));
#else
    unsigned mask = 0;
    for (std::size_t j = 0; j < 4; ++j) {
      float sum = 0.0f;
      for (int a = 0; a < 3; ++a) {
        const float d =
            std::max(std::max(bound_[a][i + j] - c[a], c[a] - bound_[3 + a][i + j]), 0.0f);
        sum += d * d;
      }
      mask |= static_cast<unsigned>(sum < limit[i + j]) << j;
    }
    return mask;
#endif
  }

  std::vector<float> bound_[6];
};

// One FPS block after a new pick c: each point's squared distance to the chosen set lowered to
// its distance to c; returns the largest of them (the block's farthest point is found only when
// it is the farthest of all, see farthest_point_sampling). Every form below does the same
// operations per point in the same order, so they give the same bits.
using UpdateBlock = float (*)(const float* x, const float* y, const float* z, float* nearest,
                              const float c[3]);

float update_block(const float* x, const float* y, const float* z, float* nearest,
                   const float c[3]) {
#if defined(__SSE2__)
  const __m128 cx = _mm_set1_ps(c[0]), cy = _mm_set1_ps(c[1]), cz = _mm_set1_ps(c[2]);
  __m128 top = _mm_set1_ps(-1.0f);
  for (std::size_t k = 0; k < kFpsBlock; k += 4) {
    const __m128 dx = _mm_sub_ps(_mm_loadu_ps(x + k), cx);
    const __m128 dy = _mm_sub_ps(_mm_loadu_ps(y + k), cy);
    const __m128 dz = _mm_sub_ps(_mm_loadu_ps(z + k), cz);
    const __m128 d =
        _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz));
    // min(nearest, d) as std::min(nearest, d) has it: d only where it is smaller.
    const __m128 lowered = _mm_min_ps(d, _mm_loadu_ps(nearest + k));
    _mm_storeu_ps(nearest + k, lowered);
    top = _mm_max_ps(top, lowered);
  }
  return max_across(top);
#else
  float best = -1.0f;
  for (std::size_t k = 0; k < kFpsBlock; ++k) {
    const float dx = x[k] - c[0], dy = y[k] - c[1], dz = z[k] - c[2];
    nearest[k] = std::min(nearest[k], (dx * dx + dy * dy) + dz * dz);
    best = std::max(best, nearest[k]);
  }
  return best;
#endif
}

#if defined(POSETRIAGE_FPS_WIDE)
// Eight points at a time, for processors with AVX2 (which does not bring fused multiply-adds,
// so the products and sums stay separate roundings).
__attribute__((target("avx2"))) float update_block_avx2(const float* x, const float* y,
                                                        const float* z, float* nearest,
                                                        const float c[3]) {
  const __m256 cx = _mm256_set1_ps(c[0]), cy = _mm256_set1_ps(c[1]), cz = _mm256_set1_ps(c[2]);
  __m256 top = _mm256_set1_ps(-1.0f);
  for (std::size_t k = 0; k < kFpsBlock; k += 8) {
    const __m256 dx = _mm256_sub_ps(_mm256_loadu_ps(x + k), cx);
    const __m256 dy = _mm256_sub_ps(_mm256_loadu_ps(y + k), cy);
    const __m256 dz = _mm256_sub_ps(_mm256_loadu_ps(z + k), cz);
    const __m256 d = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy)),
                                   _mm256_mul_ps(dz, dz));
    const __m256 lowered = _mm256_min_ps(d, _mm256_loadu_ps(nearest + k));
    _mm256_storeu_ps(nearest + k, lowered);
    top = _mm256_max_ps(top, lowered);
  }
  return max_across(_mm_max_ps(_mm256_castps256_ps128(top), _mm256_extractf128_ps(top, 1)));
}

// Sixteen points at a time, for processors with AVX-512. AVX-512 brings fused multiply-adds,
// which the compiler would otherwise fuse the products and sums into (other bits): contraction
// is turned off for this function. (GCC 12 takes the undefined first operand its min and max
// intrinsics pass for an uninitialised variable, hence the pragma.)
#if !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#if defined(__clang__)
__attribute__((target("avx512f")))
#else
__attribute__((target("avx512f"), optimize("fp-contract=off")))
#endif
float update_block_avx512(const float* x, const float* y, const float* z, float* nearest,
                          const float c[3]) {
#if defined(__clang__)
#pragma clang fp contract(off)
#endif
  const __m512 cx = _mm512_set1_ps(c[0]), cy = _mm512_set1_ps(c[1]), cz = _mm512_set1_ps(c[2]);
  __m512 top = _mm512_set1_ps(-1.0f);
  for (std::size_t k = 0; k < kFpsBlock; k += 16) {
    const __m512 dx = _mm512_sub_ps(_mm512_loadu_ps(x + k), cx);
    const __m512 dy = _mm512_sub_ps(_mm512_loadu_ps(y + k), cy);
    const __m512 dz = _mm512_sub_ps(_mm512_loadu_ps(z + k), cz);
    const __m512 d = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(dx, dx), _mm512_mul_ps(dy, dy)),
                                   _mm512_mul_ps(dz, dz));
    const __m512 lowered = _mm512_min_ps(d, _mm512_loadu_ps(nearest + k));
    _mm512_storeu_ps(nearest + k, lowered);
    top = _mm512_max_ps(top, lowered);
  }
  const __m256 half =
      _mm256_max_ps(_mm512_castps512_ps256(top),
                    _mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(top), 1)));
  return max_across(_mm_max_ps(_mm256_castps256_ps128(half), _mm256_extractf128_ps(half, 1)));
}
#if !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#endif

// The widest update this processor runs, at most `lanes` points at a time.
UpdateBlock update_for(int lanes) {
#if defined(POSETRIAGE_FPS_WIDE)
  static const bool avx512 = __builtin_cpu_supports("avx512f");
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (lanes >= 16 && avx512) return update_block_avx512;
  if (lanes >= 8 && avx2) return update_block_avx2;
#else
  (void)lanes;
#endif
  return update_block;
}

// The largest of v[0, count), count a multiple of 4 (max does not depend on the order taken).
float largest(const float* v, std::size_t count) {
#if defined(__SSE2__)
  __m128 m = _mm_loadu_ps(v);
  for (std::size_t k = 4; k < count; k += 4) m = _mm_max_ps(m, _mm_loadu_ps(v + k));
  return max_across(m);
#else
  return *std::max_element(v, v + count);
#endif
}

// Bit j set where v[j] == value, for j < count (a multiple of 4, at most 64).
std::uint64_t equal(const float* v, std::size_t count, float value) {
  std::uint64_t mask = 0;
#if defined(__SSE2__)
  const __m128 w = _mm_set1_ps(value);
  for (std::size_t j = 0; j < count; j += 4) {
    mask |= static_cast<std::uint64_t>(_mm_movemask_ps(_mm_cmpeq_ps(_mm_loadu_ps(v + j), w))) << j;
  }
#else
  for (std::size_t j = 0; j < count; ++j) mask |= static_cast<std::uint64_t>(v[j] == value) << j;
#endif
  return mask;
}

// Of the block's points at squared distance `value`, the one with the lowest input index below
// `below`: its offset, or kFpsBlock if there is none.
std::size_t at_distance(const float* nearest, const std::uint32_t* index, float value,
                        std::uint32_t below) {
  std::size_t at = kFpsBlock;
  for (std::uint64_t mask = equal(nearest, kFpsBlock, value); mask != 0; mask &= mask - 1) {
    const std::size_t j = static_cast<std::size_t>(__builtin_ctzll(mask));
    if (index[j] < below) below = index[j], at = j;
  }
  return at;
}

// The sampling's arrays, kept by each thread between calls: once a thread has sampled a cloud
// this large, a call allocates nothing (and touches no newly mapped memory).
struct FpsWorkspace {
  std::vector<float> input_x, input_y, input_z;  // offsets from the first point, input order
  std::vector<std::uint32_t> cell, order;
  std::vector<float> x, y, z, nearest;  // in block order, padded to whole blocks
  std::vector<std::uint32_t> index;     // block order -> input index
  BoxList block_box, group_box;
  std::vector<float> block_max, group_max;
};

}  // namespace

namespace {

// Farthest point sampling of `count` of `points` from `first` into `chosen`. With `keep`, over
// the points it holds for only (farthest_point_sampling_of_kept): it is asked of each point about
// to be picked, and a point it refuses is dropped; `first` must be kept, and the points before it
// not. False (with `keep` only) where that cannot give the kept points' own sampling: a point
// that is not finite, or the picks reaching distance 0 (fewer than `count` distinct points kept).
bool sample(const std::vector<Eigen::Vector3d>& points, std::size_t count, std::size_t first,
            int max_lanes, const std::function<bool(std::size_t)>* keep,
            std::vector<std::size_t>& chosen) {
  const std::size_t n = points.size();
  chosen.clear();
  if (n == 0) return true;
  count = std::min(count, n);
  assert(first < n && "FPS start index out of range");
  if (keep != nullptr) {
    for (const Eigen::Vector3d& p : points) {
      if (!p.allFinite()) return false;
    }
  }
  chosen.reserve(count);
  // Farthest point sampling (exact up to float32 distances), pruned: the points are grouped into
  // spatially compact blocks of 64 (Z-order of a 16^3 grid over their bounds) and groups of 8
  // blocks, which keep their bounding box and the largest squared distance of their points to
  // the chosen set. A new pick cannot bring a block's (a group's) points closer if its box is at
  // least that far from it, so it is skipped; after the first picks most groups are. Ties go to
  // the lowest input index, as in the plain algorithm. Any grouping gives the same picks; this
  // one only decides how fast.
  static thread_local FpsWorkspace work;
  FpsWorkspace& w = work;
  const Eigen::Vector3d origin = points[first];
  const float inf = std::numeric_limits<float>::infinity();
  float lo[3] = {inf, inf, inf}, hi[3] = {-inf, -inf, -inf};
  w.input_x.resize(n), w.input_y.resize(n), w.input_z.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float p[3] = {static_cast<float>(points[i].x() - origin.x()),
                        static_cast<float>(points[i].y() - origin.y()),
                        static_cast<float>(points[i].z() - origin.z())};
    w.input_x[i] = p[0], w.input_y[i] = p[1], w.input_z[i] = p[2];
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
  }
  // Each point's cell of the 16^3 grid in Z-order, then the points sorted by cell (counting sort,
  // stable: within a cell in input order).
  constexpr std::uint32_t kCells = 16 * 16 * 16;
  const float scale = 15.0f / std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-9f});
  const auto axis_cell = [&](float v, int a) {
    const float c = (v - lo[a]) * scale;  // NaN for a point that is not finite: cell 0
    return c >= 15.0f ? 15u : c > 0.0f ? static_cast<std::uint32_t>(c) : 0u;
  };
  w.cell.resize(n);
  std::array<std::uint32_t, kCells + 1> start{};
  for (std::size_t i = 0; i < n; ++i) {
    w.cell[i] = morton_code(axis_cell(w.input_z[i], 2), axis_cell(w.input_y[i], 1),
                            axis_cell(w.input_x[i], 0));
    ++start[w.cell[i] + 1];
  }
  for (std::uint32_t c = 1; c <= kCells; ++c) start[c] += start[c - 1];
  w.order.resize(n);
  for (std::size_t i = 0; i < n; ++i) w.order[start[w.cell[i]]++] = static_cast<std::uint32_t>(i);

  constexpr std::size_t kBlock = kFpsBlock, kGroup = kFpsGroup;
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  const std::size_t groups = (blocks + kGroup - 1) / kGroup;
  // Padded to whole blocks; a padding entry's distance stays -1, so it is never the farthest.
  const std::size_t padded = blocks * kBlock;
  w.x.assign(padded, 0.0f), w.y.assign(padded, 0.0f), w.z.assign(padded, 0.0f);
  w.nearest.assign(padded, -1.0f);
  std::fill(w.nearest.begin(), w.nearest.begin() + n, inf);
  w.index.assign(padded, std::numeric_limits<std::uint32_t>::max());
  std::size_t next = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t i = w.order[k];
    w.x[k] = w.input_x[i], w.y[k] = w.input_y[i], w.z[k] = w.input_z[i];
    w.index[k] = i;
    if (i == first) next = k;
    if (keep != nullptr && i < first) w.nearest[k] = -1.0f;  // refused before the first
  }
  // Boxes of the blocks and the groups, padded with empty boxes (blocks to whole groups, groups
  // to a multiple of 4) whose gap to any point is infinite; each box's largest squared distance
  // to the chosen set (-1 for the padding).
  const std::size_t block_slots = groups * kGroup, group_slots = (groups + 3) / 4 * 4;
  w.block_box.reset(block_slots), w.group_box.reset(group_slots);
  w.block_max.assign(block_slots, -1.0f), w.group_max.assign(group_slots, -1.0f);
  std::fill(w.block_max.begin(), w.block_max.begin() + blocks, inf);
  std::fill(w.group_max.begin(), w.group_max.begin() + groups, inf);
  for (std::size_t b = 0; b < blocks; ++b) {
    const std::size_t begin = b * kBlock, end = std::min(n, begin + kBlock);
    if (end - begin == kBlock) {
      w.block_box.extend_block(b, &w.x[begin], &w.y[begin], &w.z[begin]);
    } else {
      for (std::size_t k = begin; k < end; ++k) w.block_box.extend(b, w.x[k], w.y[k], w.z[k]);
    }
    w.group_box.extend(b / kGroup, w.block_box, b);
  }

  const UpdateBlock update = update_for(max_lanes);
  float* const x = w.x.data();
  float* const y = w.y.data();
  float* const z = w.z.data();
  float* const nearest = w.nearest.data();
  float* const block_max = w.block_max.data();
  float* const group_max = w.group_max.data();
  // The largest distance to the chosen set, and at `next` the point at it with the lowest input
  // index (found in the groups and blocks at that distance only).
  const auto farthest = [&](std::size_t& next) {
    const float best = largest(group_max, group_slots);
    std::uint32_t lowest = std::numeric_limits<std::uint32_t>::max();
    for (std::size_t g0 = 0; g0 < group_slots; g0 += 64) {
      const std::size_t span = std::min<std::size_t>(group_slots - g0, 64);
      for (std::uint64_t gs = equal(group_max + g0, span, best); gs != 0; gs &= gs - 1) {
        const std::size_t g = g0 + static_cast<std::size_t>(__builtin_ctzll(gs));
        for (std::uint64_t bs = equal(block_max + g * kGroup, kGroup, best); bs != 0;
             bs &= bs - 1) {
          const std::size_t b = g * kGroup + static_cast<std::size_t>(__builtin_ctzll(bs));
          const std::size_t at =
              at_distance(nearest + b * kBlock, &w.index[b * kBlock], best, lowest);
          if (at < kBlock) next = b * kBlock + at, lowest = w.index[next];
        }
      }
    }
    return best;
  };
  while (chosen.size() < count) {
    chosen.push_back(w.index[next]);
    const float c[3] = {x[next], y[next], z[next]};
    // Groups (then blocks) whose box is nearer to the pick than their farthest point: only
    // their points can come closer. The tests of 64 groups are made before any is visited, so
    // the loop branches once per group visited rather than once per test.
    for (std::size_t g0 = 0; g0 < group_slots; g0 += 64) {
      const std::size_t span = std::min<std::size_t>(group_slots - g0, 64);
      for (std::uint64_t todo = w.group_box.nearer(g0, span, c, group_max); todo != 0;
           todo &= todo - 1) {
        const std::size_t g = g0 + static_cast<std::size_t>(__builtin_ctzll(todo));
        const std::size_t first_block = g * kGroup;
        for (std::uint64_t near = w.block_box.nearer(first_block, kGroup, c, block_max); near != 0;
             near &= near - 1) {
          const std::size_t b = first_block + static_cast<std::size_t>(__builtin_ctzll(near));
          const std::size_t begin = b * kBlock;
          block_max[b] = update(x + begin, y + begin, z + begin, nearest + begin, c);
        }
        group_max[g] = largest(block_max + first_block, kGroup);
      }
    }
    if (chosen.size() == count) break;
    // The farthest point; with `keep`, the farthest one it keeps (a refused point is dropped:
    // its distance becomes -1, and its block's and group's maxima are taken again).
    float best = farthest(next);
    while (keep != nullptr && best > 0.0f && !(*keep)(w.index[next])) {
      nearest[next] = -1.0f;
      const std::size_t b = next / kBlock, g = b / kGroup;
      block_max[b] = largest(nearest + b * kBlock, kBlock);
      group_max[g] = largest(block_max + g * kGroup, kGroup);
      best = farthest(next);
    }
    if (keep != nullptr && !(best > 0.0f)) return false;
  }
  return true;
}

}  // namespace

std::vector<std::size_t> farthest_point_sampling(const std::vector<Eigen::Vector3d>& points,
                                                 std::size_t count, std::size_t first) {
  return farthest_point_sampling(points, count, first, 16);
}

std::vector<std::size_t> farthest_point_sampling(const std::vector<Eigen::Vector3d>& points,
                                                 std::size_t count, std::size_t first,
                                                 int max_lanes) {
  std::vector<std::size_t> chosen;
  sample(points, count, first, max_lanes, nullptr, chosen);
  return chosen;
}

std::optional<std::vector<std::size_t>> farthest_point_sampling_of_kept(
    const std::vector<Eigen::Vector3d>& points, std::size_t count,
    const std::function<bool(std::size_t)>& keep) {
  std::vector<std::size_t> chosen;
  std::size_t first = 0;
  while (first < points.size() && !keep(first)) ++first;
  if (first == points.size()) {
    if (count == 0) return chosen;
    return std::nullopt;
  }
  if (!sample(points, count, first, 16, &keep, chosen)) return std::nullopt;
  return chosen;
}

namespace {

using VoxelKey = Eigen::Matrix<std::int64_t, 3, 1>;

struct VoxelKeyHash {
  std::size_t operator()(const VoxelKey& k) const {
    // Large primes spread neighbouring voxels over the buckets.
    return static_cast<std::size_t>(k.x()) * 73856093u ^
           static_cast<std::size_t>(k.y()) * 19349669u ^
           static_cast<std::size_t>(k.z()) * 83492791u;
  }
};

// The voxel of p; coordinates are clamped to +-2^62 voxels so the cast stays defined.
VoxelKey voxel_of(const Eigen::Vector3d& p, double inv) {
  constexpr double kLimit = 4.6e18;
  const Eigen::Vector3d f = (p * inv).array().floor().max(-kLimit).min(kLimit);
  return f.cast<std::int64_t>();
}

// The general case: any coordinates, voxels in a hash map.
PointCloud voxel_downsample_hashed(const PointCloud& cloud, double voxel_size) {
  const bool with_normals = cloud.has_normals();
  const double inv = 1.0 / voxel_size;
  // Voxel -> slot in the output, in order of first occupancy, so the result is deterministic.
  std::unordered_map<VoxelKey, std::size_t, VoxelKeyHash> slot;
  slot.reserve(cloud.size());
  std::vector<Eigen::Vector3d> sums, normal_sums;
  std::vector<int> counts;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d& p = cloud.points[i];
    const VoxelKey key = voxel_of(p, inv);
    const auto [it, inserted] = slot.try_emplace(key, sums.size());
    if (inserted) {
      sums.push_back(Eigen::Vector3d::Zero());
      normal_sums.push_back(Eigen::Vector3d::Zero());
      counts.push_back(0);
    }
    sums[it->second] += p;
    if (with_normals) normal_sums[it->second] += cloud.normals[i];
    ++counts[it->second];
  }
  PointCloud out;
  out.points.reserve(sums.size());
  for (std::size_t s = 0; s < sums.size(); ++s) {
    out.points.push_back(sums[s] / counts[s]);
    if (with_normals) {
      const double norm = normal_sums[s].norm();
      out.normals.push_back(norm > 0.0 ? Eigen::Vector3d(normal_sums[s] / norm)
                                       : Eigen::Vector3d::UnitZ());
    }
  }
  return out;
}

// Voxel coordinates within +-2^20 pack into one 64-bit key (21 bits per axis, never 0), and the
// voxels go into a flat open-addressing table: no allocation per voxel. Every point's voxel
// must fit; otherwise false (the hash-map form then runs).
bool pack_voxel_keys(const PointCloud& cloud, double inv, std::vector<std::uint64_t>& keys) {
  constexpr double kHalf = 1 << 20;
  keys.resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    std::uint64_t key = 0;
    for (int a = 0; a < 3; ++a) {
      const double v = cloud.points[i][a] * inv;
      if (!(std::abs(v) < kHalf - 2)) return false;  // also NaN
      // floor(v) without a library call: truncate, then step down for negative fractions.
      std::int64_t f = static_cast<std::int64_t>(v);
      f -= v < static_cast<double>(f);
      key = (key << 21) | static_cast<std::uint64_t>(f + (1 << 20));
    }
    keys[i] = key;
  }
  return true;
}

}  // namespace

PointCloud voxel_downsample(const PointCloud& cloud, double voxel_size) {
  if (voxel_size <= 0.0) return cloud;
  std::vector<std::uint64_t> keys;
  if (!pack_voxel_keys(cloud, 1.0 / voxel_size, keys))
    return voxel_downsample_hashed(cloud, voxel_size);
  const bool with_normals = cloud.has_normals();
  // Voxel -> slot in the output, in order of first occupancy, so the result is deterministic
  // (and the same as the hash-map form's: each voxel sums its points in input order).
  std::size_t capacity = 16;
  int bits = 4;
  while (capacity < 2 * cloud.size()) capacity *= 2, ++bits;
  std::vector<std::uint64_t> table_key(capacity, 0);
  std::vector<std::uint32_t> table_slot(capacity);
  std::vector<Eigen::Vector3d> sums, normal_sums;
  std::vector<int> counts;
  sums.reserve(cloud.size()), counts.reserve(cloud.size());
  if (with_normals) normal_sums.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const std::uint64_t key = keys[i];
    // Fibonacci hashing: the product's top bits depend on every bit of the key.
    std::size_t h = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> (64 - bits));
    while (table_key[h] != 0 && table_key[h] != key) h = (h + 1) & (capacity - 1);
    if (table_key[h] == 0) {
      table_key[h] = key;
      table_slot[h] = static_cast<std::uint32_t>(sums.size());
      sums.push_back(Eigen::Vector3d::Zero());
      if (with_normals) normal_sums.push_back(Eigen::Vector3d::Zero());
      counts.push_back(0);
    }
    const std::uint32_t s = table_slot[h];
    sums[s] += cloud.points[i];
    if (with_normals) normal_sums[s] += cloud.normals[i];
    ++counts[s];
  }
  PointCloud out;
  out.points.reserve(sums.size());
  for (std::size_t s = 0; s < sums.size(); ++s) {
    out.points.push_back(sums[s] / counts[s]);
    if (with_normals) {
      const double norm = normal_sums[s].norm();
      out.normals.push_back(norm > 0.0 ? Eigen::Vector3d(normal_sums[s] / norm)
                                       : Eigen::Vector3d::UnitZ());
    }
  }
  return out;
}

PointCloud select(const PointCloud& cloud, const std::vector<std::size_t>& indices) {
  PointCloud out;
  const bool with_normals = cloud.has_normals();
  out.points.reserve(indices.size());
  for (std::size_t i : indices) {
    out.points.push_back(cloud.points[i]);
    if (with_normals) out.normals.push_back(cloud.normals[i]);
  }
  return out;
}

PointCloud remove_isolated_points(const PointCloud& cloud, double radius, int min_neighbours) {
  if (!(radius > 0.0) || min_neighbours < 1) return cloud;
  const std::size_t n = cloud.points.size();
  if (n <= static_cast<std::size_t>(min_neighbours)) return PointCloud{};
  // A grid of cells `radius` wide over the finite points' bounds: the neighbours of a point lie
  // in its cell and the 26 around it. The points are sorted by cell number (a radix sort), so a
  // cell is one contiguous range; each cell's neighbour ranges are looked up once for all its
  // points, and a point's search stops as soon as enough neighbours are found (its own cell
  // first). Non-finite points are nobody's neighbours and are dropped.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  std::vector<std::uint32_t> finite;
  finite.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& p = cloud.points[i];
    if (!p.allFinite()) continue;
    lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    finite.push_back(static_cast<std::uint32_t>(i));
  }
  if (finite.size() <= static_cast<std::size_t>(min_neighbours)) return PointCloud{};
  // Cells per axis, at most 2^21; beyond that a coordinate wraps (distant cells share a number,
  // which costs distance tests, never correctness).
  constexpr std::int64_t kAxisCells = std::int64_t{1} << 21;
  const double inv = 1.0 / radius;
  std::int64_t dims[3];
  for (int a = 0; a < 3; ++a) {
    const double span = std::floor((hi[a] - lo[a]) * inv) + 1.0;
    dims[a] = span < static_cast<double>(kAxisCells) ? static_cast<std::int64_t>(span) : kAxisCells;
  }
  const auto cell_of = [&](const Eigen::Vector3d& p, std::int64_t c[3]) {
    for (int a = 0; a < 3; ++a) {
      const double f = std::min(std::floor((p[a] - lo[a]) * inv), 9.0e18);
      c[a] = static_cast<std::int64_t>(f) & (kAxisCells - 1);
    }
  };
  const auto number_of = [&](const std::int64_t c[3]) {
    return static_cast<std::uint64_t>((c[0] * dims[1] + c[1]) * dims[2] + c[2]);
  };
  // (cell number, point) pairs, radix-sorted by cell number, 11 bits per pass.
  const std::size_t m = finite.size();
  std::vector<std::uint64_t> key(m), key_tmp(m);
  std::vector<std::uint32_t> point(m), point_tmp(m);
  for (std::size_t k = 0; k < m; ++k) {
    std::int64_t c[3];
    cell_of(cloud.points[finite[k]], c);
    key[k] = number_of(c), point[k] = finite[k];
  }
  const std::uint64_t cells = static_cast<std::uint64_t>(dims[0] * dims[1] * dims[2]);
  for (int shift = 0; shift < 64 && (cells - 1) >> shift != 0; shift += 11) {
    std::uint32_t count[2049] = {};
    for (std::size_t k = 0; k < m; ++k) ++count[((key[k] >> shift) & 2047) + 1];
    for (int d = 0; d < 2048; ++d) count[d + 1] += count[d];
    for (std::size_t k = 0; k < m; ++k) {
      const std::uint32_t to = count[(key[k] >> shift) & 2047]++;
      key_tmp[to] = key[k], point_tmp[to] = point[k];
    }
    key.swap(key_tmp), point.swap(point_tmp);
  }
  // Occupied cell -> its range in the sorted order, in a flat open-addressing table (cell
  // numbers are below 2^63, so all ones marks an empty slot).
  constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  std::size_t capacity = 16;
  while (capacity < 2 * m) capacity *= 2;
  std::vector<std::uint64_t> cell_key(capacity, kEmpty);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> cell_range(capacity);
  const auto slot_of = [&](std::uint64_t k) {
    std::size_t h = static_cast<std::size_t>((k * 0x9E3779B97F4A7C15ull) >> 32) & (capacity - 1);
    while (cell_key[h] != kEmpty && cell_key[h] != k) h = (h + 1) & (capacity - 1);
    return h;
  };
  for (std::size_t k = 0; k < m;) {
    std::size_t e = k;
    while (e < m && key[e] == key[k]) ++e;
    const std::size_t h = slot_of(key[k]);
    cell_key[h] = key[k];
    cell_range[h] = {static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(e)};
    k = e;
  }
  // Offsets with the point's own cell first, then faces, edges and corners.
  std::vector<Eigen::Vector3i> offsets;
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) offsets.emplace_back(dx, dy, dz);
    }
  }
  std::stable_sort(offsets.begin(), offsets.end(),
                   [](const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
                     return a.cwiseAbs().sum() < b.cwiseAbs().sum();
                   });
  const double r2 = radius * radius;
  // The points in cell order, so that a cell's neighbours are read from contiguous memory.
  std::vector<Eigen::Vector3d> in_cells(m);
  for (std::size_t k = 0; k < m; ++k) in_cells[k] = cloud.points[point[k]];
  std::vector<bool> keep(n, false);
  std::pair<std::uint32_t, std::uint32_t> range[27];
  for (std::size_t begin = 0; begin < m;) {
    std::size_t end = begin;
    while (end < m && key[end] == key[begin]) ++end;
    std::int64_t c[3];
    cell_of(in_cells[begin], c);
    // The neighbour cells' ranges, looked up when a point of this cell first needs them.
    std::size_t fetched = 0;
    const auto neighbour = [&](std::size_t o) {
      while (fetched <= o) {
        std::pair<std::uint32_t, std::uint32_t>& r = range[fetched];
        r = {0, 0};
        std::int64_t at[3];
        bool inside = true;
        for (int a = 0; a < 3; ++a) {
          at[a] = c[a] + offsets[fetched][a];
          if (dims[a] == kAxisCells) {
            at[a] &= kAxisCells - 1;
          } else {
            inside = inside && at[a] >= 0 && at[a] < dims[a];
          }
        }
        if (inside) {
          const std::size_t h = slot_of(number_of(at));
          if (cell_key[h] != kEmpty) r = cell_range[h];
        }
        ++fetched;
      }
      return range[o];
    };
    for (std::size_t at = begin; at < end; ++at) {
      const Eigen::Vector3d& p = in_cells[at];
      int found = 0;
      for (std::size_t o = 0; o < offsets.size() && found < min_neighbours; ++o) {
        const auto [first, last] = neighbour(o);
        for (std::uint32_t k = first; k < last && found < min_neighbours; ++k) {
          found += k != at && (in_cells[k] - p).squaredNorm() <= r2;
        }
      }
      keep[point[at]] = found >= min_neighbours;
    }
    begin = end;
  }
  std::vector<std::size_t> kept;
  kept.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (keep[i]) kept.push_back(i);
  }
  return select(cloud, kept);
}

IsolatedPointTest::IsolatedPointTest(const PointCloud& cloud,
                                     const std::vector<std::uint32_t>& pixel,
                                     const PinholeCamera& camera, double radius, int min_neighbours)
    : cloud_(cloud), camera_(camera), radius_(radius), min_neighbours_(min_neighbours) {
  const std::size_t n = cloud.points.size();
  if (!(radius > 0.0) || min_neighbours < 1 || n <= static_cast<std::size_t>(min_neighbours) ||
      pixel.size() != n) {
    return;
  }
  const std::uint32_t width = static_cast<std::uint32_t>(std::max(camera.width, 1));
  // Each point's column and row, and the points' pixel rectangle.
  column_.resize(n), row_.resize(n);
  std::uint32_t u0 = ~0u, u1 = 0, v0 = ~0u, v1 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t row = pixel[i] / width, column = pixel[i] - row * width;
    column_[i] = column, row_[i] = row;
    u0 = std::min(u0, column), u1 = std::max(u1, column + 1);
    v0 = std::min(v0, row), v1 = std::max(v1, row + 1);
  }
  width_ = u1 - u0, height_ = v1 - v0;
  for (std::size_t i = 0; i < n; ++i) column_[i] -= u0, row_[i] -= v0;
  // In the rectangle, each pixel's point (index + 1; 0: none).
  at_.assign(width_ * height_, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!cloud.points[i].allFinite()) continue;  // nobody's neighbour, and dropped
    std::uint32_t& slot = at_[row_[i] * width_ + column_[i]];
    // A window needs the point in front of the camera by more than the radius.
    if (slot != 0 || !(cloud.points[i].z() > radius)) {
      at_.clear();
      return;
    }
    slot = static_cast<std::uint32_t>(i + 1);
  }
  usable_ = true;
}

bool IsolatedPointTest::keeps(std::size_t i) const {
  assert(usable_ && i < cloud_.points.size());
  const Eigen::Vector3d& p = cloud_.points[i];
  if (!p.allFinite()) return false;
  // A point q within r of p (p_z > r) projects within f r (1 + |p_x| / p_z) / (p_z - r) pixels
  // of p's column (likewise for rows): |q_x/q_z - p_x/p_z| <= (|q_x - p_x| + |p_x/p_z| |q_z -
  // p_z|) / q_z, and q_z >= p_z - r. A point's projection is its pixel up to rounding.
  const auto half_window = [this](double f, double lateral, double z) {
    const double bound = f * radius_ * (1.0 + std::abs(lateral) / z) / (z - radius_);
    return static_cast<long>(std::min(std::floor(bound * (1.0 + 1e-9) + 1e-9), 1e6));
  };
  const double r2 = radius_ * radius_;
  const long w = static_cast<long>(width_), h = static_cast<long>(height_);
  const long pu = static_cast<long>(column_[i]), pv = static_cast<long>(row_[i]);
  int found = 0;
  const auto visit = [&](long du, long dv) {
    const std::uint32_t j = at_[static_cast<std::size_t>((pv + dv) * w + (pu + du))];
    found += j != 0 && (cloud_.points[j - 1] - p).squaredNorm() <= r2;
  };
  // The eight pixels around first: on a surface they hold enough, and any point within the
  // radius counts wherever it is, so the window is needed only beyond them.
  const long lo_u1 = pu > 0 ? -1 : 0, hi_u1 = pu + 1 < w ? 1 : 0;
  const long lo_v1 = pv > 0 ? -1 : 0, hi_v1 = pv + 1 < h ? 1 : 0;
  for (long dv = lo_v1; dv <= hi_v1; ++dv) {
    for (long du = lo_u1; du <= hi_u1; ++du) {
      if (du != 0 || dv != 0) visit(du, dv);
    }
  }
  if (found >= min_neighbours_) return true;
  const long hu = half_window(camera_.fx, p.x(), p.z());
  const long hv = half_window(camera_.fy, p.y(), p.z());
  // The window clipped to the rectangle, scanned ring by ring outwards from the second.
  const long lo_u = std::max(-hu, -pu), hi_u = std::min(hu, w - 1 - pu);
  const long lo_v = std::max(-hv, -pv), hi_v = std::min(hv, h - 1 - pv);
  const long rings = std::max(std::max(-lo_u, hi_u), std::max(-lo_v, hi_v));
  for (long d = 2; d <= rings && found < min_neighbours_; ++d) {
    const long a = std::max(lo_u, -d), b = std::min(hi_u, d);
    if (-d >= lo_v) {
      for (long du = a; du <= b; ++du) visit(du, -d);
    }
    if (d <= hi_v) {
      for (long du = a; du <= b; ++du) visit(du, d);
    }
    const long c = std::max(lo_v, -d + 1), e = std::min(hi_v, d - 1);
    if (-d >= lo_u) {
      for (long dv = c; dv <= e; ++dv) visit(-d, dv);
    }
    if (d <= hi_u) {
      for (long dv = c; dv <= e; ++dv) visit(d, dv);
    }
  }
  return found >= min_neighbours_;
}

std::optional<std::vector<std::size_t>> farthest_non_isolated_points(
    const PointCloud& cloud, const std::vector<std::uint32_t>& pixel, const PinholeCamera& camera,
    double radius, int min_neighbours, std::size_t count) {
  const IsolatedPointTest test(cloud, pixel, camera, radius, min_neighbours);
  if (!test.usable()) return std::nullopt;
  // Each point's verdict (0: not yet tested, 1: kept, 2: dropped). The sampling tests the points
  // it is about to pick; meanwhile the other thread tests the points in their order (nearby
  // pixels one after another, which is cheaper per point) until the sampling is done. A point
  // tested by both gets the same verdict.
  const std::size_t n = cloud.size();
  std::vector<std::atomic<std::uint8_t>> verdict(n);
  for (std::atomic<std::uint8_t>& v : verdict) v.store(0, std::memory_order_relaxed);
  const auto test_point = [&](std::size_t i) {
    const std::uint8_t v = test.keeps(i) ? 1 : 2;
    verdict[i].store(v, std::memory_order_relaxed);
    return v;
  };
  std::atomic<bool> sampled{false};
  std::optional<std::vector<std::size_t>> picks;
  parallel_for(2, [&](std::size_t task) {
    if (task == 0) {
      picks = farthest_point_sampling_of_kept(cloud.points, count, [&](std::size_t i) {
        const std::uint8_t v = verdict[i].load(std::memory_order_relaxed);
        return (v != 0 ? v : test_point(i)) == 1;
      });
      sampled.store(true, std::memory_order_relaxed);
    } else {
      for (std::size_t i = 0; i < n && !sampled.load(std::memory_order_relaxed); ++i) {
        if (verdict[i].load(std::memory_order_relaxed) == 0) test_point(i);
      }
    }
  });
  return picks;
}

PointCloud remove_isolated_points(const PointCloud& cloud, const std::vector<std::uint32_t>& pixel,
                                  const PinholeCamera& camera, double radius, int min_neighbours) {
  if (!(radius > 0.0) || min_neighbours < 1) return cloud;
  const IsolatedPointTest test(cloud, pixel, camera, radius, min_neighbours);
  if (!test.usable()) return remove_isolated_points(cloud, radius, min_neighbours);
  // Each point's verdict on its own (parallel_for over ranges of points), collected in order.
  const std::size_t n = cloud.points.size();
  std::vector<std::uint8_t> keep(n, 0);
  constexpr std::size_t kTaskPoints = 1024;
  parallel_for((n + kTaskPoints - 1) / kTaskPoints, [&](std::size_t t) {
    for (std::size_t i = t * kTaskPoints; i < std::min(n, (t + 1) * kTaskPoints); ++i)
      keep[i] = test.keeps(i);
  });
  std::vector<std::size_t> kept;
  kept.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (keep[i]) kept.push_back(i);
  }
  return select(cloud, kept);
}

}  // namespace posetriage::core::geometry
