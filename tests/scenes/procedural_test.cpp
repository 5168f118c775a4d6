// Procedural objects: deterministic per seed, every part a closed convex mesh wound outward, the
// union one connected body within the size range and the hand's width, mass from the density
// range; dropped on the table they settle in view.

#include "scenes/procedural.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>

#include "core/error.hpp"
#include "core/geometry/sampling.hpp"
#include "core/io/obj_format.hpp"
#include "scenes/collision_parts.hpp"
#include "sim/scene_generator.hpp"
#include "sim/world.hpp"
#include "tests/support/mujoco_test.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::scenes {
namespace {

namespace fs = std::filesystem;

// A cache folder of its own for each test (removed first: every test generates its files),
// inside a folder of this process's own: ctest runs the seeds' tests as parallel processes.
std::string fresh_cache(const std::string& name) {
  static const testing::TempDir root;
  const fs::path dir = root.path() / ("procedural_" + name);
  fs::remove_all(dir);
  return dir.string();
}

// Signed volume of a closed mesh (divergence theorem), m^3.
double signed_volume(const core::geometry::TriangleMesh& m) {
  double v = 0.0;
  for (const auto& t : m.triangles) {
    v += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]])) / 6.0;
  }
  return v;
}

class ProceduralSeeds : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(ProceduralSeeds, PartsAreClosedConvexAndOutward) {
  const ProceduralShape shape = generate_procedural(GetParam());
  ASSERT_GE(shape.parts.size(), 1u);
  ASSERT_LE(shape.parts.size(), 5u);
  for (std::size_t k = 0; k < shape.parts.size(); ++k) {
    const core::geometry::TriangleMesh& m = shape.parts[k];
    // Closed and consistently wound: every directed edge once, its reverse once.
    std::map<std::pair<int, int>, int> directed;
    for (const auto& t : m.triangles)
      for (int e = 0; e < 3; ++e) ++directed[{t[e], t[(e + 1) % 3]}];
    for (const auto& [edge, n] : directed) {
      EXPECT_EQ(n, 1) << "part " << k << " edge used twice in one direction";
      EXPECT_EQ(directed.count({edge.second, edge.first}), 1u) << "part " << k << " open edge";
    }
    EXPECT_GT(signed_volume(m), 1e-8) << "part " << k << " not wound outward";
    // Convex: every vertex on or behind every face's plane (the vertices are their hull's).
    for (const auto& t : m.triangles) {
      const Eigen::Vector3d a = m.vertices[t[0]];
      const Eigen::Vector3d n = (m.vertices[t[1]] - a).cross(m.vertices[t[2]] - a);
      if (n.norm() < 1e-12) continue;  // a sliver of a flat face
      for (const auto& v : m.vertices) ASSERT_LE(n.normalized().dot(v - a), 2e-6) << "part " << k;
    }
    // Every vertex is used (the mesh holds its hull's vertices only).
    std::set<int> used;
    for (const auto& t : m.triangles) used.insert({t[0], t[1], t[2]});
    EXPECT_EQ(used.size(), m.vertices.size()) << "part " << k;
  }
}

TEST_P(ProceduralSeeds, SizeFitsTheTableAndTheHand) {
  const ProceduralShape shape = generate_procedural(GetParam());
  Eigen::AlignedBox3d box;
  for (const auto& m : shape.parts)
    for (const auto& v : m.vertices) box.extend(v);
  const Eigen::Vector3d size = box.sizes();
  EXPECT_GE(size.maxCoeff(), kProceduralSizeMin - 1e-6);
  EXPECT_LE(size.maxCoeff(), kProceduralSizeMax + 1e-6);
  EXPECT_GE(size.minCoeff(), 0.01);
  // Across x it fits between the jaws (7 cm open) with room to spare.
  EXPECT_LE(size.x(), kProceduralGraspWidth + 1e-6);
  EXPECT_LT(box.center().norm(), 1e-5) << "bounding box not centred on the origin";
}

