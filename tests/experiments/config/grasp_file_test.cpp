// Grasp files: a catalog entry's grasps replace or rank ahead of the object's own, they round-trip
// through write_grasp_file, and a bad file is one error naming it.

#include "experiments/config/grasp_file.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "experiments/config/render_config.hpp"
#include "robot/grasp.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::experiments::config {
namespace {

constexpr const char* kGrasp =
    "  - translation: [0, 0, 0.02]\n"
    "    rotation_xyzw: [1, 0, 0, 0]\n"  // turned half about x: the approach is straight down
    "    approach: [0, 0, -1]\n"
    "    width: 0.028\n";

// A catalog with the gelatin box naming `file` as its grasps.
scenes::ObjectCatalog catalog_with(const std::string& file) {
  return parse_catalog(
      "builtin:\n  - {name: gelatin_box, shape: box, size: [0.028, 0.085, 0.073], mass: 0.097, "
      "grasps: " +
          file + "}\n",
      "test catalog", "");
}

// The message of the InputError `f` throws ("" if none).
template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(GraspFile, ReplacesOrRanksAheadOfTheObjectsOwnGrasps) {
  testing::TempDir dir;
  const std::string file = dir.file("gelatin.yaml");
  testing::write_text(file, std::string("object: gelatin_box\nmode: replace\ngrasps:\n") + kGrasp);
  const scenes::ObjectSpec replaced = catalog_with(file).find("gelatin_box");
  const std::vector<robot::Grasp> only = robot::object_grasps(replaced, 0.07);
  ASSERT_EQ(only.size(), 1u);
  EXPECT_NEAR(only[0].T_object_tcp.translation().z(), 0.02, 1e-12);
  EXPECT_NEAR(only[0].T_object_tcp.linear().col(2).z(), -1.0, 1e-9);
  EXPECT_EQ(only[0].robustness, robot::kAnnotatedRobustness);

  testing::write_text(file, std::string("mode: first\ngrasps:\n") + kGrasp);
  const scenes::ObjectSpec first = catalog_with(file).find("gelatin_box");
  scenes::ObjectSpec plain = first;
  plain.grasps.clear();
  const std::vector<robot::Grasp> all = robot::object_grasps(first, 0.07);
  ASSERT_EQ(all.size(), robot::object_grasps(plain, 0.07).size() + 1);
  EXPECT_EQ(all[0].robustness, robot::kAnnotatedRobustness);
  EXPECT_EQ(all[1].robustness, 0.0);
}

TEST(GraspFile, WrittenFilesReadBack) {
  testing::TempDir dir;
  scenes::AnnotatedGrasp g;
  g.T_object_tcp.linear() =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  g.T_object_tcp.translation() = Eigen::Vector3d(0.01, -0.02, 0.03);
  g.width = 0.041;
  g.robustness = 2.0 / 3.0;
  write_grasp_file(dir.file("g.yaml"), "thing", false, {g, g});
  const GraspFile read = read_grasp_file(dir.file("g.yaml"));
  EXPECT_EQ(read.object, "thing");
  EXPECT_FALSE(read.replace);
  ASSERT_EQ(read.grasps.size(), 2u);
  EXPECT_TRUE(read.grasps[1].T_object_tcp.isApprox(g.T_object_tcp, 1e-7));
  EXPECT_NEAR(read.grasps[1].width, 0.041, 1e-9);
  EXPECT_NEAR(read.grasps[1].robustness, 2.0 / 3.0, 1e-8);
}

// Each bad file fails with one message that names it (and what is wrong).
TEST(GraspFile, BadFilesNameTheFile) {
  testing::TempDir dir;
  const std::string file = dir.file("bad.yaml");
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"grasps:\n  - translation: [0, .nan, 0.02]\n    rotation_xyzw: [0, 0, 0, 1]\n"
       "    width: 0.03\n",
       "finite"},
      {"grasps:\n  - translation: [0, 0, 0.02]\n    rotation_xyzw: [0, 0, 0, 1]\n"
       "    width: 0.03\n    colour: red\n",
       "colour"},
      {std::string("grasps:\n") + kGrasp + "wigth: 3\n", "wigth"},
      {"grasps:\n  - translation: [0, 0, 0.02]\n    rotation_xyzw: [0, 0, 0, 2]\n"
       "    width: 0.03\n",
       "unit quaternion"},
      {"grasps:\n  - translation: [0, 0, 0.02]\n    rotation_xyzw: [0, 0, 0, 1]\n"
       "    approach: [0, 0, -1]\n    width: 0.03\n",
       "approach"},
      {"grasps: []\n", "grasps"},
      {std::string("object: cracker_box\ngrasps:\n") + kGrasp, "cracker_box"},
  };
  for (const auto& [text, what] : bad) {
    testing::write_text(file, text);
    const std::string message = error_of([&] { catalog_with(file); });
    EXPECT_NE(message.find(file), std::string::npos) << text << " -> " << message;
    EXPECT_NE(message.find(what), std::string::npos) << text << " -> " << message;
  }
  // Wider than the hand: refused when a grasp is planned for it, naming the file.
  testing::write_text(file,
                      "grasps:\n  - translation: [0, 0, 0.02]\n    rotation_xyzw: [1, 0, 0, 0]\n"
                      "    width: 0.075\n");
  const scenes::ObjectSpec wide = catalog_with(file).find("gelatin_box");
  const std::string message = error_of([&] { robot::object_grasps(wide, 0.07); });
  EXPECT_NE(message.find(file), std::string::npos) << message;
  EXPECT_NE(message.find("beyond the hand"), std::string::npos) << message;
  EXPECT_NE(error_of([&] { catalog_with(dir.file("missing.yaml")); }).find("missing.yaml"),
            std::string::npos);
}

}  // namespace
}  // namespace posetriage::experiments::config
