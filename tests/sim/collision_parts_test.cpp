// Multi-part collision: a collision file's convex parts become one MuJoCo geom each, so the
// simulated object keeps its concavities; mass properties come from the union of the parts.

#include "scenes/collision_parts.hpp"

#include <mujoco/mujoco.h>

#include <sstream>

#include "scenes/scene_spec.hpp"
#include "sim/world.hpp"
#include "tests/support/mujoco_test.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::sim {
namespace {

// OBJ text of axis-aligned boxes (min, max corners), each in its own `o` group if `grouped`.
std::string boxes_obj(const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& boxes,
                      bool grouped) {
  std::ostringstream os;
  int base = 1;
  for (std::size_t b = 0; b < boxes.size(); ++b) {
    if (grouped) os << "o part" << b << "\n";
    const auto& [lo, hi] = boxes[b];
    for (int k = 0; k < 8; ++k) {
      os << "v " << (k & 1 ? hi.x() : lo.x()) << " " << (k & 2 ? hi.y() : lo.y()) << " "
         << (k & 4 ? hi.z() : lo.z()) << "\n";
    }
    // Six quads (winding is not trusted by the reader: it orients faces itself).
    const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                             {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& q : quads) {
      os << "f " << base + q[0] << " " << base + q[1] << " " << base + q[2] << " " << base + q[3]
         << "\n";
    }
    base += 8;
  }
  return os.str();
}

// A U: two walls 1 x 4 x 6 cm, 6 cm apart, and a floor 1 cm thick that reaches 5 mm into each
// (parts of a decomposition overlap; they share no vertex, so they are separate components).
const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> kU = {
    {{-0.035, -0.02, 0.0}, {0.035, 0.02, 0.01}},
    {{-0.04, -0.02, 0.0}, {-0.03, 0.02, 0.06}},
    {{0.03, -0.02, 0.0}, {0.04, 0.02, 0.06}},
};

scenes::ObjectSpec u_object(const std::string& file) {
  scenes::ObjectSpec o;
  o.name = "u_piece";
  o.shape = scenes::ShapeKind::mesh;
  o.visual_mesh = o.collision_mesh = file;
  o.mass = 0.2;
  return o;
}

class CollisionPartsTest : public testing::MujocoTest {};

TEST_F(CollisionPartsTest, GroupsAndComponentsSplitAlike) {
  testing::TempDir dir;
  for (const bool grouped : {true, false}) {
    const std::string file = dir.file(grouped ? "grouped.obj" : "plain.obj");
    testing::write_text(file, boxes_obj(kU, grouped));
    const scenes::CollisionGeometry& g = scenes::collision_geometry(u_object(file));
    ASSERT_EQ(g.parts.size(), 3u) << (grouped ? "grouped" : "components");
    // Union volume and centre: walls 24 cm^3 each and 24 cm^3 of floor between them (the parts
    // inside the walls count once), centre on the z axis.
    EXPECT_NEAR(g.mass.volume, 72e-6, 3e-6);
    EXPECT_NEAR(g.mass.centre.x(), 0.0, 5e-4);
    EXPECT_NEAR(g.mass.centre.z(), (24 * 0.005 + 2 * 24 * 0.03) / 72.0, 1e-3);
    EXPECT_TRUE(g.inside(Eigen::Vector3d(0.035, 0.0, 0.03)));  // in a wall
    EXPECT_FALSE(g.inside(Eigen::Vector3d(0.0, 0.0, 0.03)));   // in the gap
  }
}

TEST_F(CollisionPartsTest, OverlappingPartsCountOnce) {
  testing::TempDir dir;
  const std::string file = dir.file("overlap.obj");
  // Two 4 cm cubes overlapping by half: 96 cm^3, not 128.
  testing::write_text(
      file, boxes_obj({{{0, 0, 0}, {0.04, 0.04, 0.04}}, {{0.02, 0, 0}, {0.06, 0.04, 0.04}}}, true));
  const scenes::CollisionGeometry& g = scenes::collision_geometry(u_object(file));
  EXPECT_NEAR(g.mass.volume, 96e-6, 3e-6);
  EXPECT_NEAR(g.mass.centre.x(), 0.03, 5e-4);
}

TEST_F(CollisionPartsTest, ProbeFallsIntoTheConcavityTheHullWouldClose) {
  testing::TempDir dir;
  const std::string file = dir.file("u.obj");
  testing::write_text(file, boxes_obj(kU, true));
  scenes::SceneSpec spec;
  scenes::PlacedObject placed;
  placed.object = u_object(file);
  placed.T_world_object.translation() = Eigen::Vector3d(0.0, 0.0, 0.001);
  spec.objects.push_back(placed);
  // A 1 cm ball over the gap: it lands on the floor (top at 1 cm), not on the hull's top (6 cm).
  spec.extra_bodies =
      "    <body name=\"probe\" pos=\"0 0 0.12\"><freejoint/>"
      "<geom type=\"sphere\" size=\"0.01\" mass=\"0.01\"/></body>\n";
  SimWorld world(spec);
  const mjModel* m = world.model();
  const int body = mj_name2id(m, mjOBJ_BODY, scenes::body_name(1).c_str());
  int collision_geoms = 0;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] == body && m->geom_group[g] == scenes::kCollisionGroup) ++collision_geoms;
  }
  EXPECT_EQ(collision_geoms, 3);
  EXPECT_NEAR(m->body_mass[body], 0.2, 1e-9);
  world.step(500);  // 1 s (not settle(): the ball would roll on out of the U's open ends)
  const int probe = mj_name2id(m, mjOBJ_BODY, "probe");
  const double z = world.data()->xpos[3 * probe + 2];
  EXPECT_GT(z, 0.015);
  EXPECT_LT(z, 0.03) << "the probe stopped on the hull of the U, not in its gap";
}