TEST_P(ProceduralSeeds, UnionIsOneConnectedBody) {
  // Parts i and j touch where a point lies inside both by 0.5 mm: every part joined to the first.
  const ProceduralShape shape = generate_procedural(GetParam());
  std::vector<ConvexPart> parts;
  for (const auto& m : shape.parts) {
    parts.push_back(split_convex_parts(m, {}, "part").front());
  }
  const std::size_t n = parts.size();
  std::vector<std::vector<bool>> touch(n, std::vector<bool>(n, false));
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const Eigen::Vector3d lo = parts[i].box_min.cwiseMax(parts[j].box_min);
      const Eigen::Vector3d hi = parts[i].box_max.cwiseMin(parts[j].box_max);
      if ((lo.array() > hi.array()).any()) continue;
      const int steps = 24;
      for (int a = 0; a <= steps && !touch[i][j]; ++a)
        for (int b = 0; b <= steps && !touch[i][j]; ++b)
          for (int c = 0; c <= steps && !touch[i][j]; ++c) {
            const Eigen::Vector3d p =
                lo + (hi - lo).cwiseProduct(Eigen::Vector3d(a, b, c) / double(steps));
            if (parts[i].outside(p) < -5e-4 && parts[j].outside(p) < -5e-4)
              touch[i][j] = touch[j][i] = true;
          }
    }
  }
  std::vector<bool> reached(n, false);
  std::vector<std::size_t> stack{0};
  reached[0] = true;
  while (!stack.empty()) {
    const std::size_t i = stack.back();
    stack.pop_back();
    for (std::size_t j = 0; j < n; ++j) {
      if (touch[i][j] && !reached[j]) {
        reached[j] = true;
        stack.push_back(j);
      }
    }
  }
  for (std::size_t j = 0; j < n; ++j) EXPECT_TRUE(reached[j]) << "part " << j << " loose";
}

TEST_P(ProceduralSeeds, MassIsDensityTimesTheUnionsVolume) {
  const std::string cache = fresh_cache("mass");
  const ObjectSpec& o = procedural_object(GetParam(), cache);
  EXPECT_EQ(o.name, "procedural/" + std::to_string(GetParam()));
  EXPECT_EQ(o.shape, ShapeKind::mesh);
  const CollisionGeometry& g = collision_geometry(o);
  const ProceduralShape shape = generate_procedural(GetParam());
  EXPECT_EQ(g.parts.size(), shape.parts.size()) << "one collision part per generated part";
  EXPECT_GE(shape.density, kProceduralDensityMin);
  EXPECT_LE(shape.density, kProceduralDensityMax);
  EXPECT_NEAR(o.mass, shape.density * g.mass.volume, 0.02 * o.mass);
  EXPECT_GT(o.mass / g.mass.volume, kProceduralDensityMin * 0.98);
  EXPECT_LT(o.mass / g.mass.volume, kProceduralDensityMax * 1.02);
  // The union weighs at most the sum of its parts, and at least the largest one.
  double sum = 0.0, largest = 0.0;
  for (const auto& m : shape.parts) {
    sum += signed_volume(m);
    largest = std::max(largest, signed_volume(m));
  }
  EXPECT_LE(g.mass.volume, sum * 1.03);
  EXPECT_GE(g.mass.volume, largest * 0.97);
}

INSTANTIATE_TEST_SUITE_P(Seeds, ProceduralSeeds, ::testing::Range<std::uint64_t>(0, 40));

