#include "tests/support/test_support.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <random>

#include "core/geometry/camera.hpp"
#include "core/geometry/depth_raster.hpp"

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

}  // namespace posetriage::testing
