#include "core/registration/icp.hpp"

#include <Eigen/SVD>
#include <Eigen/StdVector>
#include <algorithm>
#include <cassert>
#include <cstdint>
#include <chrono>
#include <cmath>
#include <optional>

#include "core/geometry/kdtree.hpp"
#include "core/geometry/pose.hpp"
#include "core/geometry/sampling.hpp"

namespace posetriage::core {

std::string_view to_string(CorrespondenceDirection direction) {
  switch (direction) {
    case CorrespondenceDirection::scene_to_model: return "scene_to_model";
    case CorrespondenceDirection::model_to_scene: return "model_to_scene";
  }
  return "unknown";
}

std::string_view to_string(IcpStatus status) {
  switch (status) {
    case IcpStatus::converged: return "converged";
    case IcpStatus::max_iterations: return "max_iterations";
    case IcpStatus::too_few_points: return "too_few_points";
    case IcpStatus::too_few_correspondences: return "too_few_correspondences";
  }
  return "unknown";
}

namespace {

// Running sums over correspondence pairs (m in the model frame, s in the scene frame), enough
// for the closed-form rigid fit and the pair RMSE.
struct PairSums {
  std::size_t count = 0;
  Eigen::Vector3d sum_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_s = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum_m_sT = Eigen::Matrix3d::Zero();
  double sum_squared_distance = 0.0;

  void add(const Eigen::Vector3d& m, const Eigen::Vector3d& s, double squared_distance) {
    ++count;
    sum_m += m;
    sum_s += s;
    sum_m_sT.noalias() += m * s.transpose();
    sum_squared_distance += squared_distance;
  }

  double rmse() const { return count ? std::sqrt(sum_squared_distance / count) : 0.0; }

