#include "core/io/pcd_format.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "core/error.hpp"

namespace posetriage::core::io {
namespace {

const std::string kHeader =
    "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 1\nTYPE F F F U\nCOUNT 1 1 1 1\n"
    "WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\n";
const float kXyz[3][3] = {{0.5f, -1.0f, 2.0f}, {0.0f, 0.25f, 1.5f}, {-3.0f, 4.0f, 0.125f}};

std::string error_of(const std::string& bytes) {
  try {
    parse_pcd(bytes, "bad.pcd");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

void expect_points(const std::vector<Eigen::Vector3d>& p) {
  ASSERT_EQ(p.size(), 3u);
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(p[i], Eigen::Vector3d(kXyz[i][0], kXyz[i][1], kXyz[i][2])) << i;
}

// Field-major bytes (binary_compressed's layout) of the three points.
std::string field_major() {
  std::string raw;
  for (int a = 0; a < 3; ++a) {
    for (int i = 0; i < 3; ++i) raw.append(reinterpret_cast<const char*>(&kXyz[i][a]), 4);
  }
  raw += std::string("\x07\x08\x09", 3);  // intensity
  return raw;
}

// LZF of `raw` as literal runs only (valid LZF, no back references).
std::string lzf_literals(const std::string& raw) {
  std::string out;
  for (std::size_t k = 0; k < raw.size(); k += 32) {
    const std::size_t n = std::min<std::size_t>(32, raw.size() - k);
    out += static_cast<char>(n - 1);
    out += raw.substr(k, n);
  }
  return out;
}

std::string compressed(const std::string& lzf, std::uint32_t uncompressed) {
  std::string s = kHeader + "DATA binary_compressed\n";
  const std::uint32_t c = static_cast<std::uint32_t>(lzf.size());
  s.append(reinterpret_cast<const char*>(&c), 4);
  s.append(reinterpret_cast<const char*>(&uncompressed), 4);
  return s + lzf;
}

TEST(PcdFormat, AsciiBinaryAndCompressedReadTheSamePoints) {
  expect_points(
      parse_pcd(kHeader + "DATA ascii\n0.5 -1 2 7\n0 0.25 1.5 8\n-3 4 0.125 9\n", "a.pcd"));
  std::string binary = kHeader + "DATA binary\n";
  for (int i = 0; i < 3; ++i) {
    binary.append(reinterpret_cast<const char*>(kXyz[i]), 12);
    binary += static_cast<char>(7 + i);
  }
  expect_points(parse_pcd(binary, "b.pcd"));
  const std::string raw = field_major();
  expect_points(
      parse_pcd(compressed(lzf_literals(raw), static_cast<std::uint32_t>(raw.size())), "c.pcd"));
  // NaN points are kept (the caller drops them).
  EXPECT_TRUE(std::isnan(
      parse_pcd(kHeader + "DATA ascii\nnan nan nan 0\n0 0 1 0\n1 1 1 0\n", "n.pcd")[0].x()));
}

TEST(PcdFormat, LzfBackReferencesDecode) {
  // One literal zero, a back reference copying it 9 times, two more literal zeros: the twelve
  // bytes of one point at the origin.
  const std::string header =
      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nDATA binary_compressed\n";
  const std::string lzf = std::string("\x00\x00\xe0\x00\x00", 5);  // 1 + (7 + 0 + 2) bytes
  std::string s = header;
  const std::uint32_t c = static_cast<std::uint32_t>(lzf.size() + 3), u = 12;
  s.append(reinterpret_cast<const char*>(&c), 4);
  s.append(reinterpret_cast<const char*>(&u), 4);
  s += lzf + std::string("\x01\x00\x00", 3);  // two more literal zeros
  const std::vector<Eigen::Vector3d> p = parse_pcd(s, "z.pcd");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0], Eigen::Vector3d::Zero());
}

TEST(PcdFormat, MalformedFilesAreErrorsNotCrashes) {
  const std::string raw = field_major();
  const std::pair<std::string, std::string> cases[] = {
      {"", "no DATA line"},
      {kHeader, "no DATA line"},
      {kHeader + "DATA zip\n", "must be ascii, binary or binary_compressed"},
      {"FIELDS u v w\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nDATA ascii\n1 2 3\n",
       "no 'x' field"},
      {"FIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nDATA ascii\n1 2 3\n",
       "one value per field"},
      {"FIELDS x y z\nSIZE 4 4 3\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nDATA ascii\n1 2 3\n", "of size 3"},
      {"FIELDS x y z\nWIDTH 4000000000\nHEIGHT 1\nDATA binary\n", "whole number in"},
      {"FIELDS x y z\nWIDTH 2\nHEIGHT 2\nPOINTS 3\nDATA ascii\n", "not WIDTH x HEIGHT"},
      {"FIELDS x y z\nWIDTH 100000000\nHEIGHT 1\nDATA binary\n" + std::string(1300, '\0'),
       "more than the file"},
      {"FIELDS x y z\nWIDTH 100000000\nHEIGHT 1\nDATA ascii\n0 0 0\n", "more points than the file"},
      {kHeader + "DATA ascii\n0.5 -1 2 7\n0 0.25 1.5\n-3 4 0.125 9\n", "point 1 has 3 values"},
      {kHeader + "DATA ascii\n0.5 -1 2 7\n", "ends after 1 of 3 points"},
      {kHeader + "DATA ascii\n0.5 -1 two 7\n0 0 0 0\n0 0 0 0\n", "'two' is not a number"},
      {compressed(lzf_literals(raw), 38), "POINTS x the point size"},
      {compressed(lzf_literals(raw).substr(0, 20), 39), "does not decompress"},
      {compressed(std::string("\x00\x00\xe0\x00\x05", 5), 39),
       "does not decompress"},  // reference before the start
      {compressed("", 4000000000u), "POINTS x the point size"},
      {kHeader + "DATA binary_compressed\n\x05", "cut short"},
  };
  for (const auto& [bytes, expected] : cases) {
    const std::string message = error_of(bytes);
    EXPECT_NE(message.find("bad.pcd"), std::string::npos)
        << bytes.substr(0, 80) << " -> " << message;
    EXPECT_NE(message.find(expected), std::string::npos)
        << bytes.substr(0, 80) << " -> " << message;
  }
}

}  // namespace
}  // namespace posetriage::core::io