TEST(Procedural, SameSeedSameBytesOtherSeedOtherBytes) {
  const std::string a = fresh_cache("bytes_a"), b = fresh_cache("bytes_b");
  for (const std::uint64_t seed : {3u, 11u, 12u, 29u}) {
    const ObjectSpec& x = procedural_object(seed, a);
    const ObjectSpec& y = procedural_object(seed, b);
    EXPECT_NE(x.visual_mesh, y.visual_mesh);
    EXPECT_EQ(testing::read_text(x.visual_mesh), testing::read_text(y.visual_mesh));
    EXPECT_EQ(testing::read_text(x.collision_mesh), testing::read_text(y.collision_mesh));
    EXPECT_EQ(x.mass, y.mass);
    EXPECT_EQ(procedural_obj(generate_procedural(seed)), testing::read_text(x.collision_mesh));
  }
  std::set<std::string> files;
  for (std::uint64_t seed = 0; seed < 30; ++seed)
    files.insert(procedural_obj(generate_procedural(seed)));
  EXPECT_EQ(files.size(), 30u) << "two seeds gave the same object";
}

TEST(Procedural, ASecondProcessReadsTheCachedFiles) {
  // The folder copied with another volume recorded: the entry's mass comes from the record.
  const std::string a = fresh_cache("reuse_a"), b = fresh_cache("reuse_b");
  const ObjectSpec& first = procedural_object(5, a);
  fs::copy(fs::path(a), fs::path(b), fs::copy_options::recursive);
  const fs::path record = fs::path(b) / "v1" / "5" / "object.txt";
  testing::write_text(record.string(), "family: x\nvolume: 0.001\n");
  const ObjectSpec& second = procedural_object(5, b);
  EXPECT_NEAR(second.mass, generate_procedural(5).density * 0.001, 1e-9);
  EXPECT_NE(second.mass, first.mass);
}

TEST(Procedural, CollisionFileHasOneGroupPerPart) {
  const ObjectSpec& o = procedural_object(2, fresh_cache("groups"));
  const core::io::ObjContents obj = core::io::read_obj(o.collision_mesh);
  EXPECT_EQ(obj.part_names.size(), generate_procedural(2).parts.size());
}

TEST(Procedural, EveryFamilyIsDrawnAndTheConfigSelectsThem) {
  std::map<ProceduralFamily, int> count;
  for (std::uint64_t seed = 0; seed < 200; ++seed) ++count[procedural_family(seed)];
  for (const auto f : {ProceduralFamily::superquadric, ProceduralFamily::polytope,
                       ProceduralFamily::composite, ProceduralFamily::extrusion})
    EXPECT_GT(count[f], 25) << to_string(f);
  ProceduralConfig config;
  config.count = 12;
  config.seed = 100;
  config.families = {ProceduralFamily::composite, ProceduralFamily::extrusion};
  const std::vector<std::uint64_t> seeds = procedural_seeds(config);
  ASSERT_EQ(seeds.size(), 12u);
  EXPECT_GE(seeds.front(), 100u);
  for (const std::uint64_t s : seeds) {
    EXPECT_TRUE(procedural_family(s) == ProceduralFamily::composite ||
                procedural_family(s) == ProceduralFamily::extrusion);
    EXPECT_EQ(generate_procedural(s).family, procedural_family(s));
  }
}

TEST(Procedural, NamesParseAndTheCatalogResolvesAnySeed) {
  EXPECT_EQ(parse_procedural_name("procedural/42"), std::optional<std::uint64_t>(42));
  EXPECT_FALSE(parse_procedural_name("procedural/"));
  EXPECT_FALSE(parse_procedural_name("procedural/4x"));
  EXPECT_FALSE(parse_procedural_name("procedural/-1"));
  EXPECT_FALSE(parse_procedural_name("cracker_box"));
  ObjectCatalog catalog;
  catalog.procedural_cache = fresh_cache("find");
  const ObjectSpec& o = catalog.find("procedural/123456");
  EXPECT_EQ(o.name, "procedural/123456");
  EXPECT_EQ(&catalog.find("procedural/123456"), &o) << "generated once";
  EXPECT_THROW(catalog.find("procedural/x"), core::InputError);
}

