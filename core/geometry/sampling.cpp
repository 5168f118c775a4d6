#include "core/geometry/sampling.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <random>
#include <unordered_map>

#include "core/geometry/kdtree.hpp"

namespace posetriage::core {

PointCloud sample_surface(const TriangleMesh& mesh, std::size_t count, std::uint64_t seed) {
  assert(!mesh.triangles.empty() && "sampling a mesh without triangles");
  // Cumulative triangle areas: a uniform draw over [0, total) picks a triangle by area.
  std::vector<double> cumulative(mesh.triangles.size());
  std::vector<Eigen::Vector3d> face_normals(mesh.triangles.size());
  double total = 0.0;
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& t = mesh.triangles[i];
    const Eigen::Vector3d cross =
        (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]);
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
  // Squared distance of every point to the chosen set, updated after each pick.
  std::vector<double> nearest(n, std::numeric_limits<double>::infinity());
  std::size_t next = first;
  while (chosen.size() < count) {
    chosen.push_back(next);
    const Eigen::Vector3d& c = points[next];
    double farthest = -1.0;
    for (std::size_t i = 0; i < n; ++i) {
      nearest[i] = std::min(nearest[i], (points[i] - c).squaredNorm());
      if (nearest[i] > farthest) {
        farthest = nearest[i];
        next = i;
      }
    }
  }
  return chosen;
}

namespace {

using VoxelKey = Eigen::Matrix<std::int64_t, 3, 1>;

struct VoxelKeyHash {
  std::size_t operator()(const VoxelKey& k) const {
    // Large primes spread neighbouring voxels over the buckets.
    return static_cast<std::size_t>(k.x()) * 73856093u ^ static_cast<std::size_t>(k.y()) * 19349669u ^
           static_cast<std::size_t>(k.z()) * 83492791u;
  }
};

// The voxel of p; coordinates are clamped to +-2^62 voxels so the cast stays defined.
VoxelKey voxel_of(const Eigen::Vector3d& p, double inv) {
  constexpr double kLimit = 4.6e18;
  const Eigen::Vector3d f = (p * inv).array().floor().max(-kLimit).min(kLimit);
  return f.cast<std::int64_t>();
}

}  // namespace

PointCloud voxel_downsample(const PointCloud& cloud, double voxel_size) {
  if (voxel_size <= 0.0) return cloud;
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
  if (!(radius > 0.0) || min_neighbours < 1 || cloud.points.size() <= static_cast<std::size_t>(min_neighbours)) {
    return radius > 0.0 && min_neighbours >= 1 ? PointCloud{} : cloud;
  }
  const KdTree tree(cloud.points);
  const double r2 = radius * radius;
  std::vector<std::size_t> kept;
  kept.reserve(cloud.points.size());
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    // The query point is its own nearest neighbour; the min_neighbours-th other one decides.
    const auto neighbours = tree.knn(cloud.points[i], static_cast<std::size_t>(min_neighbours) + 1);
    if (neighbours.back().squared_distance <= r2) kept.push_back(i);
  }
  return select(cloud, kept);
}

}  // namespace posetriage::core
