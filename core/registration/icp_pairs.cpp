#include "core/registration/icp_pairs.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/parallel.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#include <xmmintrin.h>
#endif

// The scalar path must round exactly as the SSE2 one: no fused multiply-adds.
#if defined(__GNUC__) && !defined(__clang__)
#define POSETRIAGE_NO_CONTRACT __attribute__((optimize("fp-contract=off")))
#else
#define POSETRIAGE_NO_CONTRACT
#endif

namespace posetriage::core::registration {

double PairSums::rmse() const {
  return count ? std::sqrt(sum_squared_distance / static_cast<double>(count)) : 0.0;
}

Eigen::Isometry3d PairSums::fit(const Eigen::Vector3d& model_centre,
                                const Eigen::Vector3d& scene_centre) const {
  // The rotation from the SVD of the centred cross-covariance
  // H = sum (m - m_bar)(s - s_bar)^T = U S V^T is R = V diag(1, 1, det(V U^T)) U^T, and
  // t = s_bar - R m_bar (the local frames' shifts cancel in H and return in t).
  const double n = static_cast<double>(count);
  const Eigen::Vector3d m_bar = sum_m / n;
  const Eigen::Vector3d s_bar = sum_s / n;
  const Eigen::Matrix3d H = sum_m_sT - n * m_bar * s_bar.transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = svd.matrixV() * D * svd.matrixU().transpose();
  T.translation() = (scene_centre + s_bar) - T.linear() * (model_centre + m_bar);
  return T;
}

namespace {

// Points per lane summed in single precision before the partial sums move to double.
constexpr int kBlockGroups = 16;

// The pass's inputs: the transform into the model's local frame, q = A s + b, and the reach.
struct Placement {
  float A[9];  // row-major
  float b[3];
  float max_sq;
};

Placement placement(const ModelIndex::LocalGrid& grid, const IcpScene& scene,
                    const Eigen::Isometry3d& T_scene_model, double max_sq) {
  const Eigen::Isometry3d T_model_scene = T_scene_model.inverse();
  const Eigen::Vector3d b = T_model_scene * scene.centre() - grid.centre;
  Placement p;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) p.A[3 * r + c] = static_cast<float>(T_model_scene.linear()(r, c));
    p.b[r] = static_cast<float>(b[r]);
  }
  p.max_sq = static_cast<float>(max_sq);
  return p;
}

// Per-lane sums of one pass in double: 3 (m) + 3 (s) + 9 (m s^T) + 1 (squared distance).
constexpr int kSums = 16;
struct LaneSums {
  double v[kSums][4] = {};

  // The four lanes combined in a fixed order, into PairSums.
  PairSums total(std::size_t count) const {
    double t[kSums];
    for (int k = 0; k < kSums; ++k) t[k] = (v[k][0] + v[k][1]) + (v[k][2] + v[k][3]);
    PairSums s;
    s.count = count;
    s.sum_m = Eigen::Vector3d(t[0], t[1], t[2]);
    s.sum_s = Eigen::Vector3d(t[3], t[4], t[5]);
    for (int a = 0; a < 3; ++a) {
      for (int c = 0; c < 3; ++c) s.sum_m_sT(a, c) = t[6 + 3 * a + c];
    }
    s.sum_squared_distance = t[15];
    return s;
  }
};

// The grid cell of a local point, from the per-axis float cell coordinates.
inline std::uint32_t cell_index(const ModelIndex::LocalGrid& g, const int i[3]) {
  return g.axis_offset[0][i[0]] + g.axis_offset[1][i[1]] + g.axis_offset[2][i[2]];
}

