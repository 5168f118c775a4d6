#pragma once

// The summary figures of reports: one definition for every command.

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

namespace posetriage::experiments::io {

inline double mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

/// The nearest-rank quantile: the smallest value with at least a share q of `v` at or below it
/// (q = 0.5 the median's lower value, 0.95 the p95); 0 for no values.
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, rank == 0 ? 0 : rank - 1)];
}

}  // namespace posetriage::experiments::io