// Two unit-scale cubes (edge 2 cm) as groups of one mesh, overlapping by `overlap` along x.
std::pair<core::geometry::TriangleMesh, std::vector<int>> two_cubes(double overlap) {
  core::geometry::TriangleMesh mesh;
  std::vector<int> part;
  for (int k = 0; k < 2; ++k) {
    core::geometry::TriangleMesh cube = core::geometry::make_box(Eigen::Vector3d::Constant(0.02));
    const int base = static_cast<int>(mesh.vertices.size());
    for (auto v : cube.vertices)
      mesh.vertices.push_back(v + Eigen::Vector3d(k * (0.02 - overlap), 0, 0));
    for (const auto& t : cube.triangles) {
      mesh.triangles.push_back(t + Eigen::Vector3i::Constant(base));
      part.push_back(k);
    }
  }
  return {mesh, part};
}

TEST(OuterSurface, KeepsOnlyTheUnionsOutside) {
  // Overlapping by 5 mm: the union is a 3.5 x 2 x 2 cm box; touching face to face: 4 x 2 x 2 cm.
  for (const double overlap : {0.005, 0.0}) {
    const auto [mesh, part] = two_cubes(overlap);
    const auto outer = outer_surface(mesh, part);
    ASSERT_TRUE(outer);
    const double length = 0.04 - overlap;
    EXPECT_NEAR(outer->area(), 2 * 0.02 * 0.02 + 4 * length * 0.02, 1e-9) << overlap;
    EXPECT_NEAR(signed_volume(*outer), length * 0.02 * 0.02, 1e-10) << "still wound outward";
  }
  // One group, or a non-convex group: not a union of convex parts.
  const auto [mesh, part] = two_cubes(0.005);
  EXPECT_FALSE(outer_surface(mesh, std::vector<int>(part.size(), 0)));
}

TEST(OuterSurface, ModelCloudsOfProceduralObjectsLieOnTheOutside) {
  ObjectCatalog catalog;
  catalog.procedural_cache = fresh_cache("outside");
  for (std::uint64_t seed = 0; seed < 16; ++seed) {
    const ObjectSpec& o = catalog.find(procedural_name(seed));
    const CollisionGeometry& g = collision_geometry(o);
    int inside = 0;
    for (const auto& p : core::geometry::sample_surface(surface_mesh(o), 2000, 1).points)
      inside += g.inside(p, 2e-4) ? 1 : 0;
    EXPECT_EQ(inside, 0) << o.name << ": model points inside the object";
  }
}

// Dropped at its nominal pose, each object comes to rest on the table in the camera's view.
class ProceduralPlacementTest : public testing::MujocoTest {};

TEST_F(ProceduralPlacementTest, SettlesOnTheTableInView) {
  ObjectCatalog catalog;
  catalog.procedural_cache = fresh_cache("placement");
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    const ObjectSpec& o = catalog.find(procedural_name(seed));
    sim::SceneGeneratorConfig config;
    config.target = o.name;
    const SceneSpec spec = sim::generate_scene(catalog, config, 5, 0);
    sim::SimWorld world(spec);
    world.settle(1.0);
    EXPECT_FALSE(world.moving()) << o.name << " still moves";
    const Eigen::Isometry3d T = world.T_world_object(1);
    ASSERT_TRUE(T.matrix().allFinite()) << o.name;
    Eigen::AlignedBox3d box;
    for (const auto& p : surface_mesh(o).vertices) box.extend(T * p);
    EXPECT_NEAR(box.min().z(), 0.0, 0.004) << o.name << ": not resting on the table";
    // A tall one dropped upright topples (its centre then moves by up to half its height).
    EXPECT_LT(box.center().head<2>().norm(), 0.16) << o.name << " rolled away";
    EXPECT_GT(world.render(false).pixels_of(1), 300u) << o.name << " out of view";
  }
}

}  // namespace
}  // namespace posetriage::scenes
