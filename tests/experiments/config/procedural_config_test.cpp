// objects.procedural of the render and scene configs: read, written back, the catalog lists the
// configured objects and resolves any other seed, `procedural` in dataset.objects stands for all
// configured ones, and bad values are refused naming their key.

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "experiments/config/render_config.hpp"
#include "experiments/config/scene_config.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::experiments::config {
namespace {

using testing::TempDir;
using testing::write_text;

// The error a scene config in `yaml` is refused with ("" if it loads).
std::string refusal(const std::string& yaml) {
  TempDir dir;
  const std::string path = dir.file("scene.yaml");
  write_text(path, yaml);
  try {
    load_scene_config(path);
  } catch (const core::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    return what;
  }
  return "";
}

TEST(ProceduralConfig, ReadWrittenBackAndListedByTheCatalog) {
  TempDir dir;
  const std::string path = dir.file("scene.yaml");
  write_text(path,
             "objects:\n  procedural: {count: 6, seed: 50, families: [composite, extrusion], "
             "cache_dir: '" +
                 dir.file("cache") +
                 "'}\ndataset:\n  objects: [cracker_box, procedural, "
                 "procedural/9]\n");
  const SceneConfig c = load_scene_config(path);
  const scenes::ProceduralConfig& p = c.render.procedural;
  EXPECT_EQ(p.count, 6);
  EXPECT_EQ(p.seed, 50u);
  ASSERT_EQ(p.families.size(), 2u);
  EXPECT_EQ(p.families[0], scenes::ProceduralFamily::composite);
  // Written back, the config reads the same.
  const std::string again = dir.file("again.yaml");
  write_text(again, to_yaml(c));
  EXPECT_EQ(to_yaml(load_scene_config(again)), to_yaml(c));
  // The catalog lists the six configured objects after the built-in ones.
  const scenes::ObjectCatalog catalog = load_catalog(c.render);
  std::vector<std::string> listed;
  for (const auto& o : catalog.objects)
    if (scenes::parse_procedural_name(o.name)) listed.push_back(o.name);
  ASSERT_EQ(listed.size(), 6u);
  for (const auto& name : listed) {
    const auto family = scenes::procedural_family(*scenes::parse_procedural_name(name));
    EXPECT_TRUE(family == scenes::ProceduralFamily::composite ||
                family == scenes::ProceduralFamily::extrusion)
        << name;
  }
  // `procedural` stands for them; procedural/9 (outside the range) resolves on demand.
  const std::vector<std::string> names =
      expand_object_names(c.dataset.objects, catalog, "dataset.objects");
  ASSERT_EQ(names.size(), 8u);
  EXPECT_EQ(names.front(), "cracker_box");
  EXPECT_EQ(std::vector<std::string>(names.begin() + 1, names.end() - 1), listed);
  EXPECT_EQ(catalog.find("procedural/9").name, "procedural/9");
}

TEST(ProceduralConfig, TheDefaultWritesNothingNew) {
  // Configs without the key keep their effective text (and the hash of their datasets).
  EXPECT_EQ(to_yaml(RenderConfig{}).find("procedural"), std::string::npos);
}

TEST(ProceduralConfig, BadValuesAreRefusedNamingTheKey) {
  EXPECT_NE(refusal("objects:\n  procedural: {count: -1}\n").find("objects.procedural.count"),
            std::string::npos);
  EXPECT_NE(refusal("objects:\n  procedural: {count: many}\n").find("objects.procedural.count"),
            std::string::npos);
  EXPECT_NE(refusal("objects:\n  procedural: {seed: -3}\n").find("objects.procedural.seed"),
            std::string::npos);
  const std::string family = refusal("objects:\n  procedural: {families: [superquadric, blob]}\n");
  EXPECT_NE(family.find("objects.procedural.families"), std::string::npos) << family;
  EXPECT_NE(family.find("blob"), std::string::npos) << family;
  EXPECT_NE(refusal("objects:\n  procedural: {families: []}\n").find("objects.procedural.families"),
            std::string::npos);
  EXPECT_NE(refusal("objects:\n  procedural: {families: [polytope, polytope]}\n").find("twice"),
            std::string::npos);
  EXPECT_NE(refusal("objects:\n  procedural: {cuont: 3}\n").find("objects.procedural.cuont"),
            std::string::npos);
  // `procedural` in dataset.objects with none configured.
  const std::string none = refusal("dataset:\n  objects: [procedural]\n");
  EXPECT_NE(none.find("dataset.objects"), std::string::npos) << none;
  EXPECT_NE(none.find("objects.procedural.count"), std::string::npos) << none;
  // A name that is neither listed nor a procedural seed.
  EXPECT_NE(refusal("dataset:\n  objects: [procedural/seven]\n").find("procedural/seven"),
            std::string::npos);
}

}  // namespace
}  // namespace posetriage::experiments::config
