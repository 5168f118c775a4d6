#include "core/geometry/sampling.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <unordered_map>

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

std::vector<std::size_t> farthest_point_sampling(const std::vector<Eigen::Vector3d>& points,
                                                 std::size_t count, std::size_t first) {
  const std::size_t n = points.size();
  std::vector<std::size_t> chosen;
  if (n == 0) return chosen;
  count = std::min(count, n);
  assert(first < n && "FPS start index out of range");
  chosen.reserve(count);
  // Farthest point sampling (exact up to float32 distances), pruned: the points are grouped into
  // spatially compact blocks (Morton order of a coarse grid, 64 points each) that keep their
  // bounding box and the largest squared distance of their points to the chosen set. A new pick
  // cannot bring a block's points closer if the block's box is at least that far from it, so the
  // block is skipped; after the first picks most blocks are. Ties go to the lowest input index, as
  // in the plain algorithm.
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
  constexpr std::size_t kBlock = 64;
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<float> x(n), y(n), z(n), nearest(n, std::numeric_limits<float>::infinity());
  std::vector<std::uint32_t> index(n);
  const Eigen::Vector3d origin = points[first];
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d p = points[order[k].second] - origin;
    x[k] = static_cast<float>(p.x()), y[k] = static_cast<float>(p.y()),
    z[k] = static_cast<float>(p.z());
    index[k] = order[k].second;
  }
  std::vector<Eigen::Array3f> lo(blocks), hi(blocks);
  std::vector<float> block_max(blocks, std::numeric_limits<float>::infinity());
  std::vector<std::size_t> block_arg(
      blocks);  // position (in `order`) of the block's farthest point
  for (std::size_t b = 0; b < blocks; ++b) {
    lo[b] = Eigen::Array3f::Constant(std::numeric_limits<float>::max());
    hi[b] = -lo[b];
    for (std::size_t k = b * kBlock; k < std::min(n, (b + 1) * kBlock); ++k) {
      const Eigen::Array3f p(x[k], y[k], z[k]);
      lo[b] = lo[b].min(p), hi[b] = hi[b].max(p);
    }
    block_arg[b] = b * kBlock;
  }
  std::size_t next = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (index[k] == first) next = k;
  }
  while (chosen.size() < count) {
    chosen.push_back(index[next]);
    const Eigen::Array3f c(x[next], y[next], z[next]);
    for (std::size_t b = 0; b < blocks; ++b) {
      const float gap = (lo[b] - c).max(c - hi[b]).max(0.0f).matrix().squaredNorm();
      if (gap >= block_max[b]) continue;  // no point of the block comes closer
      const std::size_t end = std::min(n, (b + 1) * kBlock);
      float best = -1.0f;
      std::size_t arg = b * kBlock;
      for (std::size_t k = b * kBlock; k < end; ++k) {
        const float dx = x[k] - c.x(), dy = y[k] - c.y(), dz = z[k] - c.z();
        const float d = std::min(nearest[k], dx * dx + dy * dy + dz * dz);
        nearest[k] = d;
        if (d > best || (d == best && index[k] < index[arg])) best = d, arg = k;
      }
      block_max[b] = best;
      block_arg[b] = arg;
    }
    float best = -1.0f;
    for (std::size_t b = 0; b < blocks; ++b) {
      const std::size_t k = block_arg[b];
      if (block_max[b] > best || (block_max[b] == best && index[k] < index[next]))
        best = block_max[b], next = k;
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
  std::unordered_map<std::uint64_t, std::pair<std::uint32_t, std::uint32_t>> cells;
  for (std::size_t k = 0; k < n;) {
    std::size_t e = k;
    while (e < n && sorted[e].first == sorted[k].first) ++e;
    cells[sorted[k].first] = {static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(e)};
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
  std::vector<std::size_t> kept;
  kept.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& p = cloud.points[i];
    const Eigen::Vector3i c = cell_of(p);
    int found = 0;
    for (const Eigen::Vector3i& o : offsets) {
      const auto it = cells.find(key_of(c + o));
      if (it == cells.end()) continue;
      for (std::uint32_t k = it->second.first; k < it->second.second && found < min_neighbours;
           ++k) {
        const std::uint32_t j = sorted[k].second;
        found += j != i && (cloud.points[j] - p).squaredNorm() <= r2;
      }
      if (found >= min_neighbours) break;
    }
    if (found >= min_neighbours) kept.push_back(i);
  }
  return select(cloud, kept);
}

}  // namespace posetriage::core
