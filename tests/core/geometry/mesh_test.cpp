#include "core/geometry/mesh.hpp"
#include "core/io/mesh_io.hpp"

#include <gtest/gtest.h>

#include <map>
#include <sstream>

#include "core/error.hpp"
#include "core/geometry/point_cloud.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::core::geometry {
namespace {

using testing::TempDir;
using testing::write_text;

// A unit right triangle pair (a 1 x 2 rectangle, area 2) in three formats.
const char* kObj = "v 0 0 0\nv 1 0 0\nv 1 2 0\nv 0 2 0\nf 1 2 3\nf 1 3 4\n";
const char* kPly =
    "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
    "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
    "0 0 0\n1 0 0\n1 2 0\n0 2 0\n4 0 1 2 3\n";
const char* kStl =
    "solid r\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 2 0\nendloop\n"
    "endfacet\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 2 0\nvertex 0 2 0\nendloop\n"
    "endfacet\nendsolid r\n";

class MeshFormats : public ::testing::TestWithParam<std::pair<const char*, const char*>> {};

TEST_P(MeshFormats, LoadsTrianglesAndArea) {
  TempDir dir;
  const std::string path = dir.file(std::string("rect.") + GetParam().first);
  write_text(path, GetParam().second);
  const TriangleMesh mesh = io::load_mesh(path);
  EXPECT_EQ(mesh.triangles.size(), 2u);  // the PLY quad is triangulated
  EXPECT_NEAR(mesh.area(), 2.0, 1e-9);
  const Eigen::AlignedBox3d box = bounds(mesh.vertices);
  EXPECT_TRUE(box.max().isApprox(Eigen::Vector3d(1, 2, 0)));
}

INSTANTIATE_TEST_SUITE_P(Formats, MeshFormats,
                         ::testing::Values(std::make_pair("obj", kObj), std::make_pair("ply", kPly),
                                           std::make_pair("stl", kStl)));

TEST(Mesh, PrimitivesHaveTheirAreas) {
  const Eigen::Vector3d e(0.06, 0.158, 0.21);
  EXPECT_NEAR(make_box(e).area(), 2 * (e.x() * e.y() + e.x() * e.z() + e.y() * e.z()), 1e-12);
  // A 256-gon cylinder is within 0.01 % of the smooth one.
  const double r = 0.0335, h = 0.102;
  EXPECT_NEAR(make_cylinder(r, h, 256).area(), 2 * M_PI * r * (r + h),
              2e-4 * 2 * M_PI * r * (r + h));
}

TEST(Mesh, PrimitiveNormalsPointOutwards) {
  for (const TriangleMesh& mesh : {make_box({0.1, 0.2, 0.3}), make_cylinder(0.05, 0.1, 16)}) {
    for (const auto& t : mesh.triangles) {
      const Eigen::Vector3d a = mesh.vertices[t[0]], b = mesh.vertices[t[1]],
                            c = mesh.vertices[t[2]];
      const Eigen::Vector3d n = (b - a).cross(c - a);
      EXPECT_GT(n.dot((a + b + c) / 3.0), 0.0);
    }
  }
}

TEST(Mesh, OpenCylinderIsAClosedShellWithAnInside) {
  const double r = 0.033, h = 0.1, wall = 0.004;
  const TriangleMesh can = make_open_cylinder(r, h, wall, 128);
  // Area: outer wall + bottom + rim + inner wall + inner floor.
  const double inner = r - wall;
  const double expected = 2 * M_PI * r * h + M_PI * r * r + M_PI * (r * r - inner * inner) +
                          2 * M_PI * inner * (h - wall) + M_PI * inner * inner;
  EXPECT_NEAR(can.area(), expected, 0.002 * expected);
  // Every edge is shared by exactly two triangles (a closed surface), in opposite directions.
  std::map<std::pair<int, int>, int> edges;
  for (const auto& t : can.triangles) {
    for (int k = 0; k < 3; ++k) ++edges[{t[k], t[(k + 1) % 3]}];
  }
  for (const auto& [e, n] : edges) {
    EXPECT_EQ(n, 1);
    EXPECT_EQ(edges.count({e.second, e.first}), 1u);
  }
}

TEST(Mesh, MissingFileNamesThePath) {
  try {
    io::load_mesh("/nonexistent/dir/model.obj");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/model.obj"), std::string::npos);
  }
}

TEST(Mesh, NoFacesIsAnError) {
  TempDir dir;
  const std::string path = dir.file("points.obj");
  write_text(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  try {
    io::load_mesh(path);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("no faces"), std::string::npos) << e.what();
  }
}

TEST(Mesh, GarbageIsAnError) {
  TempDir dir;
  const std::string path = dir.file("garbage.stl");
  write_text(path, "this is not a mesh\x01\x02\x03");
  EXPECT_THROW(io::load_mesh(path), InputError);
}

TEST(Mesh, LoadsYcbMeshWithItsPublishedExtent) {
  // Needs ../shared/ycb.
  const TriangleMesh mesh = io::load_mesh(testing::ycb_mesh_path("003_cracker_box"));
  EXPECT_GT(mesh.triangles.size(), 10000u);
  const Eigen::Vector3d size = bounds(mesh.vertices).sizes();
  EXPECT_NEAR(size.x(), 0.072, 0.002);
  EXPECT_NEAR(size.y(), 0.164, 0.002);
  EXPECT_NEAR(size.z(), 0.213, 0.002);
}

}  // namespace
}  // namespace posetriage::core::geometry