POSETRIAGE_NO_CONTRACT
PairSums pass_scalar(const ModelIndex::LocalGrid& g, const IcpScene& scene, const Placement& p) {
  const std::size_t n = scene.points().size();
  const std::size_t padded = (n + 3) / 4 * 4;
  const float* sx[3] = {scene.local(0), scene.local(1), scene.local(2)};
  LaneSums lanes;
  float block[kSums][4] = {};
  std::size_t count = 0;
  for (std::size_t i0 = 0, group = 0; i0 < padded; i0 += 4, ++group) {
    for (int j = 0; j < 4; ++j) {
      const std::size_t i = i0 + static_cast<std::size_t>(j);
      const float s[3] = {sx[0][i], sx[1][i], sx[2][i]};
      // Placed in the model's local frame, then its cell.
      float q[3];
      int cell[3];
      for (int r = 0; r < 3; ++r) {
        q[r] = ((p.A[3 * r] * s[0] + p.A[3 * r + 1] * s[1]) + p.A[3 * r + 2] * s[2]) + p.b[r];
        const float f = (q[r] - g.origin[r]) * g.inv_resolution;
        cell[r] = static_cast<int>(std::min(std::max(f, 0.0f), g.last[r]));
      }
      // The nearest of the cell's candidates (the first of equals).
      const ModelIndex::Cell& c = g.cells[cell_index(g, cell)];
      float best_sq = 0.0f;
      const float* best = nullptr;
      for (int k = 0; k < ModelIndex::kCandidates; ++k) {
        const float* m = g.points + 4 * static_cast<std::size_t>(c[k]);
        const float dx = m[0] - q[0], dy = m[1] - q[1], dz = m[2] - q[2];
        const float sq = (dx * dx + dy * dy) + dz * dz;
        if (best == nullptr || sq < best_sq) best_sq = sq, best = m;
      }
      // The pair's share of the sums, zero for a point out of reach or of the padding.
      const bool in = i < n && best_sq <= p.max_sq;
      count += in;
      const float m[3] = {in ? best[0] : 0.0f, in ? best[1] : 0.0f, in ? best[2] : 0.0f};
      for (int a = 0; a < 3; ++a) {
        block[a][j] += m[a];
        block[3 + a][j] += in ? s[a] : 0.0f;
        for (int b = 0; b < 3; ++b) block[6 + 3 * a + b][j] += m[a] * s[b];
      }
      block[15][j] += in ? best_sq : 0.0f;
    }
    if (group % kBlockGroups == kBlockGroups - 1 || i0 + 4 >= padded) {
      for (int k = 0; k < kSums; ++k) {
        for (int j = 0; j < 4; ++j) lanes.v[k][j] += static_cast<double>(block[k][j]);
        std::fill(block[k], block[k] + 4, 0.0f);
      }
    }
  }
  return lanes.total(count);
}

#if defined(__SSE2__)
// Four scene points placed in the model's local frame (x, y and z of the four, structure of
// arrays), and their cells.
struct Placed {
  __m128 q[3];
  std::uint32_t cell[4];
};

// Groups placed ahead of the one being paired, their cells prefetched meanwhile.
constexpr std::size_t kAhead = 4;

// Floats per block of kBlockGroups groups: its kSums sums in four lanes.
constexpr std::size_t kBlockFloats = kSums * 4;

