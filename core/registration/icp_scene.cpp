#include "core/registration/icp_scene.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <utility>

#include "core/geometry/sampling.hpp"

namespace posetriage::core {

namespace {

// Edge of the Z-order voxels, m: about the size of a few model-index cells.
constexpr double kOrderCell = 0.01;

// Interleaves the low 10 bits of x, y and z (a Morton / Z-order code).
std::uint32_t morton_code(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  const auto spread = [](std::uint32_t v) {
    v &= 0x3ff;
    v = (v | (v << 16)) & 0x030000ff;
    v = (v | (v << 8)) & 0x0300f00f;
    v = (v | (v << 4)) & 0x030c30c3;
    v = (v | (v << 2)) & 0x09249249;
    return v;
  };
  return spread(x) | (spread(y) << 1) | (spread(z) << 2);
}

// Reorders points along a Z-order curve of kOrderCell voxels.
std::vector<Eigen::Vector3d> sorted_spatially(const std::vector<Eigen::Vector3d>& points) {
  if (points.empty()) return {};
  const Eigen::Vector3d lo = bounds(points).min();
  std::vector<std::pair<std::uint32_t, std::uint32_t>> keys(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    // Only the low 10 bits enter the code; clamping keeps the cast defined for huge scenes.
    const Eigen::Vector3d v = ((points[i] - lo) / kOrderCell).array().min(1e9);
    keys[i] = {morton_code(static_cast<std::uint32_t>(v.x()), static_cast<std::uint32_t>(v.y()),
                           static_cast<std::uint32_t>(v.z())),
               static_cast<std::uint32_t>(i)};
  }
  std::sort(keys.begin(), keys.end());
  std::vector<Eigen::Vector3d> sorted;
  sorted.reserve(points.size());
  for (const auto& key : keys) sorted.push_back(points[key.second]);
  return sorted;
}

}  // namespace

IcpScene::IcpScene(const PointCloud& scene, double voxel_size, bool with_tree) {
  const auto start = std::chrono::steady_clock::now();
  PointCloud finite;
  finite.points.reserve(scene.size());
  for (const auto& p : scene.points) {
    if (p.allFinite()) finite.points.push_back(p);
  }
  dropped_points_ = scene.size() - finite.size();
  points_ = sorted_spatially(voxel_downsample(finite, voxel_size).points);
  packed_.reserve(points_.size());
  for (const auto& p : points_) packed_.emplace_back(p.x(), p.y(), p.z(), 1.0);
  if (with_tree) tree_ = std::make_unique<KdTree>(points_);
  prepare_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

IcpScene::~IcpScene() = default;
IcpScene::IcpScene(IcpScene&&) noexcept = default;
IcpScene& IcpScene::operator=(IcpScene&&) noexcept = default;

}  // namespace posetriage::core
