// posetriage icp-baseline: how often plain ICP succeeds on simulated scenes of each error case.

#include <chrono>
#include <cstdio>
#include <iostream>

#include "core/error.hpp"
#include "core/geometry/sampling.hpp"
#include "core/metrics/pose_error.hpp"
#include "core/registration/icp.hpp"
#include "experiments/commands/commands.hpp"
#include "experiments/config/render_config.hpp"
#include "experiments/revision.hpp"
#include "sim/sample.hpp"

namespace posetriage::experiments::commands {

namespace {

struct BaselineOptions {
  std::string config;
  std::string error_case = "all";
  int scenes = 200;
  std::uint64_t seed = 1;
  double threshold = 0.01;
};

int run_baseline(const BaselineOptions& options) {
  const config::RenderConfig config =
      options.config.empty() ? config::RenderConfig{} : config::load_render_config(options.config);
  std::vector<sim::ErrorCase> cases;
  if (options.error_case == "all") {
    cases = {sim::ErrorCase::none, sim::ErrorCase::noise, sim::ErrorCase::bad_init,
             sim::ErrorCase::occlusion};
  } else if (const auto c = sim::error_case_from_string(options.error_case)) {
    cases = {*c};
  } else {
    throw core::InputError("--case", "must be all, none, noise, bad_init or occlusion, got '" +
                                         options.error_case + "'");
  }
  if (options.scenes < 1) throw core::InputError("--scenes", "must be >= 1");
  const scenes::ObjectCatalog catalog = config::load_catalog(config);
  const scenes::ObjectSpec& target = catalog.find(config.sample.scene.target);

  // The model as ICP sees it; ADD-S is measured against a dense sample of the same surface.
  const core::geometry::TriangleMesh mesh = scenes::surface_mesh(target);
  const core::registration::ModelIndex index(core::geometry::sample_surface(mesh, 2048, 1).points);
  const std::vector<Eigen::Vector3d> dense = core::geometry::sample_surface(mesh, 20000, 2).points;

  std::printf(
      "posetriage icp-baseline (revision %s): target %s, %d scenes per case, seed %llu, "
      "success = ADD-S < %.1f cm\n%s",
      kGitRevision, target.name.c_str(), options.scenes,
      static_cast<unsigned long long>(options.seed), options.threshold * 100,
      config::to_yaml(config).c_str());
  std::printf(
      "| case | scenes | ICP success | mean ADD-S | mean visible | render ms | sensor ms |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- |\n");
  for (sim::ErrorCase c : cases) {
    int good = 0;
    double adds_sum = 0.0, visible = 0.0, render = 0.0, sensor = 0.0;
    for (int i = 0; i < options.scenes; ++i) {
      const sim::Sample s =
          sim::make_sample(catalog, config.sample, c, options.seed, static_cast<std::uint64_t>(i));
      const core::registration::IcpResult r =
          core::registration::icp(index, s.target, s.T_cam_object_init);
      const double e = core::metrics::adds_error(dense, r.T_scene_model, s.T_cam_object);
      good += e < options.threshold;
      adds_sum += e;
      visible += s.visible_fraction;
      render += s.render_ms;
      sensor += s.sensor_ms;
    }
    const double n = options.scenes;
    std::printf("| %s | %d | %.1f %% | %.1f mm | %.2f | %.1f | %.1f |\n", sim::to_string(c).c_str(),
                options.scenes, 100.0 * good / n, 1e3 * adds_sum / n, visible / n, render / n,
                sensor / n);
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace

void add_icp_baseline_command(CLI::App& app, std::function<int()>& run) {
  auto options = std::make_shared<BaselineOptions>();
  app.add_option("--config", options->config, "render config (YAML), e.g. configs/render.yaml");
  app.add_option("--case", options->error_case, "all, none, noise, bad_init or occlusion");
  app.add_option("--scenes", options->scenes, "scenes per case")->check(whole_number(1));
  app.add_option("--seed", options->seed, "run seed")->check(whole_number(0));
  app.add_option("--threshold", options->threshold, "ADD-S success threshold, m")
      ->check(positive_number());
  app.callback([&run, options] { run = [options] { return run_baseline(*options); }; });
}

}  // namespace posetriage::experiments::commands