// The groups of blocks [first_block, last_block) (the last may be partial): each block's sums
// in single precision into `out` (kBlockFloats per block, from first_block's), and the number
// of pairs in reach.
std::size_t pass_sse2(const ModelIndex::LocalGrid& g, const IcpScene& scene, const Placement& p,
                      std::size_t first_block, std::size_t last_block, float* out) {
  const std::size_t n = scene.points().size();
  const std::size_t first = first_block * kBlockGroups;
  const std::size_t groups = std::min((n + 3) / 4, last_block * kBlockGroups);
  const float* sx[3] = {scene.local(0), scene.local(1), scene.local(2)};
  __m128 A[9], b[3], origin[3], last[3];
  for (int k = 0; k < 9; ++k) A[k] = _mm_set1_ps(p.A[k]);
  for (int r = 0; r < 3; ++r) {
    b[r] = _mm_set1_ps(p.b[r]);
    origin[r] = _mm_set1_ps(g.origin[r]);
    last[r] = _mm_set1_ps(g.last[r]);
  }
  const __m128 inv = _mm_set1_ps(g.inv_resolution), zero = _mm_setzero_ps();
  const __m128 max_sq = _mm_set1_ps(p.max_sq);
  const __m128 lane = _mm_setr_ps(0.0f, 1.0f, 2.0f, 3.0f);
  const __m128 n_f = _mm_set1_ps(static_cast<float>(n));

  // Places group `group`, computes its cells and prefetches them.
  const auto place = [&](std::size_t group, Placed& out) {
    const std::size_t i0 = 4 * group;
    const __m128 s[3] = {_mm_loadu_ps(sx[0] + i0), _mm_loadu_ps(sx[1] + i0),
                         _mm_loadu_ps(sx[2] + i0)};
    alignas(16) int cell[3][4];
    for (int r = 0; r < 3; ++r) {
      out.q[r] = _mm_add_ps(
          _mm_add_ps(_mm_add_ps(_mm_mul_ps(A[3 * r], s[0]), _mm_mul_ps(A[3 * r + 1], s[1])),
                     _mm_mul_ps(A[3 * r + 2], s[2])),
          b[r]);
      const __m128 f = _mm_mul_ps(_mm_sub_ps(out.q[r], origin[r]), inv);
      _mm_store_si128(reinterpret_cast<__m128i*>(cell[r]),
                      _mm_cvttps_epi32(_mm_min_ps(_mm_max_ps(f, zero), last[r])));
    }
    for (int j = 0; j < 4; ++j) {
      const int at[3] = {cell[0][j], cell[1][j], cell[2][j]};
      out.cell[j] = cell_index(g, at);
      _mm_prefetch(reinterpret_cast<const char*>(&g.cells[out.cell[j]]), _MM_HINT_T0);
    }
  };
  // a where mask is set, b elsewhere.
  const auto select = [](__m128 mask, __m128 a, __m128 b) {
    return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b));
  };

  __m128 block[kSums];
  for (__m128& v : block) v = zero;
  std::size_t count = 0;
  Placed ring[kAhead];
  for (std::size_t k = first; k < first + kAhead && k < groups; ++k) place(k, ring[k % kAhead]);
  for (std::size_t group = first; group < groups; ++group) {
    const Placed placed = ring[group % kAhead];
    if (group + kAhead < groups) place(group + kAhead, ring[group % kAhead]);
    // Candidate k of the four points at once: its distances, and the nearest so far (a later
    // candidate only where strictly nearer: the first of equals).
    const ModelIndex::Cell* cells[4] = {&g.cells[placed.cell[0]], &g.cells[placed.cell[1]],
                                        &g.cells[placed.cell[2]], &g.cells[placed.cell[3]]};
    __m128 chosen[3], sq;
    for (int k = 0; k < ModelIndex::kCandidates; ++k) {
      __m128 m[4];
      for (int j = 0; j < 4; ++j)
        m[j] = _mm_load_ps(g.points + 4 * static_cast<std::size_t>((*cells[j])[k]));
      _MM_TRANSPOSE4_PS(m[0], m[1], m[2], m[3]);  // x, y, z (and 0) of the four candidates
      const __m128 dx = _mm_sub_ps(m[0], placed.q[0]), dy = _mm_sub_ps(m[1], placed.q[1]),
                   dz = _mm_sub_ps(m[2], placed.q[2]);
      const __m128 d =
          _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz));
      if (k == 0) {
        sq = d, chosen[0] = m[0], chosen[1] = m[1], chosen[2] = m[2];
      } else {
        const __m128 nearer = _mm_cmplt_ps(d, sq);
        sq = select(nearer, d, sq);
        for (int a = 0; a < 3; ++a) chosen[a] = select(nearer, m[a], chosen[a]);
      }
    }
    // The pairs' shares of the sums, zero for points out of reach or of the padding.
    const std::size_t i0 = 4 * group;
    const __m128 s[3] = {_mm_loadu_ps(sx[0] + i0), _mm_loadu_ps(sx[1] + i0),
                         _mm_loadu_ps(sx[2] + i0)};
    const __m128 index = _mm_add_ps(_mm_set1_ps(static_cast<float>(i0)), lane);
    const __m128 in = _mm_and_ps(_mm_cmple_ps(sq, max_sq), _mm_cmplt_ps(index, n_f));
    static constexpr std::uint8_t kBits[16] = {0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4};
    count += kBits[_mm_movemask_ps(in)];
    const __m128 m[3] = {_mm_and_ps(chosen[0], in), _mm_and_ps(chosen[1], in),
                         _mm_and_ps(chosen[2], in)};
    for (int a = 0; a < 3; ++a) {
      block[a] = _mm_add_ps(block[a], m[a]);
      block[3 + a] = _mm_add_ps(block[3 + a], _mm_and_ps(s[a], in));
      for (int c = 0; c < 3; ++c) {
        block[6 + 3 * a + c] = _mm_add_ps(block[6 + 3 * a + c], _mm_mul_ps(m[a], s[c]));
      }
    }
    block[15] = _mm_add_ps(block[15], _mm_and_ps(sq, in));
    if (group % kBlockGroups == kBlockGroups - 1 || group + 1 == groups) {
      float* f = out + (group / kBlockGroups - first_block) * kBlockFloats;
      for (int k = 0; k < kSums; ++k) {
        _mm_storeu_ps(f + 4 * k, block[k]);
        block[k] = zero;
      }
    }
  }
  return count;
}

