// posetriage benchmark and demo: a small benchmark end to end with every table and file, its
// config's bad input, the ADD-S AUC and the energy meter.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "experiments/benchmark/benchmark.hpp"
#include "experiments/benchmark/energy.hpp"
#include "experiments/config/benchmark_config.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::experiments {
namespace {

using testing::TempDir;
namespace fs = std::filesystem;

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The binary run from the source folder (the configs' relative paths point there).
std::pair<int, std::string> run_binary(const std::string& args, const TempDir& dir,
                                       std::string* err = nullptr) {
  const std::string command = "cd " + std::string(POSETRIAGE_SOURCE_DIR) + " && " +
                              std::string(POSETRIAGE_BINARY) + " " + args + " > " +
                              dir.file("out") + " 2> " + dir.file("err");
  const int status = std::system(command.c_str());
  if (err != nullptr) *err = read_file(dir.file("err"));
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_file(dir.file("out"))};
}

TEST(Benchmark, TheDemoRunsEveryMethodOnEveryCaseAndWritesEveryTableAndFile) {
  TempDir dir;
  std::string err;
  const auto [code, out] =
      run_binary("demo --scenes 1 --quiet --out " + dir.file("demo"), dir, &err);
  ASSERT_EQ(code, 0) << err;
  const std::vector<std::string> methods{"hypothesis",          "icp",    "posetriage",
                                         "global_registration", "oracle", "always_mitigate"};
  const std::vector<std::string> cases{"none", "bad_init", "noise", "occlusion", "overall"};
  // The tables, printed and in report.md.
  const std::string report = read_file(dir.file("demo/report.md"));
  for (const std::string& text : {out, report}) {
    for (const char* heading :
         {"## Grasp success (Table III layout)", "## ADD-S < 1 cm", "## ADD-S AUC", "## Gave up",
          "## Computation per estimate", "## Wall time per estimate", "## Mitigation rounds",
          "Detector on the plain-ICP estimate", "First attribution of the rejected", "## Energy",
          "## Setup"}) {
      EXPECT_NE(text.find(heading), std::string::npos) << heading;
    }
    for (const std::string& m : methods) EXPECT_NE(text.find(m), std::string::npos) << m;
  }
  // results.json: every method and case with its figures in range, the seeds written.
  const nlohmann::json r = nlohmann::json::parse(read_file(dir.file("demo/results.json")));
  // The thread count the timings were taken with, and the computation table says it.
  EXPECT_EQ(r["threads"].get<int>(), core::parallel_threads());
  EXPECT_NE(report.find(core::parallel_threads() == 1 ? "(one thread;" : "(two threads:"),
            std::string::npos);
  for (const std::string& m : methods) {
    for (const std::string& c : cases) {
      const nlohmann::json& v = r["by_method"][m]["cases"][c];
      ASSERT_TRUE(v.is_object()) << m << " " << c;
      for (const char* key : {"grasp_success", "adds_success", "adds_auc", "gave_up"}) {
        EXPECT_GE(v[key].get<double>(), 0.0) << m << " " << c << " " << key;
        EXPECT_LE(v[key].get<double>(), 1.0) << m << " " << c << " " << key;
      }
      EXPECT_EQ(v["scenes"].get<int>(), c == "overall" ? 4 : 1);
    }
    // The stages add up to no more than the whole, and the computation to no more than the wall
    // time.
    const nlohmann::json& t = r["by_method"][m]["latency_ms"];
    double parts = 0.0;
    for (const char* stage :
         {"crop", "estimate", "metrics", "detect", "attribute", "mitigate", "registration"}) {
      EXPECT_GE(t[stage]["mean"].get<double>(), 0.0) << m << " " << stage;
      parts += t[stage]["mean"].get<double>();
    }
    EXPECT_LE(parts, t["total"]["mean"].get<double>() * 1.0001) << m;
    EXPECT_LE(t["compute"]["mean"].get<double>(), t["total"]["mean"].get<double>() * 1.0001) << m;
  }
  EXPECT_GT(r["by_method"]["icp"]["latency_ms"]["estimate"]["mean"].get<double>(), 0.0);
  // Every method that looks at the scene pays for the target cloud, the same for each; the
  // hypothesis does not look.
  const double crop = r["by_method"]["icp"]["latency_ms"]["crop"]["mean"].get<double>();
  EXPECT_GT(crop, 0.0);
  for (const std::string& m : methods) {
    EXPECT_EQ(r["by_method"][m]["latency_ms"]["crop"]["mean"].get<double>(),
              m == "hypothesis" ? 0.0 : crop)
        << m;
  }
  EXPECT_EQ(r["by_method"]["icp"]["latency_ms"]["mitigate"]["mean"].get<double>(), 0.0);
  EXPECT_GT(
      r["by_method"]["global_registration"]["latency_ms"]["registration"]["mean"].get<double>(),
      0.0);
  for (const char* c : {"none", "noise", "bad_init", "occlusion"})
    EXPECT_EQ(r["seeds"][c].size(), 1u) << c;
  EXPECT_EQ(r["seeds"]["none"][0].get<std::uint64_t>(), 90000u);
  EXPECT_EQ(r["seeds"]["bad_init"][0].get<std::uint64_t>(), 110000u);
  // The detector's confusion counts every scene once; the loop mitigated the bad start.
  std::size_t judged = 0;
  for (const auto& row : r["detector_confusion"]["matrix"]) {
    for (const auto& n : row) judged += n.get<std::size_t>();
  }
  EXPECT_EQ(judged, 4u);
  EXPECT_EQ(r["by_method"]["icp"]["cases"]["bad_init"]["adds_success"].get<double>(), 0.0);
  EXPECT_EQ(r["by_method"]["oracle"]["cases"]["bad_init"]["adds_success"].get<double>(), 1.0);
  EXPECT_EQ(r["by_method"]["always_mitigate"]["rounds"]["3"].get<int>(), 4)
      << "every mitigation on every scene";
  // One CSV row per scene and method; one trace per scene, each stage recorded.
  const std::string csv = read_file(dir.file("demo/scenes.csv"));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 4 * 6);
  // The hypothesis method grasps exactly at the hypothesis: its ADD-S is the hypothesis's.
  {
    std::istringstream rows(csv);
    std::string row;
    std::getline(rows, row);  // the header
    int hypothesis_rows = 0;
    while (std::getline(rows, row)) {
      std::vector<std::string> cells;
      std::stringstream cell_stream(row);
      for (std::string cell; std::getline(cell_stream, cell, ',');) cells.push_back(cell);
      ASSERT_GT(cells.size(), 11u) << row;
      if (cells[7] != "hypothesis") continue;
      ++hypothesis_rows;
      EXPECT_EQ(cells[11], cells[6]) << row;  // adds == adds_hypothesis
      EXPECT_EQ(cells[8], "1") << row;        // grasped, always
    }
    EXPECT_EQ(hypothesis_rows, 4);
  }
  std::ifstream traces(dir.file("demo/traces.jsonl"));
  std::string line;
  int n = 0;
  while (std::getline(traces, line)) {
    const nlohmann::json t = nlohmann::json::parse(line);
    const nlohmann::json& stages = t["trace"]["stages"];
    ASSERT_GE(stages.size(), 3u);
    EXPECT_EQ(stages.front()["stage"], "estimate");
    EXPECT_EQ(stages[1]["stage"], "detect");
    EXPECT_EQ(stages.back()["stage"], "decide");
    if (stages[1]["decision"] == "reject") {
      EXPECT_EQ(stages[2]["stage"], "attribute") << line;
      EXPECT_EQ(stages[3]["stage"], "mitigate") << line;
    }
    for (const auto& s : stages) EXPECT_GE(s["ms"].get<double>(), 0.0);
    ++n;
  }
  EXPECT_EQ(n, 4);
  // The plots are PNGs; the configs used are kept.
  for (const char* png : {"success.png", "latency.png"}) {
    const std::string bytes = read_file(dir.file(std::string("demo/") + png));
    ASSERT_GT(bytes.size(), 8u) << png;
    EXPECT_EQ(bytes.substr(1, 3), "PNG") << png;
  }
  for (const char* file : {"benchmark.yaml", "scenes.yaml", "mitigation.yaml"}) {
    EXPECT_TRUE(fs::exists(dir.file(std::string("demo/config/") + file))) << file;
  }
  EXPECT_FALSE(fs::exists(dir.file("demo.partial")));
}

