#include "core/geometry/point_blocks.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <utility>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "core/geometry/morton.hpp"

namespace posetriage::core::geometry {

namespace {

// Coordinates of padding points: far from everything, yet their squares stay finite.
constexpr float kFar = 1e18f;

// Squared distance from q to the box (lo, hi) of entry i of a structure-of-arrays box list.
inline float box_distance(const std::vector<float> (&box)[6], std::size_t i, const float q[3]) {
  float sum = 0.0f;
  for (int a = 0; a < 3; ++a) {
    const float d = std::max(std::max(box[a][i] - q[a], q[a] - box[3 + a][i]), 0.0f);
    sum += d * d;
  }
  return sum;
}

}  // namespace

PointBlocks::PointBlocks(const std::vector<Eigen::Vector3d>& points) { assign(points); }

void PointBlocks::assign(const std::vector<Eigen::Vector3d>& points) {
  points_.assign(points.begin(), points.end());
  const std::size_t n = points_.size();
  centre_ = Eigen::Vector3d::Zero();
  leaves_ = groups_ = 0;
  index_.clear(), x_.clear(), y_.clear(), z_.clear();
  for (int a = 0; a < 6; ++a) leaf_box_[a].clear(), group_box_[a].clear();
  if (n == 0) return;
  // Z-order of a 1024^3 grid over the bounds: spatially compact leaves.
  Eigen::Vector3d lo = points_[0], hi = points_[0];
  for (const Eigen::Vector3d& p : points_) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  centre_ = 0.5 * (lo + hi);
  const double extent = std::max((hi - lo).maxCoeff(), 1e-9);
  std::vector<std::uint32_t> codes(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d f = ((points_[i] - lo) / extent * 1023.0).array().max(0.0).min(1023.0);
    codes[i] = morton_code(static_cast<std::uint32_t>(f.x()), static_cast<std::uint32_t>(f.y()),
                           static_cast<std::uint32_t>(f.z()));
  }
  const std::vector<std::uint32_t> sorted = morton_order(codes);

  // Coordinates relative to the centre, padded to whole leaves with far-away points.
  leaves_ = (n + kLeaf - 1) / kLeaf;
  groups_ = (leaves_ + kGroup - 1) / kGroup;
  const std::size_t padded = leaves_ * kLeaf;
  index_.resize(n);
  x_.assign(padded, kFar), y_.assign(padded, kFar), z_.assign(padded, kFar);
  for (std::size_t k = 0; k < n; ++k) {
    index_[k] = sorted[k];
    const Eigen::Vector3d p = points_[sorted[k]] - centre_;
    x_[k] = static_cast<float>(p.x()), y_[k] = static_cast<float>(p.y()),
    z_[k] = static_cast<float>(p.z());
  }
  // Boxes of the leaves (of their real points), then of the groups.
  // Box arrays padded (leaves to whole groups, groups to a multiple of 4) with empty boxes,
  // whose distance is infinite.
  const float inf = std::numeric_limits<float>::infinity();
  for (int a = 0; a < 3; ++a) {
    leaf_box_[a].assign(groups_ * kGroup, inf), leaf_box_[3 + a].assign(groups_ * kGroup, -inf);
    group_box_[a].assign((groups_ + 3) / 4 * 4, inf);
    group_box_[3 + a].assign((groups_ + 3) / 4 * 4, -inf);
  }
  for (std::size_t l = 0; l < leaves_; ++l) {
    float box[6] = {inf, inf, inf, -inf, -inf, -inf};
    for (std::size_t k = l * kLeaf; k < std::min(n, (l + 1) * kLeaf); ++k) {
      const float p[3] = {x_[k], y_[k], z_[k]};
      for (int a = 0; a < 3; ++a)
        box[a] = std::min(box[a], p[a]), box[3 + a] = std::max(box[3 + a], p[a]);
    }
    const std::size_t g = l / kGroup;
    for (int a = 0; a < 3; ++a) {
      leaf_box_[a][l] = box[a], leaf_box_[3 + a][l] = box[3 + a];
      group_box_[a][g] = std::min(group_box_[a][g], box[a]);
      group_box_[3 + a][g] = std::max(group_box_[3 + a][g], box[3 + a]);
    }
  }
}

#if defined(__SSE2__)
namespace {

// Squared distances from q to four boxes of a structure-of-arrays box list, from entry i.
inline __m128 box_distance4(const std::vector<float> (&box)[6], std::size_t i, const __m128 q[3]) {
  __m128 sum = _mm_setzero_ps();
  for (int a = 0; a < 3; ++a) {
    const __m128 d = _mm_max_ps(_mm_max_ps(_mm_sub_ps(_mm_loadu_ps(&box[a][i]), q[a]),
                                           _mm_sub_ps(q[a], _mm_loadu_ps(&box[3 + a][i]))),
                                _mm_setzero_ps());
    sum = _mm_add_ps(sum, _mm_mul_ps(d, d));
  }
  return sum;
}

}  // namespace
#endif

std::ptrdiff_t PointBlocks::search(const float q[3], float bound, std::size_t hint) const {
  float best = bound;
  std::ptrdiff_t best_k = -1;
  // Scans leaf l: the first point (in Z-order) strictly nearer than `best`.
  const auto scan_leaf = [&](std::size_t l) {
    const std::size_t base = l * kLeaf;
#if defined(__SSE2__)
    const __m128 qx = _mm_set1_ps(q[0]), qy = _mm_set1_ps(q[1]), qz = _mm_set1_ps(q[2]);
    __m128 d[kLeaf / 4];
    __m128 m = _mm_set1_ps(best);
    for (std::size_t j = 0; j < kLeaf / 4; ++j) {
      const __m128 dx = _mm_sub_ps(_mm_loadu_ps(&x_[base + 4 * j]), qx);
      const __m128 dy = _mm_sub_ps(_mm_loadu_ps(&y_[base + 4 * j]), qy);
      const __m128 dz = _mm_sub_ps(_mm_loadu_ps(&z_[base + 4 * j]), qz);
      d[j] = _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz));
      m = _mm_min_ps(m, d[j]);
    }
    m = _mm_min_ps(m, _mm_shuffle_ps(m, m, _MM_SHUFFLE(1, 0, 3, 2)));
    m = _mm_min_ps(m, _mm_shuffle_ps(m, m, _MM_SHUFFLE(2, 3, 0, 1)));
    const float leaf_min = _mm_cvtss_f32(m);
    if (!(leaf_min < best)) return;
    for (std::size_t j = 0; j < kLeaf / 4; ++j) {
      const int mask = _mm_movemask_ps(_mm_cmpeq_ps(d[j], m));
      if (mask != 0) {
        best = leaf_min;
        best_k = static_cast<std::ptrdiff_t>(base + 4 * j + __builtin_ctz(mask));
        return;
      }
    }
#else
    for (std::size_t k = base; k < base + kLeaf; ++k) {
      const float dx = x_[k] - q[0], dy = y_[k] - q[1], dz = z_[k] - q[2];
      const float d = (dx * dx + dy * dy) + dz * dz;
      if (d < best) best = d, best_k = static_cast<std::ptrdiff_t>(k);
    }
#endif
  };
  if (hint < leaves_) scan_leaf(hint);
  // Lower bounds of every group, then of the leaves of the groups visited; both visited nearest
  // first, until the nearest left is no nearer than the best point found.
  constexpr std::size_t kMaxGroups = 256;
  float group_bound[kMaxGroups];
  const std::size_t groups = (groups_ + 3) / 4 * 4;
  const bool bounded = groups <= kMaxGroups;
  if (bounded) {
#if defined(__SSE2__)
    const __m128 q4[3] = {_mm_set1_ps(q[0]), _mm_set1_ps(q[1]), _mm_set1_ps(q[2])};
    for (std::size_t g = 0; g < groups; g += 4)
      _mm_storeu_ps(group_bound + g, box_distance4(group_box_, g, q4));
#else
    for (std::size_t g = 0; g < groups; ++g) group_bound[g] = box_distance(group_box_, g, q);
#endif
  }
  const auto scan_group = [&](std::size_t g) {
    float leaf_bound[kGroup];
    // The leaves nearer than the best point, in order; the bound shrinks as they are scanned.
    unsigned todo = 0;
#if defined(__SSE2__)
    const __m128 q4[3] = {_mm_set1_ps(q[0]), _mm_set1_ps(q[1]), _mm_set1_ps(q[2])};
    const __m128 limit = _mm_set1_ps(best);
    for (std::size_t l = 0; l < kGroup; l += 4) {
      const __m128 bound4 = box_distance4(leaf_box_, g * kGroup + l, q4);
      _mm_storeu_ps(leaf_bound + l, bound4);
      todo |= static_cast<unsigned>(_mm_movemask_ps(_mm_cmplt_ps(bound4, limit))) << l;
    }
#else
    for (std::size_t l = 0; l < kGroup; ++l) {
      leaf_bound[l] = box_distance(leaf_box_, g * kGroup + l, q);
      todo |= static_cast<unsigned>(leaf_bound[l] < best) << l;
    }
#endif
    for (; todo != 0; todo &= todo - 1) {
      const std::size_t l = static_cast<std::size_t>(__builtin_ctz(todo));
      if (leaf_bound[l] < best) scan_leaf(g * kGroup + l);
    }
  };
  if (!bounded) {
    for (std::size_t g = 0; g < groups_; ++g) {
      if (box_distance(group_box_, g, q) < best) scan_group(g);
    }
    return best_k;
  }
  // Only the groups nearer than the bound can matter: usually a few. The group of the hint leaf
  // first (its nearest points are likely there), then the others in order while still nearer
  // than the best point.
  const std::size_t hint_group = hint < leaves_ ? hint / kGroup : groups;
  if (hint_group < groups && group_bound[hint_group] < best) scan_group(hint_group);
  // The groups still nearer than the best point, tested 64 at a time before any is visited (one
  // branch per group visited, not per group); the bound is checked again as it shrinks.
  for (std::size_t g0 = 0; g0 < groups; g0 += 64) {
    const std::size_t span = std::min<std::size_t>(groups - g0, 64);
    std::uint64_t todo = 0;
#if defined(__SSE2__)
    const __m128 limit = _mm_set1_ps(best);
    for (std::size_t j = 0; j < span; j += 4) {
      todo |= static_cast<std::uint64_t>(
                  _mm_movemask_ps(_mm_cmplt_ps(_mm_loadu_ps(group_bound + g0 + j), limit)))
              << j;
    }
#else
    for (std::size_t j = 0; j < span; ++j)
      todo |= static_cast<std::uint64_t>(group_bound[g0 + j] < best) << j;
#endif
    if (hint_group >= g0 && hint_group < g0 + span)
      todo &= ~(std::uint64_t{1} << (hint_group - g0));
    for (; todo != 0; todo &= todo - 1) {
      const std::size_t g = g0 + static_cast<std::size_t>(__builtin_ctzll(todo));
      if (group_bound[g] < best) scan_group(g);
    }
  }
  return best_k;
}