  // Besl-McKay / Umeyama closed form: the rotation from the SVD of the centred cross-covariance
  // H = sum (m - m_bar)(s - s_bar)^T = U S V^T is R = V diag(1, 1, det(V U^T)) U^T, and
  // t = s_bar - R m_bar; the result maps model points onto scene points (T_scene_model).
  Eigen::Isometry3d fit() const {
    const double n = static_cast<double>(count);
    const Eigen::Vector3d m_bar = sum_m / n;
    const Eigen::Vector3d s_bar = sum_s / n;
    const Eigen::Matrix3d H = sum_m_sT - n * m_bar * s_bar.transpose();
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
    D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = svd.matrixV() * D * svd.matrixU().transpose();
    T.translation() = s_bar - T.linear() * m_bar;
    return T;
  }
};

// Scene points packed as single-precision x, y, z, 1 for the nearest-point queries.
using PackedPoints = std::vector<Eigen::Vector4f, Eigen::aligned_allocator<Eigen::Vector4f>>;

PackedPoints pack(const std::vector<Eigen::Vector3d>& points) {
  PackedPoints packed;
  packed.reserve(points.size());
  for (const auto& p : points) packed.emplace_back(p.x(), p.y(), p.z(), 1.0);
  return packed;
}

// Pairs each scene point with its nearest model point at the estimate T_scene_model.
PairSums pair_scene_to_model(const ModelIndex& model, const std::vector<Eigen::Vector3d>& scene,
                             const PackedPoints& packed, const Eigen::Isometry3d& T_scene_model,
                             double max_sq) {
  // T_model_scene with a zero last row: it maps (x, y, z, 1) to (x', y', z', 0).
  Eigen::Matrix4f M = T_scene_model.inverse().matrix().cast<float>();
  M.row(3).setZero();
  PairSums sums;
  for (std::size_t i = 0; i < scene.size(); ++i) {
    const ModelIndex::Match match = model.nearest(Eigen::Vector4f(M * packed[i]));
    if (match.squared_distance <= max_sq) sums.add(match.point, scene[i], match.squared_distance);
  }
  return sums;
}

// Pairs each model point, placed by T_scene_model, with its nearest scene point.
PairSums pair_model_to_scene(const ModelIndex& model, const KdTree& scene_tree,
                             const Eigen::Isometry3d& T_scene_model, double max_sq) {
  const std::vector<Eigen::Vector3d>& scene = scene_tree.points();
  PairSums sums;
  for (const Eigen::Vector3d& m : model.points()) {
    const KdTree::Neighbor n = scene_tree.nearest(T_scene_model * m);
    if (n.squared_distance <= max_sq) sums.add(m, scene[n.index], n.squared_distance);
  }
  return sums;
}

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

// Reorders points along a Z-order curve of `cell` (m) voxels, so that consecutive
// nearest-point queries touch neighbouring grid cells and stay in cache.
void sort_spatially(std::vector<Eigen::Vector3d>& points, double cell) {
  if (points.empty()) return;
  const Eigen::Vector3d lo = bounds(points).min();
  std::vector<std::pair<std::uint32_t, std::uint32_t>> keys(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d v = (points[i] - lo) / cell;
    keys[i] = {morton_code(static_cast<std::uint32_t>(v.x()), static_cast<std::uint32_t>(v.y()),
                           static_cast<std::uint32_t>(v.z())),
               static_cast<std::uint32_t>(i)};
  }
  std::sort(keys.begin(), keys.end());
  std::vector<Eigen::Vector3d> sorted;
  sorted.reserve(points.size());
  for (const auto& key : keys) sorted.push_back(points[key.second]);
  points = std::move(sorted);
}

}  // namespace

IcpResult icp(const ModelIndex& model, const PointCloud& scene,
              const Eigen::Isometry3d& T_scene_model_init, const IcpConfig& config) {
  assert(config.max_iterations >= 0 && config.max_correspondence_distance > 0.0);
  const auto start = std::chrono::steady_clock::now();
  IcpResult result;
  result.T_scene_model = T_scene_model_init;
  const auto finish = [&](IcpStatus status) {
    result.status = status;
    result.converged = status == IcpStatus::converged;
    result.time_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return result;
  };

  // Finite scene points only, then downsampled to the configured voxel size.
  PointCloud finite;
  finite.points.reserve(scene.size());
  for (const auto& p : scene.points) {
    if (p.allFinite()) finite.points.push_back(p);
  }
  result.dropped_points = scene.size() - finite.size();
  PointCloud sampled = voxel_downsample(finite, config.voxel_size);
  sort_spatially(sampled.points, 0.01);
  result.scene_points = sampled.size();
  if (sampled.size() < 3 || model.points().size() < 3) return finish(IcpStatus::too_few_points);

  const double max_sq = config.max_correspondence_distance * config.max_correspondence_distance;
  const std::size_t min_pairs = std::max<std::size_t>(3, config.min_correspondences);
  const bool scene_to_model = config.direction == CorrespondenceDirection::scene_to_model;
  std::optional<KdTree> scene_tree;
  PackedPoints packed;
  if (scene_to_model) {
    packed = pack(sampled.points);
  } else {
    scene_tree.emplace(sampled.points);
  }
  const auto pair = [&](const Eigen::Isometry3d& T) {
    return scene_to_model ? pair_scene_to_model(model, sampled.points, packed, T, max_sq)
                          : pair_model_to_scene(model, *scene_tree, T, max_sq);
  };

  // Alternate pairing and the closed-form fit until a step falls below both tolerances.
  IcpStatus status = IcpStatus::max_iterations;
  PairSums sums = pair(result.T_scene_model);
  while (result.iterations < config.max_iterations) {
    if (sums.count < min_pairs) {
      status = IcpStatus::too_few_correspondences;
      break;
    }
    const Eigen::Isometry3d T_next = sums.fit();
    const PoseDelta step = pose_delta(result.T_scene_model, T_next);
    const double rmse_before = sums.rmse();
    result.T_scene_model = T_next;
    ++result.iterations;
    sums = pair(result.T_scene_model);
    const bool small_step =
        step.translation < config.translation_tolerance && step.angle < config.rotation_tolerance;
    const bool steady_fit = sums.count >= min_pairs &&
                            std::abs(sums.rmse() - rmse_before) < config.relative_rmse_tolerance * rmse_before;
    if (small_step || steady_fit) {
      status = IcpStatus::converged;
      break;
    }
  }
  // The pairs at the final estimate give its inlier count and RMSE.
  result.inliers = sums.count;
  result.rmse = sums.rmse();
  if (status != IcpStatus::too_few_correspondences && sums.count < min_pairs) {
    status = IcpStatus::too_few_correspondences;
  }
  return finish(status);
}

}  // namespace posetriage::core
