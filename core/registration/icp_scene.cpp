#include "core/registration/icp_scene.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <utility>

#include "core/geometry/morton.hpp"
#include "core/geometry/sampling.hpp"

namespace posetriage::core::registration {

namespace {

// Edge of the Z-order voxels, m: about the size of a few model-index cells.
constexpr double kOrderCell = 0.01;

// Reorders points along a Z-order curve of kOrderCell voxels (ties in input order): a stable
// radix sort of the 30-bit codes, three passes of 10 bits.
std::vector<Eigen::Vector3d> sorted_spatially(const std::vector<Eigen::Vector3d>& points) {
  if (points.empty()) return {};
  const Eigen::Vector3d lo = geometry::bounds(points).min();
  const std::size_t n = points.size();
  std::vector<std::uint32_t> code(n);
  for (std::size_t i = 0; i < n; ++i) {
    // Only the low 10 bits enter the code; clamping keeps the cast defined for huge scenes.
    const Eigen::Vector3d v = ((points[i] - lo) / kOrderCell).array().min(1e9);
    code[i] =
        geometry::morton_code(static_cast<std::uint32_t>(v.x()), static_cast<std::uint32_t>(v.y()),
                              static_cast<std::uint32_t>(v.z()));
  }
  const std::vector<std::uint32_t> order = geometry::morton_order(code);
  std::vector<Eigen::Vector3d> sorted;
  sorted.reserve(n);
  for (const std::uint32_t i : order) sorted.push_back(points[i]);
  return sorted;
}

}  // namespace

IcpScene::IcpScene(const geometry::PointCloud& scene, double voxel_size, bool with_tree) {
  const auto start = std::chrono::steady_clock::now();
  geometry::PointCloud finite;
  finite.points.reserve(scene.size());
  for (const auto& p : scene.points) {
    if (p.allFinite()) finite.points.push_back(p);
  }
  dropped_points_ = scene.size() - finite.size();
  points_ = sorted_spatially(geometry::voxel_downsample(finite, voxel_size).points);
  packed_.reserve(points_.size());
  for (const auto& p : points_) packed_.emplace_back(p.x(), p.y(), p.z(), 1.0);
  if (!points_.empty()) {
    // The local frame's origin: the per-axis median, which far outliers cannot drag away. Local
    // coordinates are clamped to +-1e15 m (beyond any reach), so that no float overflows.
    std::vector<double> axis(points_.size());
    const std::size_t padded = (points_.size() + 3) / 4 * 4;
    for (int a = 0; a < 3; ++a) {
      for (std::size_t i = 0; i < points_.size(); ++i) axis[i] = points_[i][a];
      std::nth_element(axis.begin(), axis.begin() + axis.size() / 2, axis.end());
      centre_[a] = axis[axis.size() / 2];
    }
    for (int a = 0; a < 3; ++a) {
      local_[a].resize(padded);
      for (std::size_t i = 0; i < padded; ++i) {
        const double v = points_[std::min(i, points_.size() - 1)][a] - centre_[a];
        local_[a][i] = static_cast<float>(std::clamp(v, -1e15, 1e15));
      }
    }
  }
  if (with_tree) tree_ = std::make_unique<geometry::KdTree>(points_);
  prepare_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

IcpScene::~IcpScene() = default;
IcpScene::IcpScene(IcpScene&&) noexcept = default;
IcpScene& IcpScene::operator=(IcpScene&&) noexcept = default;

}  // namespace posetriage::core::registration
