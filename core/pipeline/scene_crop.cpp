#include "core/pipeline/scene_crop.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <unordered_map>

namespace posetriage::core::pipeline {

namespace {

// A cell of a uniform grid, hashed for the unordered maps below.
struct Cell {
  int x, y, z;
  bool operator==(const Cell& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct CellHash {
  std::size_t operator()(const Cell& c) const {
    return (static_cast<std::size_t>(c.x) * 73856093u) ^
           (static_cast<std::size_t>(c.y) * 19349663u) ^
           (static_cast<std::size_t>(c.z) * 83492791u);
  }
};
Cell cell_of(const Eigen::Vector3d& p, double size) {
  return {static_cast<int>(std::floor(p.x() / size)), static_cast<int>(std::floor(p.y() / size)),
          static_cast<int>(std::floor(p.z() / size))};
}

// Union-find over point indices.
struct Components {
  explicit Components(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::size_t find(std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void join(std::size_t a, std::size_t b) { parent[find(a)] = find(b); }
  std::vector<std::size_t> parent;
};

// The support plane by RANSAC over a subsample: n . p + d = 0 with n towards the camera (the
// origin) and the hypothesis centre at least `above` on that side. Returns false if none holds
// min_fraction of the points.
bool support_plane(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& centre,
                   const HypothesisCropConfig& config, Eigen::Vector3d* normal, double* offset) {
  if (points.size() < 3) return false;
  const std::size_t step = std::max<std::size_t>(1, points.size() / 2000);
  std::vector<const Eigen::Vector3d*> sample;
  for (std::size_t i = 0; i < points.size(); i += step) sample.push_back(&points[i]);
  std::mt19937_64 rng(config.seed);
  std::uniform_int_distribution<std::size_t> pick(0, sample.size() - 1);
  std::size_t best = 0;
  for (int it = 0; it < config.plane_iterations; ++it) {
    const Eigen::Vector3d& a = *sample[pick(rng)];
    const Eigen::Vector3d& b = *sample[pick(rng)];
    const Eigen::Vector3d& c = *sample[pick(rng)];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-9) continue;
    n.normalize();
    double d = -n.dot(a);
    if (d < 0.0) n = -n, d = -d;  // the camera (origin) on the positive side
    if (n.dot(centre) + d < config.above_plane) continue;  // the object must stand on it
    std::size_t inliers = 0;
    for (const Eigen::Vector3d* p : sample)
      inliers += std::abs(n.dot(*p) + d) < config.plane_threshold;
    if (inliers > best) {
      best = inliers;
      *normal = n;
      *offset = d;
    }
  }
  return best >= 3 && static_cast<double>(best) >=
                          config.min_plane_fraction * static_cast<double>(sample.size());
}

// The pixel stride that keeps `count` points (found at stride 1) under `max_points`.
int stride_for(std::size_t count, std::size_t max_points) {
  if (max_points == 0 || count <= max_points) return 1;
  return static_cast<int>(
      std::ceil(std::sqrt(static_cast<double>(count) / static_cast<double>(max_points))));
}

}  // namespace

geometry::PointCloud crop_mask(const geometry::DepthImage& depth,
                               const geometry::PinholeCamera& camera,
                               const std::vector<std::uint8_t>& mask, std::size_t max_points) {
  geometry::PointCloud out;
  if (mask.size() != depth.depth.size()) return out;
  // One pass over the image: every valid pixel, back-projected, with its pixel; above
  // max_points the ones on every k-th row and column are kept afterwards (the same points, in
  // the same order, as a second pass at that stride).
  std::vector<std::pair<int, int>> pixels;
  for (int v = 0; v < depth.height; ++v) {
    for (int u = 0; u < depth.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * depth.width + u;
      if (mask[i] == 0 || !(depth.depth[i] > 0.0f) || !std::isfinite(depth.depth[i])) continue;
      const double z = depth.depth[i];
      out.points.emplace_back((u - camera.cx) * z / camera.fx, (v - camera.cy) * z / camera.fy, z);
      pixels.emplace_back(u, v);
    }
  }
  const int stride = stride_for(out.points.size(), max_points);
  if (stride > 1) {
    std::size_t kept = 0;
    for (std::size_t k = 0; k < pixels.size(); ++k) {
      if (pixels[k].first % stride == 0 && pixels[k].second % stride == 0)
        out.points[kept++] = out.points[k];
    }
    out.points.resize(kept);
  }
  return out;
}

HypothesisCrop crop_around_hypothesis(const geometry::DepthImage& depth,
                                      const geometry::PinholeCamera& camera,
                                      const Eigen::Vector3d& centre, double radius,
                                      const std::vector<Eigen::Vector3d>& placed_model,
                                      const HypothesisCropConfig& config) {
  HypothesisCrop out;
  if (!(radius > 0.0) || !centre.allFinite() || centre.z() <= 0.0) return out;
  // Only the pixels the sphere can project to: the image box of its bounding cube's corners (the
  // whole image where the sphere reaches behind the camera).
  int u0 = 0, u1 = depth.width - 1, v0 = 0, v1 = depth.height - 1;
  if (centre.z() - radius > 1e-3) {
    double umin = 1e18, umax = -1e18, vmin = 1e18, vmax = -1e18;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d c =
          centre + radius * Eigen::Vector3d(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1);
      umin = std::min(umin, camera.fx * c.x() / c.z() + camera.cx),
      umax = std::max(umax, camera.fx * c.x() / c.z() + camera.cx);
      vmin = std::min(vmin, camera.fy * c.y() / c.z() + camera.cy),
      vmax = std::max(vmax, camera.fy * c.y() / c.z() + camera.cy);
    }
    u0 = static_cast<int>(std::max(0.0, std::floor(umin)));
    u1 = static_cast<int>(std::min(static_cast<double>(depth.width - 1), std::ceil(umax)));
    v0 = static_cast<int>(std::max(0.0, std::floor(vmin)));
    v1 = static_cast<int>(std::min(static_cast<double>(depth.height - 1), std::ceil(vmax)));
  }
  std::vector<Eigen::Vector3d> sphere;
  const double r2 = radius * radius;
  const auto collect = [&](int stride) {
    sphere.clear();
    for (int v = v0; v <= v1; v += stride) {
      for (int u = u0; u <= u1; u += stride) {
        const double z = depth.depth[static_cast<std::size_t>(v) * depth.width + u];
        if (!(z > 0.0) || !std::isfinite(z)) continue;
        const Eigen::Vector3d p((u - camera.cx) * z / camera.fx, (v - camera.cy) * z / camera.fy,
                                z);
        if ((p - centre).squaredNorm() <= r2) sphere.push_back(p);
      }
    }
  };
  collect(1);
  out.sphere_points = sphere.size();
  if (const int stride = stride_for(sphere.size(), config.max_points); stride > 1) collect(stride);
  // The support plane, removed.
  Eigen::Vector3d n;
  double d = 0.0;
  std::vector<Eigen::Vector3d> rest;
  if (support_plane(sphere, centre, config, &n, &d)) {
    out.plane_removed = true;
    out.up_cam = n;
    out.plane_offset = d;
    for (const Eigen::Vector3d& p : sphere) {
      if (n.dot(p) + d >= config.plane_threshold)
        rest.push_back(p);  // below the table is not the object
    }
  } else {
    rest = std::move(sphere);
  }
  if (rest.empty()) return out;
  // Connected components on a grid of cluster_gap cells: points in touching occupied cells join
  // (a gap wider than about two cells separates).
  const double gap = config.cluster_gap;
  std::unordered_map<Cell, std::size_t, CellHash> grid;  // cell -> its first point
  Components components(rest.size());
  for (std::size_t i = 0; i < rest.size(); ++i) {
    const auto [it, fresh] = grid.emplace(cell_of(rest[i], gap), i);
    if (!fresh) components.join(i, it->second);
  }
  for (const auto& [cell, first] : grid) {
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find({cell.x + dx, cell.y + dy, cell.z + dz});
          if (it != grid.end()) components.join(first, it->second);
        }
      }
    }
  }
  // Overlap with the placed model: points in a cell next to a model point's cell.
  std::unordered_map<Cell, bool, CellHash> model_cells;
  for (const Eigen::Vector3d& m : placed_model) model_cells[cell_of(m, gap)] = true;
  std::unordered_map<std::size_t, std::size_t> overlap, size;
  std::unordered_map<std::size_t, Eigen::Vector3d> sum;
  for (std::size_t i = 0; i < rest.size(); ++i) {
    const std::size_t root = components.find(i);
    ++size[root];
    sum[root] = sum.count(root) ? Eigen::Vector3d(sum[root] + rest[i]) : rest[i];
    const Cell c = cell_of(rest[i], gap);
    bool touches = false;
    for (int dx = -1; dx <= 1 && !touches; ++dx) {
      for (int dy = -1; dy <= 1 && !touches; ++dy) {
        for (int dz = -1; dz <= 1 && !touches; ++dz)
          touches = model_cells.count({c.x + dx, c.y + dy, c.z + dz}) > 0;
      }
    }
    overlap[root] += touches;
  }
  out.components = size.size();
  std::size_t chosen = size.begin()->first;
  std::size_t best_overlap = 0;
  double best_distance = std::numeric_limits<double>::infinity();
  for (const auto& [root, count] : size) {
    const std::size_t o = overlap[root];
    const double distance = (sum[root] / static_cast<double>(count) - centre).norm();
    if (o > best_overlap || (best_overlap == 0 && o == 0 && distance < best_distance)) {
      chosen = root;
      best_overlap = std::max(best_overlap, o);
      best_distance = distance;
    }
  }
  out.overlapped = best_overlap > 0;
  for (std::size_t i = 0; i < rest.size(); ++i) {
    if (components.find(i) == chosen) out.cloud.points.push_back(rest[i]);
  }
  return out;
}

}  // namespace posetriage::core::pipeline
