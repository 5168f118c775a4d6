// Dataset generation cost, in one run: samples/s of `posetriage generate` with one and with two
// worker processes, against the bare renders a sample needs (the unoccluded labels, the camera's
// RGB + ideal depth + labels, the projector's depth) on the same scenes.
//
//   LP_NUM_THREADS=1 build/posetriage_dataset_bench [config.yaml] [samples]
// (one llvmpipe thread per process, so that one worker uses one core).

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>

#include "experiments/config/scene_config.hpp"
#include "experiments/dataset/generator.hpp"
#include "sim/scene_generator.hpp"
#include "sim/world.hpp"

namespace {

using namespace posetriage;
using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double generate_seconds(const experiments::config::SceneConfig& config, int num, int workers,
                        const std::string& out) {
  std::filesystem::remove_all(out);
  experiments::dataset::GenerateOptions options;
  options.out = out;
  options.num = num;
  options.workers = workers;
  options.progress = false;
  std::ostringstream report;
  const auto start = Clock::now();
  experiments::dataset::generate_dataset(config, options, report);
  const double s = seconds(start);
  std::filesystem::remove_all(out);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string config_file = argc > 1 ? argv[1] : "configs/dataset.yaml";
  const int num = argc > 2 ? std::stoi(argv[2]) : 40;
  experiments::config::SceneConfig config = experiments::config::load_scene_config(config_file);
  config.dataset.chunk_size = 5;  // enough chunks for two workers to stay busy to the end
  const scenes::ObjectCatalog catalog = experiments::config::load_catalog(config.render);
  std::vector<std::string> targets =
      experiments::config::expand_object_names(config.dataset.objects, catalog, "dataset.objects");
  if (targets.empty()) targets.push_back(config.render.sample.scene.target);

  // Generation first: worker processes must be forked before this process renders.
  const std::string out =
      (std::filesystem::temp_directory_path() / "posetriage_dataset_bench").string();
  const double two = generate_seconds(config, num, 2, out);
  const double one = generate_seconds(config, num, 1, out);
  // Bare renders on settled scenes of the same objects (world set-up and physics not counted).
  double render_s = 0.0, setup_s = 0.0;
  for (int i = 0; i < num; ++i) {
    sim::SceneGeneratorConfig scene = config.render.sample.scene;
    scene.target = targets[static_cast<std::size_t>(i) % targets.size()];
    auto start = Clock::now();
    sim::SimWorld world(sim::generate_scene(catalog, scene, 1, static_cast<std::uint64_t>(i)));
    world.settle(config.render.sample.settle_time);
    setup_s += seconds(start);
    start = Clock::now();
    world.render(false, false);
    world.render(true, true);
    world.render(false, true, true);
    render_s += seconds(start);
  }
  std::printf("posetriage_dataset_bench: %s, %d samples, %dx%d, N = %d\n", config_file.c_str(), num,
              config.render.sample.scene.width, config.render.sample.scene.height,
              config.dataset.points);
  std::printf("| measure | samples/s | ms/sample |\n| --- | --- | --- |\n");
  std::printf("| bare renders (3 views) | %.2f | %.1f |\n", num / render_s, 1e3 * render_s / num);
  std::printf("| world set-up + settle (not in the bare renders) | %.2f | %.1f |\n", num / setup_s,
              1e3 * setup_s / num);
  std::printf("| generate, 1 worker | %.2f | %.1f |\n", num / one, 1e3 * one / num);
  std::printf("| generate, 2 workers | %.2f | %.1f |\n", num / two, 1e3 * two / num);
  std::printf(
      "generation / bare render cost: %.2f (goal <= 1.5); scaling 1 -> 2 workers: %.0f %% of "
      "linear (goal >= 90 %%)\n",
      one / render_s, 100.0 * one / two / 2.0);
  return 0;
}
