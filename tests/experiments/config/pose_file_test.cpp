#include "experiments/config/pose_file.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "core/geometry/pose.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::experiments::config {
namespace {

using testing::TempDir;
using testing::write_text;

Eigen::Isometry3d load(const std::string& yaml) {
  TempDir dir;
  write_text(dir.file("pose.yaml"), yaml);
  return load_pose_file(dir.file("pose.yaml"));
}

std::string error_of(const std::string& yaml) {
  TempDir dir;
  const std::string path = dir.file("pose.yaml");
  write_text(path, yaml);
  try {
    load_pose_file(path);
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error for:\n" << yaml;
  return "";
}

TEST(PoseFile, MatrixIsRowMajor) {
  const Eigen::Isometry3d T =
      load("matrix: [0, -1, 0, 0.1,  1, 0, 0, 0.2,  0, 0, 1, 0.3,  0, 0, 0, 1]\n");
  EXPECT_TRUE(T.translation().isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
  EXPECT_TRUE((T.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY()));
}

TEST(PoseFile, TranslationAndQuaternionRoundTripThroughTheMatrixForm) {
  const Eigen::Isometry3d T =
      load("translation: [0.01, -0.02, 0.5]\nrotation_xyzw: [0.1, 0.2, 0.3, 0.9273618495495703]\n");
  const Eigen::Matrix4d M = T.matrix();
  std::string text = "matrix: [";
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c)
      text += std::to_string(M(r, c)) + ((r == 3 && c == 3) ? "]\n" : ", ");
  }
  const Eigen::Isometry3d back = load(text);
  EXPECT_LT(core::geometry::rotation_angle_between(T.linear(), back.linear()), 1e-5);
  EXPECT_LT((T.translation() - back.translation()).norm(), 1e-6);
}

TEST(PoseFile, BadInputIsNamed) {
  EXPECT_NE(error_of("matrix: [1, 0, 0]\n").find("matrix must be a list of 16 numbers"),
            std::string::npos);
  EXPECT_NE(error_of("matrix: [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\n").find("not orthonormal"),
            std::string::npos);
  EXPECT_NE(error_of("matrix: [1,0,0,0, 0,1,0,0, 0,0,-1,0, 0,0,0,1]\n").find("not orthonormal"),
            std::string::npos);
  EXPECT_NE(error_of("matrix: [1,0,0,0, 0,1,0,0, 0,0,1,0, 1,0,0,1]\n").find("last row"),
            std::string::npos);
  EXPECT_NE(error_of("matrix: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,x]\n").find("not a number"),
            std::string::npos);
  EXPECT_NE(error_of("matrix: [1,0,0,.nan, 0,1,0,0, 0,0,1,0, 0,0,0,1]\n").find("NaN"),
            std::string::npos);
  EXPECT_NE(
      error_of("translation: [0, 0, 0]\nrotation_xyzw: [0, 0, 0, 0.5]\n").find("unit quaternion"),
      std::string::npos);
  EXPECT_NE(error_of("translation: [0, 0]\nrotation_xyzw: [0, 0, 0, 1]\n")
                .find("translation must be a list of 3"),
            std::string::npos);
  EXPECT_NE(error_of("translation: [0, 0, 0]\n").find("rotation_xyzw is missing"),
            std::string::npos);
  EXPECT_NE(error_of("rotation_xyzw: [0, 0, 0, 1]\n").find("translation is missing"),
            std::string::npos);
  EXPECT_NE(error_of("matrix: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\ntranslation: [0, 0, 0]\n")
                .find("either"),
            std::string::npos);
  EXPECT_NE(error_of("rotation: [0, 0, 0, 1]\n").find("either"), std::string::npos);
  EXPECT_NE(error_of("matrix: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\nframe: cam\n")
                .find("frame unknown key"),
            std::string::npos);
  EXPECT_NE(error_of("matrix: [1, 0\n").find("invalid YAML"), std::string::npos);
  EXPECT_THROW(load_pose_file("/nonexistent/pose.yaml"), core::InputError);
}

}  // namespace
}  // namespace posetriage::experiments::config