// The YCB meshes with many parts: the clamp settles without MuJoCo warnings (the fixture checks)
// on its 33 parts, the hammer keeps all nine of its parts and its 33 cm length.
TEST_F(CollisionPartsTest, MultiPartYcbMeshesSettle) {
  for (const auto& [folder, parts] :
       {std::pair<std::string, int>{"050_medium_clamp", 33}, {"048_hammer", 9}}) {
    scenes::ObjectSpec o;
    o.name = folder;
    o.shape = scenes::ShapeKind::mesh;
    o.visual_mesh = testing::ycb_mesh_path(folder);
    if (HasFailure()) return;
    o.collision_mesh = testing::ycb_dir() + "/" + folder + "/collision.obj";
    o.mass = 0.3;
    const scenes::CollisionGeometry& g = scenes::collision_geometry(o);
    EXPECT_EQ(static_cast<int>(g.parts.size()), parts) << folder;
    scenes::SceneSpec spec;
    scenes::PlacedObject placed;
    placed.object = o;
    const double bottom = -core::geometry::bounds(scenes::surface_mesh(o).vertices).min().z();
    placed.T_world_object.translation() = Eigen::Vector3d(0.0, 0.0, bottom + 0.005);
    spec.objects.push_back(placed);
    SimWorld world(spec);
    world.settle(1.5);
    const Eigen::Isometry3d T = world.T_world_object(1);
    ASSERT_TRUE(T.matrix().allFinite()) << folder;
    // At rest on the table: its lowest vertex within a few millimetres of the top.
    double lowest = 1.0;
    for (const auto& v : scenes::surface_mesh(o).vertices) lowest = std::min(lowest, (T * v).z());
    EXPECT_NEAR(lowest, 0.0, 0.004) << folder;
    const mjModel* m = world.model();
    const int visual = mj_name2id(m, mjOBJ_MESH, "object1_visual");
    EXPECT_EQ(m->mesh_vertnum[visual], static_cast<int>(scenes::surface_mesh(o).vertices.size()))
        << folder << ": MuJoCo drew only part of the visual mesh";
  }
}

}  // namespace
}  // namespace posetriage::sim
