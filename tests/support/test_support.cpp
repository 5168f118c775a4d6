#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>

#include "core/geometry/camera.hpp"
#include "core/geometry/depth_raster.hpp"
#include "core/geometry/pose.hpp"

namespace posetriage::testing {

TempDir::TempDir() {
  static std::atomic<int> counter{0};
  std::random_device rd;
  path_ = std::filesystem::temp_directory_path() /
          ("posetriage_test_" + std::to_string(rd()) + "_" + std::to_string(counter++));
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::string ycb_dir() {
  const char* env = std::getenv("POSETRIAGE_YCB_DIR");
  return env != nullptr ? std::string(env) : std::string(POSETRIAGE_YCB_DIR);
}

std::string ycb_mesh_path(const std::string& object) {
  const std::string path = ycb_dir() + "/" + object + "/visual.obj";
  EXPECT_TRUE(std::filesystem::is_regular_file(path))
      << "this test needs the YCB meshes of ../shared/ycb (or $POSETRIAGE_YCB_DIR): " << path
      << " is missing";
  return path;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

void write_obj(const std::string& path, const core::geometry::TriangleMesh& mesh) {
  std::ofstream out(path);
  for (const auto& v : mesh.vertices) out << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
  for (const auto& t : mesh.triangles)
    out << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

core::geometry::PointCloud single_view(const core::geometry::TriangleMesh& mesh,
                                       const Eigen::Isometry3d& T_cam_object) {
  const core::geometry::PinholeCamera camera;
  return core::geometry::back_project(core::geometry::render_depth(mesh, T_cam_object, camera),
                                      camera);
}

Eigen::Isometry3d looking_at(const Eigen::Vector3d& target, double distance, double tilt,
                             double azimuth, double roll) {
  const Eigen::Vector3d from =
      target + distance * Eigen::Vector3d(std::sin(tilt) * std::cos(azimuth),
                                          std::sin(tilt) * std::sin(azimuth), std::cos(tilt));
  const Eigen::Vector3d z = (target - from).normalized();
  const Eigen::Vector3d x = Eigen::AngleAxisd(roll, z) * z.unitOrthogonal();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << x, z.cross(x), z;
  T.translation() = from;
  return T;
}

core::geometry::DepthImage table_frame(const core::geometry::PinholeCamera& camera,
                                       const Eigen::Isometry3d& T_world_cam, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // The table (a 60 cm slab whose top is z = 0) and the box on it, one mesh in the world frame.
  core::geometry::TriangleMesh scene = core::geometry::make_box({0.6, 0.6, 0.1});
  for (auto& v : scene.vertices) v.z() -= 0.05;
  const Eigen::Vector3d extent(0.04 + 0.1 * unit(rng), 0.04 + 0.1 * unit(rng),
                               0.03 + 0.15 * unit(rng));
  const Eigen::Isometry3d T_world_box = core::geometry::pose_from_xyz_rpy(
      {0.05 * (unit(rng) - 0.5), 0.05 * (unit(rng) - 0.5), extent.z() / 2}, 0.0, 0.0,
      3.0 * unit(rng));
  const core::geometry::TriangleMesh box = core::geometry::make_box(extent);
  const int offset = static_cast<int>(scene.vertices.size());
  for (const auto& v : box.vertices) scene.vertices.push_back(T_world_box * v);
  for (auto t : box.triangles) {
    for (auto& i : t) i += offset;
    scene.triangles.push_back(t);
  }
  core::geometry::DepthImage depth =
      core::geometry::render_depth(scene, T_world_cam.inverse(), camera);
  for (float& z : depth.depth) {
    const double draw = unit(rng);
    if (draw < 0.03) {
      z = 0.0f;
    } else if (draw < 0.05 && z > 0.0f) {
      z = static_cast<float>(z + 0.3 * (unit(rng) - 0.5));
    } else if (draw < 0.0502) {
      z = std::numeric_limits<float>::quiet_NaN();
    } else if (draw < 0.0504) {
      z = std::numeric_limits<float>::infinity();
    }
  }
  return depth;
}

}  // namespace posetriage::testing
