#pragma once

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

namespace posetriage::experiments::io {

/// A pose as a 4 x 4 nested JSON list, row-major (T[row][column]).
inline nlohmann::json matrix_json(const Eigen::Isometry3d& T) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({T(r, 0), T(r, 1), T(r, 2), T(r, 3)});
  return rows;
}

}  // namespace posetriage::experiments::io
