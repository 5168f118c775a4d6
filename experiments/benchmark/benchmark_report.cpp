// results.json, report.md, the plots and the per-scene CSV of a benchmark run.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numeric>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "experiments/benchmark/benchmark.hpp"
#include "experiments/io/plot.hpp"
#include "experiments/io/statistics.hpp"
#include "experiments/revision.hpp"

namespace posetriage::experiments::benchmark {

namespace {

// "compute" is the whole estimate without the robot's camera moves and captures.
// "crop" is the target cloud made from the frame, once per scene, counted for every method that
// looks at it.
constexpr const char* kStages[] = {"crop",     "estimate",     "metrics", "detect",  "attribute",
                                   "mitigate", "registration", "robot",   "compute", "total"};

double stage_ms(const MethodOutcome& m, const std::string& stage) {
  if (stage == "crop") return m.stages.crop;
  if (stage == "estimate") return m.stages.estimate;
  if (stage == "metrics") return m.stages.metrics;
  if (stage == "detect") return m.stages.detect;
  if (stage == "attribute") return m.stages.attribute;
  if (stage == "mitigate") return m.stages.mitigate;
  if (stage == "registration") return m.stages.registration;
  if (stage == "robot") return m.stages.robot;
  if (stage == "compute") return m.ms - m.stages.robot;
  return m.ms;
}

double p95(const std::vector<double>& v) { return io::quantile(v, 0.95); }

std::string pct(double share) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f %%", 100.0 * share);
  return text;
}

std::string num(double v, const char* format = "%.2f") {
  char text[32];
  std::snprintf(text, sizeof(text), format, v);
  return text;
}

// The scenes of one case (all cases for "overall").
std::vector<const SceneOutcome*> scenes_of(const BenchmarkRun& run, const std::string& c) {
  std::vector<const SceneOutcome*> out;
  for (const SceneOutcome& s : run.scenes) {
    if (c == "overall" || core::to_string(s.error_case) == c) out.push_back(&s);
  }
  return out;
}

std::vector<std::string> case_keys(const BenchmarkRun& run) {
  std::vector<std::string> keys;
  for (const core::ErrorCase c : run.config.cases) keys.push_back(core::to_string(c));
  keys.push_back("overall");
  return keys;
}

const char* goal_of(const std::string& c) {
  if (c == "none") return ">= 97 %";
  if (c == "overall") return "";
  return ">= 90 %";
}

// success.png: grasp success (ADD-S success without grasps) per case per method.
void write_success_plot(const std::string& path, const BenchmarkRun& run,
                        const nlohmann::json& results) {
  io::BarChart chart;
  const std::string key = run.config.grasp ? "grasp_success" : "adds_success";
  chart.title = run.config.grasp ? "Grasp success per error case" : "ADD-S success per error case";
  chart.y_label = "success (%)";
  chart.groups = case_keys(run);
  chart.y_min = 0.0;
  chart.y_max = 100.0;
  chart.value_format = "%.0f";
  for (const config::Method m : run.config.methods) {
    chart.series.push_back(to_string(m));
    std::vector<double> v;
    for (const std::string& c : chart.groups)
      v.push_back(100.0 * results["by_method"][to_string(m)]["cases"][c][key].get<double>());
    chart.values.push_back(v);
  }
  io::write_bar_chart(path, chart);
}

// latency.png: mean ms per stage per method (log axis), the p95 as a whisker; a stage a method
// does not run has no bar.
void write_latency_plot(const std::string& path, const BenchmarkRun& run,
                        const nlohmann::json& results) {
  io::BarChart chart;
  chart.title = "Time per stage (mean, whisker: p95)";
  chart.y_label = "ms";
  chart.log_y = true;
  chart.value_format = "%.2g";
  for (const char* stage : kStages) chart.groups.push_back(stage);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const config::Method m : run.config.methods) {
    chart.series.push_back(to_string(m));
    std::vector<double> mean, p95;
    for (const char* stage : kStages) {
      const nlohmann::json& v = results["by_method"][to_string(m)]["latency_ms"][stage];
      const double a = v["mean"].get<double>(), b = v["p95"].get<double>();
      mean.push_back(a > 0.0 ? a : nan);
      p95.push_back(a > 0.0 && b > 0.0 ? b : nan);
    }
    chart.values.push_back(mean);
    chart.whiskers.push_back(p95);
  }
  io::write_bar_chart(path, chart);
}

}  // namespace

