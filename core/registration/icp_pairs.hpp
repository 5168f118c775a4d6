#pragma once

// ICP's correspondence pass and its closed-form fit. The pass is the hot loop of every
// registration: each scene point, placed in the model's local frame, looks up its grid cell and
// takes the nearest of the cell's four candidates (ModelIndex); the pairs within reach are
// summed. It runs in single precision, vectorised over points and over the four candidates
// (SSE2), with a scalar path that performs the same float operations in the same order.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>

#include "core/registration/icp_scene.hpp"
#include "core/registration/model_index.hpp"

namespace posetriage::core::registration {

/// Sums over correspondence pairs, m a model point relative to the model's local centre
/// (ModelIndex::LocalGrid::centre, model frame) and s a scene point relative to the scene's
/// (IcpScene::centre, scene frame): enough for the closed-form rigid fit and the pair RMSE.
struct PairSums {
  std::size_t count = 0;
  Eigen::Vector3d sum_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_s = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum_m_sT = Eigen::Matrix3d::Zero();
  double sum_squared_distance = 0.0;  ///< m^2

  void add(const Eigen::Vector3d& m, const Eigen::Vector3d& s, double squared_distance) {
    ++count;
    sum_m += m;
    sum_s += s;
    sum_m_sT.noalias() += m * s.transpose();
    sum_squared_distance += squared_distance;
  }

  /// m, RMS distance of the pairs; 0 without pairs.
  double rmse() const;

  /// Besl-McKay / Umeyama closed form: the T_scene_model that maps the pairs' model points onto
  /// their scene points best in the least-squares sense. Needs count >= 1.
  Eigen::Isometry3d fit(const Eigen::Vector3d& model_centre,
                        const Eigen::Vector3d& scene_centre) const;
};

/// Which implementation of the correspondence pass runs.
enum class PairPath {
  simd,    ///< SSE2 (the scalar path where SSE2 is not available)
  scalar,  ///< plain C++, the same arithmetic as simd
};

/// Pairs each scene point, placed in the model frame by T_scene_model, with its nearest
/// candidate model point; pairs with a squared distance above max_sq (m^2) are left out.
PairSums pair_scene_to_model(const ModelIndex::LocalGrid& grid, const IcpScene& scene,
                             const Eigen::Isometry3d& T_scene_model, double max_sq,
                             PairPath path = PairPath::simd);

}  // namespace posetriage::core::registration