std::size_t PointBlocks::find(const Eigen::Vector3d& query, double bound_sq,
                              std::size_t hint) const {
  assert(!points_.empty() && "nearest() on empty PointBlocks");
  const Eigen::Vector3d r = query - centre_;
  const float q[3] = {static_cast<float>(r.x()), static_cast<float>(r.y()),
                      static_cast<float>(r.z())};
  // A bound a little above the caller's, against float rounding; without a hit, no bound.
  const float bound = bound_sq < 1e30 ? static_cast<float>(bound_sq * (1.0 + 1e-4) + 1e-12)
                                      : std::numeric_limits<float>::infinity();
  std::ptrdiff_t k = search(q, bound, hint);
  if (k < 0) k = search(q, std::numeric_limits<float>::infinity(), hint);
  return static_cast<std::size_t>(k);
}

PointBlocks::Neighbor PointBlocks::nearest(const Eigen::Vector3d& query, double bound_sq) const {
  Neighbor n;
  n.index = index_[find(query, bound_sq, leaves_)];
  n.squared_distance = (points_[n.index] - query).squaredNorm();
  return n;
}

void PointBlocks::nearest_all(const std::vector<Eigen::Vector3d>& queries,
                              const std::vector<std::uint32_t>& visit,
                              std::vector<Neighbor>& out) const {
  out.resize(queries.size());
  std::size_t previous = index_.size();  // Z-order position of the previous answer
  for (const std::uint32_t i : visit) {
    const Eigen::Vector3d& q = queries[i];
    // The previous answer is a point of the cloud: no farther than it.
    const bool first = previous == index_.size();
    const double bound = first ? kNoBound : (points_[index_[previous]] - q).squaredNorm();
    previous = find(q, bound, first ? leaves_ : previous / kLeaf);
    out[i].index = index_[previous];
    out[i].squared_distance = (points_[out[i].index] - q).squaredNorm();
  }
}

}  // namespace posetriage::core::geometry
