#include "core/io/cloud_io.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "core/error.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::core::io {
namespace {

using testing::TempDir;
using testing::write_text;

geometry::PointCloud example_cloud() {
  geometry::PointCloud cloud;
  for (int i = 0; i < 200; ++i) cloud.points.emplace_back(0.001 * i, -0.5 + 0.003 * i, 0.75);
  cloud.points[17] = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  return cloud;
}

class CloudRoundTrip : public ::testing::TestWithParam<std::pair<const char*, bool>> {};

TEST_P(CloudRoundTrip, PointsSurviveWithFloatPrecision) {
  TempDir dir;
  const std::string path = dir.file(std::string("cloud.") + GetParam().first);
  const geometry::PointCloud cloud = example_cloud();
  write_point_cloud(path, cloud, GetParam().second);
  EXPECT_FALSE(std::filesystem::exists(path + ".partial"));
  const geometry::PointCloud back = read_point_cloud(path);
  ASSERT_EQ(back.size(), cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (i == 17) {
      EXPECT_TRUE(std::isnan(back.points[i].x()));
      continue;
    }
    EXPECT_LT((back.points[i] - cloud.points[i]).norm(), 1e-6) << i;
  }
  if (lowercase_extension(path) == ".ply") {
    EXPECT_FALSE(ply_has_faces(path));
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, CloudRoundTrip,
                         ::testing::Values(std::make_pair("ply", false),
                                           std::make_pair("ply", true),
                                           std::make_pair("pcd", false),
                                           std::make_pair("pcd", true),
                                           std::make_pair("PLY", false)));

TEST(CloudIo, EmptyCloudRoundTrips) {
  TempDir dir;
  for (const char* name : {"empty.ply", "empty.pcd"}) {
    write_point_cloud(dir.file(name), geometry::PointCloud{});
    EXPECT_TRUE(read_point_cloud(dir.file(name)).empty()) << name;
  }
}

TEST(CloudIo, MissingFileNamesThePath) {
  try {
    read_point_cloud("/nonexistent/scene.ply");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "/nonexistent/scene.ply");
    EXPECT_NE(std::string(e.what()).find("no such"), std::string::npos);
  }
}

TEST(CloudIo, UnsupportedExtension) {
  TempDir dir;
  EXPECT_THROW(read_point_cloud(dir.file("scene.xyz")), InputError);
  EXPECT_THROW(write_point_cloud(dir.file("scene.txt"), example_cloud()), InputError);
}

TEST(CloudIo, MalformedFilesAreErrors) {
  TempDir dir;
  write_text(dir.file("bad.ply"),
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n");
  write_text(dir.file("bad.pcd"), "this is no pcd\n");
  write_text(dir.file("empty.pcd"), "");
  // Whole files cut short, ASCII and binary.
  for (const char* name : {"cut_ascii.ply", "cut_binary.ply", "cut_ascii.pcd", "cut_binary.pcd"}) {
    geometry::PointCloud cloud;
    for (int i = 0; i < 1000; ++i) cloud.points.emplace_back(i, 0.5, -i);
    write_point_cloud(dir.file(name), cloud, std::string(name).find("ascii") != std::string::npos);
    std::filesystem::resize_file(dir.file(name), 300);
  }
  for (const char* name : {"bad.ply", "bad.pcd", "empty.pcd", "cut_ascii.ply", "cut_binary.ply",
                           "cut_ascii.pcd", "cut_binary.pcd"}) {
    try {
      read_point_cloud(dir.file(name));
      FAIL() << name;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
}

TEST(CloudIo, FailedWriteLeavesNothingBehind) {
  TempDir dir;
  // The target is a directory: the file is written beside it, then the rename fails.
  const std::string path = dir.file("occupied.ply");
  std::filesystem::create_directory(path);
  EXPECT_THROW(write_point_cloud(path, example_cloud()), InputError);
  EXPECT_TRUE(std::filesystem::is_directory(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".partial"));
  // A missing folder fails before anything is written.
  EXPECT_THROW(write_point_cloud(dir.file("missing_dir/cloud.ply"), example_cloud()), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir.file("missing_dir")));
}

TEST(CloudIo, PlyWithoutCoordinatesIsAnError) {
  TempDir dir;
  write_text(dir.file("uvw.ply"),
             "ply\nformat ascii 1.0\nelement vertex 2\nproperty float u\nproperty float v\n"
             "property float w\nend_header\n1 2 3\n4 5 6\n");
  try {
    read_point_cloud(dir.file("uvw.ply"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no x, y, z"), std::string::npos) << e.what();
  }
}

TEST(CloudIo, HeaderDeclaringMorePointsThanTheFileHoldsIsAnError) {
  TempDir dir;
  write_text(dir.file("huge.pcd"),
             "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 4000000000\n"
             "HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4000000000\nDATA binary\n");
  EXPECT_THROW(read_point_cloud(dir.file("huge.pcd")), InputError);
}

TEST(CloudIo, PlyHeaderWithFacesIsAMesh) {
  TempDir dir;
  write_text(dir.file("mesh.ply"),
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
             "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
             "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  write_text(dir.file("zero_faces.ply"),
             "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
             "property float z\nelement face 0\nproperty list uchar int vertex_indices\n"
             "end_header\n0 0 0\n");
  EXPECT_TRUE(ply_has_faces(dir.file("mesh.ply")));
  EXPECT_FALSE(ply_has_faces(dir.file("zero_faces.ply")));
  EXPECT_FALSE(ply_has_faces(dir.file("absent.ply")));
}

}  // namespace
}  // namespace posetriage::core::io