TEST(Benchmark, BadInputExitsTwoWithOneMessageAndNoReport) {
  TempDir dir;
  testing::write_text(dir.file("unknown_object.yaml"), "scenes:\n  objects: [teapot]\n");
  testing::write_text(dir.file("missing_model.yaml"), "models:\n  detector: nowhere.pt\n");
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {"benchmark --config " + dir.file("absent.yaml"), "absent.yaml"},
           {"benchmark --config configs/benchmark.yaml --backend tcp",
            "--backend: must be sim or remote"},
           {"benchmark --config configs/benchmark.yaml --scenes -1", "--scenes"},
           {"benchmark --config " + dir.file("unknown_object.yaml"), "teapot"},
           {"benchmark --config " + dir.file("missing_model.yaml"), "nowhere.pt"}}) {
    std::string err;
    const auto [code, out] = run_binary(args + " --quiet --out " + dir.file("report"), dir, &err);
    EXPECT_EQ(code, 2) << args << ": " << err;
    EXPECT_EQ(err.rfind("posetriage: error: ", 0), 0u) << args << ": " << err;
    EXPECT_NE(err.find(message), std::string::npos) << args << ": " << err;
    EXPECT_FALSE(fs::exists(dir.file("report"))) << args;
    EXPECT_FALSE(fs::exists(dir.file("report.partial"))) << args;
  }
}

