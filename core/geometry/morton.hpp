#pragma once

// Z-order (Morton) codes of 10 bits per axis and the stable sort of points by them, shared by
// every structure that lays points out in spatial order (registration::IcpScene, PointBlocks,
// farthest point sampling).

#include <cstdint>
#include <vector>

namespace posetriage::core::geometry {

/// The 10 low bits of v spread to every third bit (bit k to bit 3k).
inline std::uint32_t spread_bits(std::uint32_t v) {
  v &= 0x3ff;
  v = (v | (v << 16)) & 0x030000ff;
  v = (v | (v << 8)) & 0x0300f00f;
  v = (v | (v << 4)) & 0x030c30c3;
  v = (v | (v << 2)) & 0x09249249;
  return v;
}

/// The 30-bit Morton code of cell (x, y, z), 10 low bits of each; `x` in the lowest bit of each
/// triple.
inline std::uint32_t morton_code(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  return spread_bits(x) | (spread_bits(y) << 1) | (spread_bits(z) << 2);
}

/// The permutation that sorts `codes` (30-bit) ascending, equal codes in input order: a radix
/// sort in three passes of 10 bits.
std::vector<std::uint32_t> morton_order(const std::vector<std::uint32_t>& codes);

}  // namespace posetriage::core::geometry
