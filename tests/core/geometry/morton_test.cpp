#include "core/geometry/morton.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

namespace posetriage::core::geometry {
namespace {

TEST(Morton, CodesInterleaveTheAxesBits) {
  EXPECT_EQ(morton_code(0, 0, 0), 0u);
  EXPECT_EQ(morton_code(1, 0, 0), 1u);
  EXPECT_EQ(morton_code(0, 1, 0), 2u);
  EXPECT_EQ(morton_code(0, 0, 1), 4u);
  EXPECT_EQ(morton_code(2, 0, 0), 8u);
  EXPECT_EQ(morton_code(1023, 1023, 1023), (1u << 30) - 1);
  // Only the 10 low bits of each axis count.
  EXPECT_EQ(morton_code(1024 + 5, 2048 + 6, 7), morton_code(5, 6, 7));
  for (std::uint32_t v = 0; v < 1024; ++v) {
    std::uint32_t expected = 0;
    for (int bit = 0; bit < 10; ++bit) expected |= ((v >> bit) & 1u) << (3 * bit);
    ASSERT_EQ(spread_bits(v), expected) << v;
  }
}

TEST(Morton, OrderIsTheStableSortOfTheCodes) {
  std::mt19937 rng(3);
  for (const std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{17}, std::size_t{5000}}) {
    std::vector<std::uint32_t> codes(n);
    // Few distinct codes spread over all three digits, so equal codes are common.
    for (auto& c : codes) c = (rng() % 40) * 26843u % (1u << 30);
    std::vector<std::uint32_t> expected(n);
    std::iota(expected.begin(), expected.end(), 0u);
    std::stable_sort(expected.begin(), expected.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return codes[a] < codes[b]; });
    EXPECT_EQ(morton_order(codes), expected) << n;
  }
}

}  // namespace
}  // namespace posetriage::core::geometry
