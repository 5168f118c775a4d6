#include "core/geometry/morton.hpp"

#include <algorithm>
#include <utility>

namespace posetriage::core::geometry {

std::vector<std::uint32_t> morton_order(const std::vector<std::uint32_t>& codes) {
  const std::size_t n = codes.size();
  std::vector<std::uint32_t> order(n), next(n), start(1024);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
  for (int shift = 0; shift < 30; shift += 10) {
    std::fill(start.begin(), start.end(), 0u);
    for (std::size_t i = 0; i < n; ++i) ++start[(codes[i] >> shift) & 0x3ff];
    // All codes share these bits (the high bits of a small extent): the pass keeps the order.
    if (std::find(start.begin(), start.end(), static_cast<std::uint32_t>(n)) != start.end())
      continue;
    std::uint32_t total = 0;
    for (std::uint32_t& s : start) total += std::exchange(s, total);
    for (const std::uint32_t i : order) next[start[(codes[i] >> shift) & 0x3ff]++] = i;
    order.swap(next);
  }
  return order;
}

}  // namespace posetriage::core::geometry
