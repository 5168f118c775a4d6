#include "core/registration/icp.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstdint>

#include "core/geometry/kdtree.hpp"
#include "core/geometry/pose.hpp"

namespace posetriage::core {

std::string_view to_string(CorrespondenceDirection direction) {
  switch (direction) {
    case CorrespondenceDirection::scene_to_model:
      return "scene_to_model";
    case CorrespondenceDirection::model_to_scene:
      return "model_to_scene";
  }
  return "unknown";
}

std::string_view to_string(IcpStatus status) {
  switch (status) {
    case IcpStatus::converged:
      return "converged";
    case IcpStatus::max_iterations:
      return "max_iterations";
    case IcpStatus::too_few_points:
      return "too_few_points";
    case IcpStatus::too_few_correspondences:
      return "too_few_correspondences";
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

// Pairs each scene point with its nearest model point at the estimate T_scene_model.
PairSums pair_scene_to_model(const ModelIndex& model, const IcpScene& scene,
                             const Eigen::Isometry3d& T_scene_model, double max_sq) {
  // T_model_scene with a zero last row: it maps (x, y, z, 1) to (x', y', z', 0).
  Eigen::Matrix4f M = T_scene_model.inverse().matrix().cast<float>();
  M.row(3).setZero();
  const std::vector<Eigen::Vector3d>& points = scene.points();
  const IcpScene::PackedPoints& packed = scene.packed();
  PairSums sums;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const ModelIndex::Match match = model.nearest(Eigen::Vector4f(M * packed[i]));
    if (match.squared_distance <= max_sq) sums.add(match.point, points[i], match.squared_distance);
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

}  // namespace

IcpResult icp(const ModelIndex& model, const PointCloud& scene,
              const Eigen::Isometry3d& T_scene_model_init, const IcpConfig& config) {
  const auto start = std::chrono::steady_clock::now();
  const IcpScene prepared(scene, config.voxel_size,
                          config.direction == CorrespondenceDirection::model_to_scene);
  IcpResult result = icp(model, prepared, T_scene_model_init, config);
  result.time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

IcpResult icp(const ModelIndex& model, const IcpScene& scene,
              const Eigen::Isometry3d& T_scene_model_init, const IcpConfig& config) {
  assert(config.max_iterations >= 0 && config.max_correspondence_distance > 0.0);
  assert((config.direction == CorrespondenceDirection::scene_to_model || scene.tree() != nullptr) &&
         "model_to_scene needs an IcpScene built with its kd-tree");
  const auto start = std::chrono::steady_clock::now();
  IcpResult result;
  result.T_scene_model = T_scene_model_init;
  result.dropped_points = scene.dropped_points();
  result.scene_points = scene.points().size();
  const auto finish = [&](IcpStatus status) {
    result.status = status;
    result.converged = status == IcpStatus::converged;
    result.time_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return result;
  };
  if (scene.points().size() < 3 || model.points().size() < 3)
    return finish(IcpStatus::too_few_points);

  const double max_sq = config.max_correspondence_distance * config.max_correspondence_distance;
  const std::size_t min_pairs = std::max<std::size_t>(3, config.min_correspondences);
  const auto pair = [&](const Eigen::Isometry3d& T) {
    return config.direction == CorrespondenceDirection::scene_to_model
               ? pair_scene_to_model(model, scene, T, max_sq)
               : pair_model_to_scene(model, *scene.tree(), T, max_sq);
  };

  // Alternate pairing and the closed-form fit until a step falls below the tolerances.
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
    const bool steady_fit =
        sums.count >= min_pairs &&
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
