#include "core/geometry/diameter.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace posetriage::core::geometry {

double point_set_diameter(const std::vector<Eigen::Vector3d>& points) {
  const std::size_t n = points.size();
  if (n < 2) return 0.0;
  // Distances to the centroid c bound every pair: ||p_i - p_j|| <= r_i + r_j.
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : points) c += p;
  c /= static_cast<double>(n);
  std::vector<double> r(n);
  for (std::size_t i = 0; i < n; ++i) r[i] = (points[i] - c).norm();
  // Pairs in order of falling radius, so that the bound only shrinks along a row.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return r[a] > r[b]; });
  // A pair is skipped only when its bound, widened far beyond rounding, is below the best
  // squared distance so far; the pairs compared give the brute-force values exactly.
  const double widen = 1.0 + 1e-9;
  double best = 0.0;
  for (std::size_t a = 0; a + 1 < n; ++a) {
    const std::size_t i = order[a];
    const double first = r[i] + r[order[a + 1]];
    if (first * first * widen < best) break;
    for (std::size_t b = a + 1; b < n; ++b) {
      const std::size_t j = order[b];
      const double bound = r[i] + r[j];
      if (bound * bound * widen < best) break;
      best = std::max(best, (points[i] - points[j]).squaredNorm());
    }
  }
  return std::sqrt(best);
}

}  // namespace posetriage::core::geometry