TEST(BenchmarkConfig, ReadsEveryKeyAndNamesTheBadOne) {
  const config::BenchmarkConfig d = config::parse_benchmark_config("", "empty");
  EXPECT_EQ(d.per_case, 100);
  EXPECT_EQ(d.methods.size(), 6u);
  EXPECT_EQ(d.cases.size(), 4u);
  EXPECT_EQ(d.scene_seed(core::ErrorCase::occlusion, 7), 90000u + 30007u);
  const config::BenchmarkConfig c = config::parse_benchmark_config(
      "scenes:\n  per_case: 5\n  cases: [noise]\n  objects: [foam_brick]\n  seed: 7\nmethods: "
      "[oracle, icp]\n"
      "pipeline:\n  max_rounds: 3\n  min_attribution: 0.6\n  uncertain: give_up\n  exhausted: "
      "give_up\n  visibility: {enabled: false, tolerance: 0.02, max_seen_through: 0.25, "
      "max_occluded: 0.3}\n"
      "global_registration:\n  voxel_size: 0.008\n  max_iterations: 500\nscoring:\n  grasp: "
      "false\n",
      "text");
  EXPECT_EQ(c.per_case, 5);
  EXPECT_EQ(c.cases, (std::vector<core::ErrorCase>{core::ErrorCase::noise}));
  EXPECT_EQ(c.objects, (std::vector<std::string>{"foam_brick"}));
  EXPECT_EQ(c.methods, (std::vector<config::Method>{config::Method::oracle, config::Method::icp}));
  EXPECT_EQ(c.pipeline.max_rounds, 3);
  EXPECT_EQ(c.pipeline.uncertain, core::pipeline::UncertainPolicy::give_up);
  EXPECT_EQ(c.pipeline.exhausted, core::pipeline::ExhaustedPolicy::give_up);
  EXPECT_FALSE(c.pipeline.visibility.enabled);
  EXPECT_DOUBLE_EQ(c.pipeline.visibility.tolerance, 0.02);
  EXPECT_DOUBLE_EQ(c.pipeline.visibility.max_occluded, 0.3);
  EXPECT_DOUBLE_EQ(c.pipeline.visibility.max_seen_through, 0.25);
  EXPECT_TRUE(d.pipeline.visibility.enabled);
  EXPECT_DOUBLE_EQ(d.pipeline.visibility.max_occluded, 0.12);
  EXPECT_DOUBLE_EQ(c.global_registration.voxel_size, 0.008);
  EXPECT_EQ(c.global_registration.max_iterations, 500);
  EXPECT_FALSE(c.grasp);
  for (const auto& [yaml, key] : std::vector<std::pair<std::string, std::string>>{
           {"scenes:\n  per_case: 0\n", "scenes.per_case"},
           {"scenes:\n  cases: [blur]\n", "scenes.cases"},
           {"scenes:\n  cases: [noise, noise]\n", "scenes.cases"},
           {"scenes:\n  objects: [a, a]\n", "scenes.objects"},
           {"scenes:\n  objects: []\n", "scenes.objects"},
           {"methods: [icp, magic]\n", "methods"},
           {"methods: [icp, icp]\n", "methods"},
           {"pipeline:\n  max_rounds: -1\n", "pipeline.max_rounds"},
           {"pipeline:\n  min_attribution: 2\n", "pipeline.min_attribution"},
           {"pipeline:\n  uncertain: maybe\n", "pipeline.uncertain"},
           {"pipeline:\n  exhausted: retry\n", "pipeline.exhausted"},
           {"pipeline:\n  visibility: {tolerance: 0}\n", "pipeline.visibility.tolerance"},
           {"pipeline:\n  visibility: {max_seen_through: -0.1}\n",
            "pipeline.visibility.max_seen_through"},
           {"pipeline:\n  visibility: {enabled: maybe}\n", "pipeline.visibility.enabled"},
           {"pipeline:\n  visibility: {max_occluded: 2}\n", "pipeline.visibility.max_occluded"},
           {"pipeline:\n  visibility: {tolerence: 0.01}\n", "pipeline.visibility.tolerence"},
           {"global_registration:\n  feature_radius: -1\n", "global_registration.feature_radius"},
           {"models:\n  detector_threshold: 1.5\n", "models.detector_threshold"},
           {"scoring:\n  auc_max: 0\n", "scoring.auc_max"},
           {"scoring:\n  adds_treshold: 0.01\n", "scoring.adds_treshold"},
           {"method: [icp]\n", "method"}}) {
    try {
      config::parse_benchmark_config(yaml, "bench.yaml");
      ADD_FAILURE() << yaml << " was accepted";
    } catch (const core::InputError& e) {
      EXPECT_EQ(e.where(), "bench.yaml") << yaml;
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << yaml << ": " << e.what();
    }
  }
}

