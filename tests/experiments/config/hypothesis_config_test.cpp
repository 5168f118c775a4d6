// The per-case hypothesis offsets of the scene config (cases.hypothesis) and of the benchmark
// (scenes.hypothesis): read, written back, and every bad range refused naming its key.

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "experiments/config/benchmark_config.hpp"
#include "experiments/config/render_config.hpp"
#include "experiments/config/scene_config.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::experiments::config {
namespace {

using testing::TempDir;
using testing::write_text;

SceneConfig load(const std::string& yaml, std::string* error = nullptr) {
  TempDir dir;
  const std::string path = dir.file("scene.yaml");
  write_text(path, yaml);
  try {
    return load_scene_config(path);
  } catch (const core::InputError& e) {
    if (error == nullptr) throw;
    *error = e.what();
    EXPECT_NE(error->find(path), std::string::npos) << *error;
  }
  return {};
}

TEST(HypothesisConfig, RangesAreReadPerCaseAndTheRestKeepDefaults) {
  const SceneConfig c = load(
      "cases:\n  hypothesis:\n    noise: {translation: [0.02, 0.04], rotation: [0.2, 0.3]}\n"
      "    bad_init: {rotation: [2.0, 3.0]}\n");
  const auto& h = c.render.sample.cases.hypothesis;
  const auto& defaults = sim::default_hypothesis_offsets();
  EXPECT_DOUBLE_EQ(h[1].translation_min, 0.02);
  EXPECT_DOUBLE_EQ(h[1].translation_max, 0.04);
  EXPECT_DOUBLE_EQ(h[1].rotation_min, 0.2);
  EXPECT_DOUBLE_EQ(h[1].rotation_max, 0.3);
  EXPECT_DOUBLE_EQ(h[2].rotation_min, 2.0);
  EXPECT_DOUBLE_EQ(h[2].translation_min, defaults[2].translation_min);  // kept
  EXPECT_DOUBLE_EQ(h[0].translation_max, defaults[0].translation_max);
  EXPECT_DOUBLE_EQ(h[3].rotation_max, defaults[3].rotation_max);
}

TEST(HypothesisConfig, EffectiveConfigRoundTrips) {
  const SceneConfig c = load(
      "cases:\n  hypothesis:\n    occlusion: {translation: [0.005, 0.0125], rotation: [0, 0.1]}\n");
  const SceneConfig again = parse_scene_config(to_yaml(c), "round trip");
  for (int k = 0; k < 4; ++k) {
    const auto& a = c.render.sample.cases.hypothesis[k];
    const auto& b = again.render.sample.cases.hypothesis[k];
    EXPECT_DOUBLE_EQ(a.translation_min, b.translation_min) << k;
    EXPECT_DOUBLE_EQ(a.translation_max, b.translation_max) << k;
    EXPECT_DOUBLE_EQ(a.rotation_min, b.rotation_min) << k;
    EXPECT_DOUBLE_EQ(a.rotation_max, b.rotation_max) << k;
  }
  EXPECT_EQ(to_yaml(again), to_yaml(c));
}

TEST(HypothesisConfig, BadRangesNameTheirKey) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"noise: {translation: [0.03, 0.01]}", "cases.hypothesis.noise.translation"},
      {"none: {translation: [-0.01, 0.01]}", "cases.hypothesis.none.translation"},
      {"none: {translation: [0, 2]}", "cases.hypothesis.none.translation"},
      {"occlusion: {rotation: [0, 4]}", "cases.hypothesis.occlusion.rotation"},
      {"bad_init: {rotation: [0.5]}", "cases.hypothesis.bad_init.rotation"},
      {"bad_init: {rotation: [0.5, 1, 2]}", "cases.hypothesis.bad_init.rotation"},
      {"noise: {rotation: [0, .nan]}", "cases.hypothesis.noise.rotation"},
      {"noise: {translation: [0, far]}", "cases.hypothesis.noise.translation"},
      {"noise: {offset: [0, 1]}", "cases.hypothesis.noise.offset"},
      {"sensor_noise: {translation: [0, 0.01]}", "cases.hypothesis.sensor_noise"},
  };
  for (const auto& [yaml, key] : cases) {
    std::string error;
    load("cases:\n  hypothesis:\n    " + yaml + "\n", &error);
    EXPECT_NE(error.find(key), std::string::npos) << yaml << " -> " << error;
  }
}

TEST(HypothesisConfig, TheOldSingleRangeKeysPointToTheNewOnes) {
  for (const char* old : {"nominal_translation: 0.01", "bad_init_rotation_max: 3"}) {
    std::string error;
    load(std::string("cases:\n  ") + old + "\n", &error);
    EXPECT_NE(error.find("cases.hypothesis"), std::string::npos) << error;
  }
}

TEST(HypothesisConfig, TheNearBenchmarkHasTheNearProtocolAndTheDefaultNone) {
  const std::string dir = std::string(POSETRIAGE_SOURCE_DIR) + "/configs/";
  const BenchmarkConfig near = load_benchmark_config(dir + "benchmark_near.yaml");
  ASSERT_TRUE(near.hypothesis.has_value());
  const auto expected = sim::near_hypothesis_offsets();
  for (int k = 0; k < 4; ++k) {
    EXPECT_DOUBLE_EQ((*near.hypothesis)[k].translation_min, expected[k].translation_min) << k;
    EXPECT_DOUBLE_EQ((*near.hypothesis)[k].translation_max, expected[k].translation_max) << k;
    EXPECT_DOUBLE_EQ((*near.hypothesis)[k].rotation_min, expected[k].rotation_min) << k;
    EXPECT_DOUBLE_EQ((*near.hypothesis)[k].rotation_max, expected[k].rotation_max) << k;
  }
  // Everything else is the default benchmark's.
  const BenchmarkConfig wide = load_benchmark_config(dir + "benchmark.yaml");
  EXPECT_FALSE(wide.hypothesis.has_value());
  EXPECT_EQ(near.seed, wide.seed);
  EXPECT_EQ(near.objects, wide.objects);
  EXPECT_EQ(near.methods, wide.methods);
  EXPECT_EQ(near.scene_config, wide.scene_config);
}

TEST(HypothesisConfig, ABadBenchmarkRangeNamesItsKey) {
  try {
    parse_benchmark_config("scenes:\n  hypothesis:\n    noise: {rotation: [1, 0.5]}\n", "b.yaml");
    FAIL() << "an inverted range was accepted";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scenes.hypothesis.noise.rotation"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace posetriage::experiments::config