// Blocks per task of a parallel pass: 1,024 points, a few microseconds of work against the
// fork-join's fraction of one.
constexpr std::size_t kTaskBlocks = 16;

// pass_sse2 over the whole scene, its blocks split into tasks (parallel_for); the blocks' sums
// are added into the double lanes in block order, as one serial pass adds them, so the result
// is the same to the bit with any thread count.
PairSums pass_sse2(const ModelIndex::LocalGrid& g, const IcpScene& scene, const Placement& p) {
  const std::size_t n = scene.points().size();
  const std::size_t blocks = ((n + 3) / 4 + kBlockGroups - 1) / kBlockGroups;
  const std::size_t tasks = (blocks + kTaskBlocks - 1) / kTaskBlocks;
  // Reused by the thread that runs ICP: no allocation per iteration.
  thread_local std::vector<float> sums;
  thread_local std::vector<std::size_t> counts;
  sums.resize(blocks * kBlockFloats);
  counts.assign(tasks, 0);
  // Through pointers: a thread_local named inside the task would be the helper's own.
  float* const out = sums.data();
  std::size_t* const pairs = counts.data();
  parallel_for(tasks, [&](std::size_t t) {
    const std::size_t b0 = t * kTaskBlocks, b1 = std::min(blocks, b0 + kTaskBlocks);
    pairs[t] = pass_sse2(g, scene, p, b0, b1, out + b0 * kBlockFloats);
  });
  std::size_t count = 0;
  for (const std::size_t c : counts) count += c;
  LaneSums lanes;
  for (std::size_t b = 0; b < blocks; ++b) {
    const float* f = sums.data() + b * kBlockFloats;
    for (int k = 0; k < kSums; ++k) {
      for (int j = 0; j < 4; ++j) lanes.v[k][j] += static_cast<double>(f[4 * k + j]);
    }
  }
  return lanes.total(count);
}
#endif

}  // namespace

PairSums pair_scene_to_model(const ModelIndex::LocalGrid& grid, const IcpScene& scene,
                             const Eigen::Isometry3d& T_scene_model, double max_sq, PairPath path) {
  if (scene.points().empty()) return {};
  const Placement p = placement(grid, scene, T_scene_model, max_sq);
#if defined(__SSE2__)
  if (path == PairPath::simd) return pass_sse2(grid, scene, p);
#endif
  return pass_scalar(grid, scene, p);
}

}  // namespace posetriage::core::registration
