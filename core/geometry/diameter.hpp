#pragma once

#include <Eigen/Core>
#include <vector>

namespace posetriage::core::geometry {

/// The diameter of a point set: the largest distance between two of its points (m; 0 for fewer
/// than two points). Exact: the same value as comparing every pair, bit for bit, with most pairs
/// skipped by a bound. The one definition that training data and the live loop share (the
/// residual channel's normalisation, registration::ModelIndex::diameter()).
double point_set_diameter(const std::vector<Eigen::Vector3d>& points);

}  // namespace posetriage::core::geometry