nlohmann::json benchmark_results(const BenchmarkRun& run) {
  const config::BenchmarkConfig& config = run.config;
  nlohmann::json j;
  j["revision"] = kGitRevision;
  j["backend"] = run.backend;
  j["threads"] = core::parallel_threads();  // of the estimate's parallel sections
  j["seconds"] = run.seconds;
  j["objects"] = config.objects;
  j["adds_threshold"] = config.adds_threshold;
  j["auc_max"] = config.auc_max;
  j["grasps"] = config.grasp;
  j["models"] = {{"detector", run.detector_model}, {"attributor", run.attributor_model}};
  j["pipeline"] = {{"max_rounds", config.pipeline.max_rounds},
                   {"min_attribution", config.pipeline.min_attribution},
                   {"uncertain", std::string(core::pipeline::to_string(config.pipeline.uncertain))},
                   {"exhausted", std::string(core::pipeline::to_string(config.pipeline.exhausted))},
                   {"visibility",
                    {{"enabled", config.pipeline.visibility.enabled},
                     {"tolerance", config.pipeline.visibility.tolerance},
                     {"max_seen_through", config.pipeline.visibility.max_seen_through},
                     {"max_occluded", config.pipeline.visibility.max_occluded}}}};
  for (const config::Method m : config.methods) j["methods"].push_back(to_string(m));
  for (const SceneOutcome& s : run.scenes)
    j["seeds"][core::to_string(s.error_case)].push_back(s.seed);
  j["rejected_seeds"] = nlohmann::json::array();
  for (const auto& [seed, why] : run.rejected)
    j["rejected_seeds"].push_back({{"seed", seed}, {"why", why}});

  for (std::size_t k = 0; k < config.methods.size(); ++k) {
    const std::string name = to_string(config.methods[k]);
    nlohmann::json& m = j["by_method"][name];
    for (const std::string& c : case_keys(run)) {
      const std::vector<const SceneOutcome*> scenes = scenes_of(run, c);
      if (scenes.empty()) continue;
      std::size_t success = 0, within = 0, gave_up = 0;
      std::vector<double> adds, total, compute;
      for (const SceneOutcome* s : scenes) {
        const MethodOutcome& o = s->methods[k];
        success += o.success;
        within += o.adds < config.adds_threshold;
        gave_up += !o.grasped;
        adds.push_back(o.adds);
        total.push_back(o.ms);
        compute.push_back(o.ms - o.stages.robot);
      }
      const double n = static_cast<double>(scenes.size());
      m["cases"][c] = {
          {"scenes", scenes.size()},
          {"grasp_success", config.grasp ? nlohmann::json(success / n) : nlohmann::json()},
          {"adds_success", within / n},
          {"adds_auc", adds_auc(adds, config.auc_max)},
          {"gave_up", gave_up / n},
          {"ms_mean", io::mean(total)},
          {"ms_p95", p95(total)},
          {"ms_max", *std::max_element(total.begin(), total.end())},
          {"compute_ms_mean", io::mean(compute)},
          {"compute_ms_p95", p95(compute)},
          {"compute_ms_max", *std::max_element(compute.begin(), compute.end())}};
    }
    std::map<int, std::size_t> rounds;
    std::vector<double> joules;
    for (const char* stage : kStages) {
      std::vector<double> v;
      for (const SceneOutcome& s : run.scenes) v.push_back(stage_ms(s.methods[k], stage));
      m["latency_ms"][stage] = {{"mean", io::mean(v)}, {"p95", p95(v)}};
    }
    for (const SceneOutcome& s : run.scenes) {
      ++rounds[s.methods[k].rounds];
      if (std::isfinite(s.methods[k].energy_j)) joules.push_back(s.methods[k].energy_j);
    }
    for (const auto& [r, count] : rounds) m["rounds"][std::to_string(r)] = count;
    m["energy_j_mean"] = joules.empty() ? nlohmann::json() : nlohmann::json(io::mean(joules));
  }

  // The loop's own decisions: the detector on the plain-ICP estimate against that estimate's
  // grasp (or ADD-S without grasps), and the first attribution of every rejected scene.
  const auto loop =
      std::find(config.methods.begin(), config.methods.end(), config::Method::posetriage);
  const auto icp = std::find(config.methods.begin(), config.methods.end(), config::Method::icp);
  if (loop != config.methods.end() && icp != config.methods.end()) {
    const std::size_t kl = static_cast<std::size_t>(loop - config.methods.begin());
    const std::size_t ki = static_cast<std::size_t>(icp - config.methods.begin());
    std::vector<std::vector<std::size_t>> detector(2, std::vector<std::size_t>(2, 0));
    std::vector<std::vector<std::size_t>> attributor(4, std::vector<std::size_t>(4, 0));
    for (const SceneOutcome& s : run.scenes) {
      const MethodOutcome& l = s.methods[kl];
      const bool truth =
          config.grasp ? s.methods[ki].success : s.methods[ki].adds < config.adds_threshold;
      ++detector[truth ? 1 : 0][l.first_accepted ? 1 : 0];
      if (!l.first_accepted && !l.attributed.empty()) {
        ++attributor[static_cast<std::size_t>(s.error_case)]
                    [static_cast<std::size_t>(l.attributed.front())];
      }
    }
    j["detector_confusion"] = {
        {"rows", "truth: the plain-ICP estimate's " +
                     std::string(config.grasp ? "grasp" : "ADD-S") + " failed / succeeded"},
        {"columns", "the detector rejected / accepted it"},
        {"matrix", detector}};
    j["attributor_confusion"] = {
        {"rows", "the scene's error case: none, noise, bad_init, occlusion"},
        {"columns", "the first attribution of a rejected estimate"},
        {"matrix", attributor}};
  }
  j["energy"] = {{"available", run.energy_available}, {"source", run.energy}};
  return j;
}

