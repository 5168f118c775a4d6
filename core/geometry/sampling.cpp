#include "core/geometry/sampling.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <unordered_map>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace posetriage::core {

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

constexpr std::size_t kFpsBlock = 64;

// One FPS block after a new pick c: each point's squared distance to the chosen set lowered to
// its distance to c, then the farthest point of the block (equal distances: the lowest input
// index) as its offset in `arg` and its distance returned.
float update_block(const float* x, const float* y, const float* z, float* nearest,
                   const std::uint32_t* index, const float c[3], std::size_t& arg) {
  float best = -1.0f;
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
    const __m128 old = _mm_loadu_ps(nearest + k);
    const __m128 lowered = _mm_min_ps(d, old);
    _mm_storeu_ps(nearest + k, lowered);
    top = _mm_max_ps(top, lowered);
  }
  top = _mm_max_ps(top, _mm_shuffle_ps(top, top, _MM_SHUFFLE(1, 0, 3, 2)));
  top = _mm_max_ps(top, _mm_shuffle_ps(top, top, _MM_SHUFFLE(2, 3, 0, 1)));
  best = _mm_cvtss_f32(top);
  // The lowest input index among the points at that distance.
  arg = kFpsBlock;
  for (std::size_t k = 0; k < kFpsBlock; k += 4) {
    int mask = _mm_movemask_ps(_mm_cmpeq_ps(_mm_loadu_ps(nearest + k), top));
    while (mask != 0) {
      const std::size_t j =
          k + static_cast<std::size_t>(__builtin_ctz(static_cast<unsigned>(mask)));
      if (arg == kFpsBlock || index[j] < index[arg]) arg = j;
      mask &= mask - 1;
    }
  }
#else
  for (std::size_t k = 0; k < kFpsBlock; ++k) {
    const float dx = x[k] - c[0], dy = y[k] - c[1], dz = z[k] - c[2];
    nearest[k] = std::min(nearest[k], dx * dx + dy * dy + dz * dz);
  }
  arg = 0;
  for (std::size_t k = 0; k < kFpsBlock; ++k) {
    if (nearest[k] > best || (nearest[k] == best && index[k] < index[arg]))
      best = nearest[k], arg = k;
  }
#endif
  return best;
}

}  // namespace

