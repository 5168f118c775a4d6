#include "core/io/model_io.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "core/error.hpp"
#include "core/io/cloud_io.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::core::io {
namespace {

using testing::TempDir;
using testing::write_text;

TEST(ModelIo, MeshIsSampledToTheRequestedCount) {
  TempDir dir;
  write_text(dir.file("tri.obj"), "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n");
  const geometry::PointCloud a = load_model_points(dir.file("tri.obj"), 333, 5);
  EXPECT_EQ(a.size(), 333u);
  EXPECT_EQ(load_model_points(dir.file("tri.obj"), 333, 5).points, a.points);
  EXPECT_FALSE(is_point_cloud_file(dir.file("tri.obj")));
}

TEST(ModelIo, CloudIsUsedAsIsWithoutNonFinitePoints) {
  TempDir dir;
  geometry::PointCloud cloud;
  cloud.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, std::numeric_limits<double>::infinity()}};
  write_point_cloud(dir.file("model.pcd"), cloud);
  write_point_cloud(dir.file("model.ply"), cloud);
  for (const char* name : {"model.pcd", "model.ply"}) {
    EXPECT_TRUE(is_point_cloud_file(dir.file(name)));
    EXPECT_EQ(load_model_points(dir.file(name), 2048, 1).size(), 3u) << name;
  }
}

TEST(ModelIo, TooFewPointsIsAnError) {
  TempDir dir;
  geometry::PointCloud cloud;
  cloud.points = {{0, 0, 0}, {1, 0, 0}};
  write_point_cloud(dir.file("two.ply"), cloud);
  try {
    load_model_points(dir.file("two.ply"), 2048, 1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("two.ply"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("at least 3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_model_points(dir.file("absent.obj"), 2048, 1), InputError);
}

}  // namespace
}  // namespace posetriage::core::io