std::string benchmark_markdown(const BenchmarkRun& run, const nlohmann::json& results) {
  const config::BenchmarkConfig& config = run.config;
  const std::vector<std::string> cases = case_keys(run);
  std::string md = "# posetriage benchmark\n\nrevision " + std::string(kGitRevision) +
                   ", backend " + run.backend + ", " + std::to_string(run.scenes.size()) +
                   " scenes (" + num(run.seconds / 60.0, "%.1f") + " min), objects " +
                   nlohmann::json(config.objects).dump() + "\n\n";
  const auto header = [&](bool goal) {
    std::string h = "| case | scenes |", rule = "| --- | --- |";
    for (const config::Method m : config.methods) h += " " + to_string(m) + " |", rule += " --- |";
    if (goal) h += " goal |", rule += " --- |";
    return h + "\n" + rule + "\n";
  };
  const nlohmann::json& counts = results["by_method"][to_string(config.methods.front())]["cases"];
  const auto table = [&](const std::string& title, const std::string& key, bool percent,
                         bool goals) {
    std::string t = "## " + title + "\n\n" + header(goals);
    for (const std::string& c : cases) {
      if (!counts.contains(c)) continue;
      t += "| " + c + " | " + std::to_string(counts[c]["scenes"].get<std::size_t>()) + " |";
      for (const config::Method m : config.methods) {
        const nlohmann::json& v = results["by_method"][to_string(m)]["cases"][c][key];
        t += " " +
             (v.is_null() ? std::string("—")
              : percent   ? pct(v.get<double>())
                          : num(v.get<double>(), "%.3f")) +
             " |";
      }
      if (goals) t += std::string(" ") + goal_of(c) + " |";
      t += "\n";
    }
    return t + "\n";
  };
  if (config.grasp) md += table("Grasp success (Table III layout)", "grasp_success", true, true);
  md += table("ADD-S < " + num(100.0 * config.adds_threshold, "%.0f") + " cm", "adds_success", true,
              !config.grasp);
  md += table("ADD-S AUC (0-" + num(100.0 * config.auc_max, "%.0f") + " cm)", "adds_auc", false,
              false);
  md += table("Gave up (no grasp)", "gave_up", true, false);

  const auto time_table = [&](const std::string& title, const std::string& prefix) {
    std::string t = "## " + title + "\n\nmean / p95 / max\n\n" + header(false);
    for (const std::string& c : cases) {
      if (!counts.contains(c)) continue;
      t += "| " + c + " | " + std::to_string(counts[c]["scenes"].get<std::size_t>()) + " |";
      for (const config::Method m : config.methods) {
        const nlohmann::json& v = results["by_method"][to_string(m)]["cases"][c];
        t += " " + num(v[prefix + "_mean"].get<double>(), "%.1f") + " / " +
             num(v[prefix + "_p95"].get<double>(), "%.1f") + " / " +
             num(v[prefix + "_max"].get<double>(), "%.0f") + " |";
      }
      t += "\n";
    }
    return t + "\n";
  };
  md += time_table(std::string("Computation per estimate, ms (") +
                       (results.value("threads", 1) == 1
                            ? "one thread"
                            : "two threads: the crop, ICP's passes and the metrics are split") +
                       "; without the robot's camera moves and captures)",
                   "compute_ms");
  md += time_table(
      "Wall time per estimate, ms (with the camera moves and captures of next-best-view: simulated "
      "physics and "
      "rendering)",
      "ms");
  md += "Per stage over all scenes, ms (mean / p95):\n\n| method |";
  std::string rule = "| --- |";
  for (const char* stage : kStages) md += std::string(" ") + stage + " |", rule += " --- |";
  md += "\n" + rule + "\n";
  for (const config::Method m : config.methods) {
    md += "| " + to_string(m) + " |";
    for (const char* stage : kStages) {
      const nlohmann::json& v = results["by_method"][to_string(m)]["latency_ms"][stage];
      md += " " + num(v["mean"].get<double>(), "%.2f") + " / " +
            num(v["p95"].get<double>(), "%.2f") + " |";
    }
    md += "\n";
  }
  md +=
      "\ncrop: the target cloud made from the frame once per scene (the region crop, isolated "
      "returns dropped, farthest point sampling), counted for every method that looks at the "
      "scene; compute and total include it.\n";
  md += "\n## Mitigation rounds\n\n| method | rounds: scenes |\n| --- | --- |\n";
  for (const config::Method m : config.methods) {
    md +=
        "| " + to_string(m) + " | " + results["by_method"][to_string(m)]["rounds"].dump() + " |\n";
  }
  if (results.contains("detector_confusion")) {
    const auto& d = results["detector_confusion"]["matrix"];
    md += "\n## The loop's decisions\n\nDetector on the plain-ICP estimate (rows: its " +
          std::string(config.grasp ? "grasp" : "ADD-S") +
          " failed / succeeded; columns: rejected / accepted):\n\n"
          "| truth | rejected | accepted |\n| --- | --- | --- |\n"
          "| failed | " +
          d[0][0].dump() + " | " + d[0][1].dump() + " |\n| succeeded | " + d[1][0].dump() + " | " +
          d[1][1].dump() +
          " |\n\nFirst attribution of the rejected estimates (rows: the scene's case):\n\n"
          "| case | none | noise | bad_init | occlusion |\n| --- | --- | --- | --- | --- |\n";
    const auto& a = results["attributor_confusion"]["matrix"];
    for (int c = 0; c < 4; ++c) {
      md += "| " + core::to_string(static_cast<core::ErrorCase>(c)) + " |";
      for (int p = 0; p < 4; ++p) md += " " + a[c][p].dump() + " |";
      md += "\n";
    }
  }
  md += "\n## Energy\n\n" + run.energy + "\n";
  md += "\n## Setup\n\n- models: detector " + run.detector_model + "; attributor " +
        run.attributor_model + "\n- pipeline: " + results["pipeline"].dump() +
        "\n- seeds: scene j of case c has seed " + std::to_string(config.seed) +
        " + 10000 c + j (c: none 0, noise 1, bad_init 2, occlusion 3); " +
        std::to_string(run.rejected.size()) +
        " seeds could not be built and were replaced by the next (results.json lists them)\n"
        "- files: results.json, scenes.csv (one row per scene and method), traces.jsonl "
        "(posetriage's trace per scene), "
        "success.png, latency.png, config/\n";
  return md;
}