std::vector<std::size_t> farthest_point_sampling(const std::vector<Eigen::Vector3d>& points,
                                                 std::size_t count, std::size_t first) {
  const std::size_t n = points.size();
  std::vector<std::size_t> chosen;
  if (n == 0) return chosen;
  count = std::min(count, n);
  assert(first < n && "FPS start index out of range");
  chosen.reserve(count);
  // Farthest point sampling (exact up to float32 distances), pruned: the points are grouped into
  // spatially compact blocks (Morton order of a coarse grid, 64 points each) and groups of 8
  // blocks, which keep their bounding box and the largest squared distance of their points to
  // the chosen set. A new pick cannot bring a block's (a group's) points closer if its box is at
  // least that far from it, so it is skipped; after the first picks most groups are. Ties go to
  // the lowest input index, as in the plain algorithm.
  const Eigen::AlignedBox3d box = bounds(points);
  const double extent = std::max(box.sizes().maxCoeff(), 1e-9);
  std::vector<std::pair<std::uint64_t, std::uint32_t>> order(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d q = (points[i] - box.min()) / extent * 1023.0;
    std::uint64_t key = 0;
    for (int bit = 9; bit >= 0; --bit) {
      for (int axis = 0; axis < 3; ++axis) {
        key = (key << 1) |
              ((static_cast<std::uint64_t>(std::clamp(q[axis], 0.0, 1023.0)) >> bit) & 1u);
      }
    }
    order[i] = {key, static_cast<std::uint32_t>(i)};
  }
  std::sort(order.begin(), order.end());
  constexpr std::size_t kBlock = kFpsBlock, kGroup = 8;
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  const std::size_t groups = (blocks + kGroup - 1) / kGroup;
  // Padded to whole blocks; a padding entry's distance stays -1, so it is never the farthest.
  const std::size_t padded = blocks * kBlock;
  std::vector<float> x(padded, 0.0f), y(padded, 0.0f), z(padded, 0.0f);
  std::vector<float> nearest(padded, -1.0f);
  std::fill(nearest.begin(), nearest.begin() + n, std::numeric_limits<float>::infinity());
  std::vector<std::uint32_t> index(padded, std::numeric_limits<std::uint32_t>::max());
  const Eigen::Vector3d origin = points[first];
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d p = points[order[k].second] - origin;
    x[k] = static_cast<float>(p.x()), y[k] = static_cast<float>(p.y()),
    z[k] = static_cast<float>(p.z());
    index[k] = order[k].second;
  }
  // Boxes (lo x, y, z, hi x, y, z) of the blocks and the groups; each one's farthest point
  // (its squared distance and its position in `order`).
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<std::array<float, 6>> block_box(blocks), group_box(groups);
  for (auto& b : group_box) b = {inf, inf, inf, -inf, -inf, -inf};
  std::vector<float> block_max(blocks, inf), group_max(groups, inf);
  std::vector<std::size_t> block_arg(blocks), group_arg(groups);
  for (std::size_t b = 0; b < blocks; ++b) {
    std::array<float, 6>& bb = block_box[b];
    bb = {inf, inf, inf, -inf, -inf, -inf};
    for (std::size_t k = b * kBlock; k < std::min(n, (b + 1) * kBlock); ++k) {
      const float p[3] = {x[k], y[k], z[k]};
      for (int a = 0; a < 3; ++a)
        bb[a] = std::min(bb[a], p[a]), bb[3 + a] = std::max(bb[3 + a], p[a]);
    }
    std::array<float, 6>& gb = group_box[b / kGroup];
    for (int a = 0; a < 3; ++a)
      gb[a] = std::min(gb[a], bb[a]), gb[3 + a] = std::max(gb[3 + a], bb[3 + a]);
    block_arg[b] = b * kBlock;
  }
  for (std::size_t g = 0; g < groups; ++g) group_arg[g] = g * kGroup * kBlock;
  const auto gap = [](const std::array<float, 6>& b, const float c[3]) {
    float sum = 0.0f;
    for (int a = 0; a < 3; ++a) {
      const float d = std::max(std::max(b[a] - c[a], c[a] - b[3 + a]), 0.0f);
      sum += d * d;
    }
    return sum;
  };
  // (value, position) of the farther one; equal values: the lower input index.
  const auto farther = [&](float v, std::size_t k, float best, std::size_t best_k) {
    return v > best || (v == best && index[k] < index[best_k]);
  };
  std::size_t next = 0, arg_in_block = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (index[k] == first) next = k;
  }
  while (chosen.size() < count) {
    chosen.push_back(index[next]);
    const float c[3] = {x[next], y[next], z[next]};
    for (std::size_t g = 0; g < groups; ++g) {
      if (gap(group_box[g], c) >= group_max[g]) continue;  // no point of the group comes closer
      const std::size_t group_end = std::min(blocks, (g + 1) * kGroup);
      for (std::size_t b = g * kGroup; b < group_end; ++b) {
        if (gap(block_box[b], c) >= block_max[b]) continue;  // nor of the block
        const std::size_t begin = b * kBlock;
        block_max[b] = update_block(x.data() + begin, y.data() + begin, z.data() + begin,
                                    nearest.data() + begin, index.data() + begin, c, arg_in_block);
        const std::size_t arg = begin + arg_in_block;
        block_arg[b] = arg;
      }
      float best = -1.0f;
      std::size_t arg = group_arg[g];
      for (std::size_t b = g * kGroup; b < group_end; ++b) {
        if (farther(block_max[b], block_arg[b], best, arg)) best = block_max[b], arg = block_arg[b];
      }
      group_max[g] = best;
      group_arg[g] = arg;
    }
    float best = -1.0f;
    for (std::size_t g = 0; g < groups; ++g) {
      if (farther(group_max[g], group_arg[g], best, next)) best = group_max[g], next = group_arg[g];
    }
  }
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
  while (capacity < 2 * cloud.size()) capacity *= 2;
  std::vector<std::uint64_t> table_key(capacity, 0);
  std::vector<std::uint32_t> table_slot(capacity);
  std::vector<Eigen::Vector3d> sums, normal_sums;
  std::vector<int> counts;
  sums.reserve(cloud.size()), normal_sums.reserve(cloud.size()), counts.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const std::uint64_t key = keys[i];
    std::size_t h = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> 32) & (capacity - 1);
    while (table_key[h] != 0 && table_key[h] != key) h = (h + 1) & (capacity - 1);
    if (table_key[h] == 0) {
      table_key[h] = key;
      table_slot[h] = static_cast<std::uint32_t>(sums.size());
      sums.push_back(Eigen::Vector3d::Zero());
      normal_sums.push_back(Eigen::Vector3d::Zero());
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
  // A hash grid of cells `radius` wide: the neighbours of a point lie in its cell and the 26
  // around it. Points are sorted by cell so that each cell is one contiguous range; the search
  // stops as soon as enough neighbours are found (its own cell first), so dense surfaces cost
  // little.
  const auto cell_of = [radius](const Eigen::Vector3d& p) {
    return Eigen::Vector3i(static_cast<int>(std::floor(p.x() / radius)),
                           static_cast<int>(std::floor(p.y() / radius)),
                           static_cast<int>(std::floor(p.z() / radius)));
  };
  const auto key_of = [](const Eigen::Vector3i& c) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.x()) & 0x1fffff) << 42) |
           (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.y()) & 0x1fffff) << 21) |
           (static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.z()) & 0x1fffff));
  };
  std::vector<std::pair<std::uint64_t, std::uint32_t>> sorted(n);
  for (std::size_t i = 0; i < n; ++i)
    sorted[i] = {key_of(cell_of(cloud.points[i])), static_cast<std::uint32_t>(i)};
  std::sort(sorted.begin(), sorted.end());
  // Occupied cell -> its range in `sorted`, in a flat open-addressing table (keys use 63 bits,
  // so all ones marks an empty slot).
  constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  std::size_t capacity = 16;
  while (capacity < 2 * n) capacity *= 2;
  std::vector<std::uint64_t> cell_key(capacity, kEmpty);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> cell_range(capacity);
  const auto slot_of = [&](std::uint64_t key) {
    std::size_t h = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> 32) & (capacity - 1);
    while (cell_key[h] != kEmpty && cell_key[h] != key) h = (h + 1) & (capacity - 1);
    return h;
  };
  for (std::size_t k = 0; k < n;) {
    std::size_t e = k;
    while (e < n && sorted[e].first == sorted[k].first) ++e;
    const std::size_t h = slot_of(sorted[k].first);
    cell_key[h] = sorted[k].first;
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
  // The points in cell order, so that a cell's neighbours are read from contiguous memory; each
  // point visited in that order too (its own cell's range is hot), kept in input order.
  std::vector<Eigen::Vector3d> in_cells(n);
  for (std::size_t k = 0; k < n; ++k) in_cells[k] = cloud.points[sorted[k].second];
  std::vector<bool> keep(n, false);
  for (std::size_t at = 0; at < n; ++at) {
    const Eigen::Vector3d& p = in_cells[at];
    const Eigen::Vector3i c = cell_of(p);
    int found = 0;
    for (const Eigen::Vector3i& o : offsets) {
      const std::size_t h = slot_of(key_of(c + o));
      if (cell_key[h] == kEmpty) continue;
      for (std::uint32_t k = cell_range[h].first;
           k < cell_range[h].second && found < min_neighbours; ++k) {
        found += k != at && (in_cells[k] - p).squaredNorm() <= r2;
      }
      if (found >= min_neighbours) break;
    }
    keep[sorted[at].second] = found >= min_neighbours;
  }
  std::vector<std::size_t> kept;
  kept.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (keep[i]) kept.push_back(i);
  }
  return select(cloud, kept);
}

}  // namespace posetriage::core
