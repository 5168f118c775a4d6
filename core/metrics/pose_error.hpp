#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace posetriage::core::metrics {

/// ADD (Hinterstoisser et al. 2012): mean distance (m) between each model point placed by the
/// ground truth and by the estimate.
double add_error(const std::vector<Eigen::Vector3d>& model_points,
                 const Eigen::Isometry3d& T_estimate, const Eigen::Isometry3d& T_truth);

/// ADD-S: mean distance (m) from each model point placed by the estimate to the closest model
/// point placed by the ground truth; for objects with symmetries.
double adds_error(const std::vector<Eigen::Vector3d>& model_points,
                  const Eigen::Isometry3d& T_estimate, const Eigen::Isometry3d& T_truth);

/// Geodesic rotation error (rad) between estimate and ground truth.
double rotation_error(const Eigen::Isometry3d& T_estimate, const Eigen::Isometry3d& T_truth);

/// Translation error (m) between estimate and ground truth.
double translation_error(const Eigen::Isometry3d& T_estimate, const Eigen::Isometry3d& T_truth);

/// Area under the accuracy-threshold curve of ADD or ADD-S errors (m), thresholds from 0 to
/// `max_threshold` (YCB-Video uses 0.1 m), normalised to [0, 1]. Computed exactly: the curve
/// is the empirical CDF, so the area is mean(max(0, max_threshold - e)) / max_threshold.
/// An empty set gives 0.
double error_auc(const std::vector<double>& errors, double max_threshold = 0.1);

}  // namespace posetriage::core::metrics