void write_benchmark_report(const BenchmarkRun& run, const std::string& out_dir,
                            const std::vector<std::pair<std::string, std::string>>& configs) {
  namespace fs = std::filesystem;
  const fs::path partial = out_dir;
  fs::create_directories(partial / "config");
  const nlohmann::json results = benchmark_results(run);
  const auto write = [&](const fs::path& path, const std::string& text) {
    std::ofstream file(path);
    file << text;
    if (!file) throw core::InputError(path.string(), "cannot be written");
  };
  write(partial / "results.json", results.dump(2) + "\n");
  write(partial / "report.md", benchmark_markdown(run, results));
  std::string csv =
      "case,index,seed,object,crop_points,target_points,adds_hypothesis,method,grasped,success,"
      "outcome,adds,ms,crop_ms,"
      "estimate_ms,metrics_ms,detect_ms,attribute_ms,mitigate_ms,rounds,evaluations,views,first_"
      "accepted,"
      "attributed,energy_j,reason\n";
  std::string traces;
  for (const SceneOutcome& s : run.scenes) {
    for (const MethodOutcome& m : s.methods) {
      std::string attributed;
      for (const core::ErrorCase c : m.attributed)
        attributed += (attributed.empty() ? "" : "+") + core::to_string(c);
      std::string reason = m.reason;
      std::replace(reason.begin(), reason.end(), ',', ';');
      char row[512];
      std::snprintf(
          row, sizeof(row),
          "%s,%d,%llu,%s,%zu,%zu,%.6f,%s,%d,%d,%s,%.6f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%d,%"
          "d,%d,%d,%s,",
          core::to_string(s.error_case).c_str(), s.index, static_cast<unsigned long long>(s.seed),
          s.object.c_str(), s.crop_points, s.target_points, s.adds_hypothesis,
          to_string(m.method).c_str(), m.grasped, m.success, m.outcome.c_str(), m.adds, m.ms,
          m.stages.crop, m.stages.estimate, m.stages.metrics, m.stages.detect, m.stages.attribute,
          m.stages.mitigate, m.rounds, m.evaluations, m.views, m.first_accepted,
          attributed.c_str());
      csv += row + (std::isfinite(m.energy_j) ? num(m.energy_j, "%.4f") : std::string()) + "," +
             reason + "\n";
    }
    if (!s.trace.is_null()) {
      traces += nlohmann::json({{"case", core::to_string(s.error_case)},
                                {"seed", s.seed},
                                {"object", s.object},
                                {"trace", s.trace}})
                    .dump() +
                "\n";
    }
  }
  write(partial / "scenes.csv", csv);
  write_success_plot((partial / "success.png").string(), run, results);
  write_latency_plot((partial / "latency.png").string(), run, results);
  write(partial / "traces.jsonl", traces);
  for (const auto& [name, text] : configs) write(partial / "config" / name, text);
}

}  // namespace posetriage::experiments::benchmark
