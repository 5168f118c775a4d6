// posetriage generate: training datasets (BOP images + HDF5 samples); posetriage dataset
// check|merge.

#include <iostream>
#include <memory>

#include "core/error.hpp"
#include "experiments/commands/commands.hpp"
#include "experiments/config/render_config.hpp"
#include "experiments/dataset/dataset_check.hpp"
#include "experiments/dataset/generator.hpp"

namespace posetriage::experiments::commands {

namespace {

struct GenerateCommandOptions {
  std::string config;
  std::string shard = "0/1";
  dataset::GenerateOptions run;
  std::string sensor;
  bool grasp_labels = false;
  bool quiet = false;
};

// "K/M" with 0 <= K < M.
void parse_shard(const std::string& text, dataset::GenerateOptions& options) {
  const auto slash = text.find('/');
  try {
    std::size_t used_k = 0, used_m = 0;
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    options.shard = std::stoi(text.substr(0, slash), &used_k);
    options.shards = std::stoi(text.substr(slash + 1), &used_m);
    if (used_k != slash || used_m != text.size() - slash - 1)
      throw std::invalid_argument("trailing text");
  } catch (const std::exception&) {
    throw core::InputError("--shard", "must be K/M (e.g. 0/4), got '" + text + "'");
  }
  if (options.shards < 1 || options.shard < 0 || options.shard >= options.shards) {
    throw core::InputError("--shard", "K/M needs 0 <= K < M, got '" + text + "'");
  }
}

}  // namespace

void add_generate_command(CLI::App& app, std::function<int()>& run) {
  auto o = std::make_shared<GenerateCommandOptions>();
  app.add_option("--config", o->config, "dataset config (YAML), e.g. configs/dataset.yaml")
      ->required();
  app.add_option("--out", o->run.out, "dataset folder (created; a rerun resumes it)")->required();
  app.add_option("--num", o->run.num, "sample indices (default: the config's dataset.num_samples)")
      ->check(whole_number(1));
  app.add_option("--shard", o->shard, "K/M: this run takes every M-th sample index, starting at K");
  app.add_option("--seed", o->run.seed, "run seed")->check(whole_number(0));
  app.add_option("--workers", o->run.workers, "worker processes on this machine");
  app.add_option("--sensor", o->sensor,
                 "depth sensor model: parametric or stereo (overrides the config)");
  app.add_flag("--grasp-labels", o->grasp_labels,
               "grasp with each plain-ICP estimate in the simulated arm, store the outcome");
  app.add_flag("--quiet", o->quiet, "no progress bar");
  app.callback([&run, o] {
    run = [o] {
      parse_shard(o->shard, o->run);
      o->run.progress = !o->quiet;
      config::SceneConfig config = config::load_scene_config(o->config);
      config::apply_sensor_option(o->sensor, config.render.sample);
      if (o->grasp_labels) config.dataset.grasp_labels = true;
      dataset::generate_dataset(std::move(config), o->run, std::cout);
      return 0;
    };
  });
}

void add_dataset_command(CLI::App& app, std::function<int()>& run) {
  app.require_subcommand(1);
  auto check_dir = std::make_shared<std::string>();
  CLI::App* check = app.add_subcommand("check", "Validate a dataset folder and print its summary");
  check->add_option("dir", *check_dir, "dataset folder")->required();
  check->callback([&run, check_dir] {
    run = [check_dir] { return dataset::check_dataset(*check_dir, std::cout) == 0 ? 0 : 1; };
  });
  auto inputs = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  CLI::App* merge = app.add_subcommand("merge", "Join the shards of one dataset into a new folder");
  merge->add_option("dirs", *inputs, "dataset folders holding the shards")->required();
  merge->add_option("--out", *out, "new folder for the merged dataset")->required();
  merge->callback([&run, inputs, out] {
    run = [inputs, out] {
      dataset::merge_datasets(*inputs, *out, std::cout);
      return 0;
    };
  });
}

}  // namespace posetriage::experiments::commands