TEST(AddsAuc, KnownAnswers) {
  EXPECT_DOUBLE_EQ(benchmark::adds_auc({0.0, 0.0}, 0.1), 1.0);
  EXPECT_DOUBLE_EQ(benchmark::adds_auc({0.1, 0.5}, 0.1), 0.0);
  EXPECT_DOUBLE_EQ(benchmark::adds_auc({0.05}, 0.1), 0.5);
  EXPECT_DOUBLE_EQ(benchmark::adds_auc({0.0, 0.2}, 0.1), 0.5);
  EXPECT_NEAR(benchmark::adds_auc({0.025, 0.075}, 0.1), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(benchmark::adds_auc({std::nan("")}, 0.1),
                   0.0);  // a failed estimate scores nothing
  EXPECT_DOUBLE_EQ(benchmark::adds_auc({}, 0.1), 0.0);
  // A smaller error never lowers the area.
  for (double e = 0.0; e < 0.12; e += 0.01)
    EXPECT_GE(benchmark::adds_auc({e}, 0.1), benchmark::adds_auc({e + 0.005}, 0.1));
}

TEST(EnergyMeter, ReadsPackageDomainsAcrossAWrapAndSaysWhenAbsent) {
  TempDir dir;
  const fs::path root = dir.path() / "powercap";
  fs::create_directories(root / "intel-rapl:0");
  fs::create_directories(root /
                         "intel-rapl:0:0");  // a sub-domain: part of package 0, not added again
  const auto set = [&](const std::string& domain, double uj) {
    testing::write_text((root / domain / "energy_uj").string(),
                        std::to_string(static_cast<long long>(uj)) + "\n");
    testing::write_text((root / domain / "max_energy_range_uj").string(), "10000000\n");
  };
  set("intel-rapl:0", 9'000'000);
  set("intel-rapl:0:0", 5'000'000);
  const benchmark::EnergyMeter meter(root.string());
  ASSERT_TRUE(meter.available()) << meter.description();
  const double before = meter.read();
  set("intel-rapl:0", 9'500'000);
  set("intel-rapl:0:0", 9'000'000);
  EXPECT_NEAR(meter.read() - before, 0.5, 1e-9);
  set("intel-rapl:0", 1'000'000);  // wrapped at 10 J: 0.5 J to the top, then 1 J
  EXPECT_NEAR(meter.read() - before, 2.0, 1e-9);
  const benchmark::EnergyMeter absent((dir.path() / "none").string());
  EXPECT_FALSE(absent.available());
  EXPECT_NE(absent.description().find("not available"), std::string::npos);
  fs::create_directories(dir.path() / "empty");
  EXPECT_FALSE(benchmark::EnergyMeter((dir.path() / "empty").string()).available());
}

}  // namespace
}  // namespace posetriage::experiments
