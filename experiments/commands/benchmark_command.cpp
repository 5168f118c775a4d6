// posetriage benchmark: every method on the same simulated (or remote) scenes per error case,
// grasped; posetriage demo: a short one on the built-in objects with the shipped models.

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "core/error.hpp"
#include "experiments/benchmark/benchmark.hpp"
#include "experiments/commands/commands.hpp"
#include "experiments/config/benchmark_config.hpp"
#include "experiments/io/output_dir.hpp"

namespace posetriage::experiments::commands {

namespace {

struct BenchmarkCommandOptions {
  std::string config;
  benchmark::BenchmarkOptions run;
  std::string out;
  bool force = false;
  bool quiet = false;
};

std::string file_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw core::InputError(path, "cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

int benchmark(const BenchmarkCommandOptions& o) {
  const config::BenchmarkConfig config = config::load_benchmark_config(o.config);
  // The report folder is checked before any scene runs; it appears only when the report is whole.
  std::optional<io::OutputDir> out;
  if (!o.out.empty()) out.emplace(o.out, o.force);
  // The configs as they were when the run started, for the report.
  const std::vector<std::pair<std::string, std::string>> configs{
      {"benchmark.yaml", file_text(o.config)},
      {"scenes.yaml", file_text(config.scene_config)},
      {"mitigation.yaml", file_text(config.mitigation_config)}};
  benchmark::BenchmarkOptions options = o.run;
  options.progress = !o.quiet;
  const benchmark::BenchmarkRun run = benchmark::run_benchmark(config, options);
  const nlohmann::json results = benchmark::benchmark_results(run);
  std::cout << benchmark::benchmark_markdown(run, results);
  if (out) {
    benchmark::write_benchmark_report(run, out->dir().string(), configs);
    out->commit();
    std::cout << "wrote " << out->target().string() << "/\n";
  }
  return 0;
}

void add_options(CLI::App& app, BenchmarkCommandOptions& o) {
  app.add_option("--backend", o.run.backend,
                 "sim (MuJoCo in this process) or remote (a robot server)");
  app.add_option("--endpoint", o.run.endpoint,
                 "remote: the robot server (default: the scene config's robot.remote.endpoint)");
  app.add_option("--scenes", o.run.scenes,
                 "scenes per error case (default: the config's scenes.per_case)")
      ->check(whole_number(1));
  app.add_flag("--force", o.force, "replace an existing, non-empty report folder");
  app.add_flag("--quiet", o.quiet, "no progress bar");
}

}  // namespace

void add_benchmark_command(CLI::App& app, std::function<int()>& run) {
  auto o = std::make_shared<BenchmarkCommandOptions>();
  app.add_option("--config", o->config, "configs/benchmark.yaml")->required();
  app.add_option(
      "--out", o->out,
      "report folder: results.json, report.md, plots, scenes.csv, traces.jsonl, config/");
  add_options(app, *o);
  app.callback([&run, o] { run = [o] { return benchmark(*o); }; });
}

void add_demo_command(CLI::App& app, std::function<int()>& run) {
  auto o = std::make_shared<BenchmarkCommandOptions>();
  o->config = "configs/demo.yaml";
  o->out = "demo";
  app.add_option("--config", o->config, "the demo's benchmark config");
  app.add_option("--out", o->out, "report folder");
  add_options(app, *o);
  app.callback([&run, o] { run = [o] { return benchmark(*o); }; });
}

}  // namespace posetriage::experiments::commands
