// Ground-truth grasp success per catalog object: scenes of each object (the config's scene
// generator, seeds 0..N-1), the arm and hand of the config's robot section, the grasp planned
// for the true pose and executed in simulation. The grasp layer's own failure rate, the floor
// under every pose estimate's label:
//   build/posetriage_grasp_bench configs/run.yaml [scenes per object] [object ...]
// Prints one Markdown row per object: successes, the other outcomes with their counts, and the
// wall time of a grasp (median; the first includes computing a mesh's grasps).

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "experiments/config/render_config.hpp"
#include "experiments/dataset/dataset_config.hpp"
#include "robot/grasp.hpp"
#include "robot/sim/sim_robot.hpp"
#include "sim/scene_generator.hpp"

namespace {

using namespace posetriage;

int run(int argc, char** argv) {
  const experiments::DatasetConfig config = experiments::load_dataset_config(argv[1]);
  int scenes = 20;
  if (argc > 2) {
    const std::string text = argv[2];
    std::size_t used = 0;
    try {
      scenes = std::stoi(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != text.size() || scenes < 1)
      throw core::InputError("scenes per object",
                             "must be a whole number of at least 1, got '" + text + "'");
  }
  const scenes::ObjectCatalog catalog = experiments::load_catalog(config.render);
  std::vector<std::string> names(argv + std::min(argc, 3), argv + argc);
  if (names.empty()) {
    for (const scenes::ObjectSpec& o : catalog.objects) {
      // Mesh entries whose files are missing stay listed in the catalog; they are skipped here.
      if (o.shape != scenes::ShapeKind::mesh || std::filesystem::exists(o.visual_mesh))
        names.push_back(o.name);
    }
  }
  for (const std::string& name : names) catalog.find(name);  // every name known before any output
  const robot::GraspConfig grasping = experiments::grasp_config(config.robot);
  std::cout << "hand opening " << grasping.max_opening << " m, " << scenes
            << " scenes per object\n\n"
            << "| object | success | other outcomes | ms per grasp (median / first) |\n| --- | --- "
               "| --- | --- |\n";
  int all = 0, total = 0;
  for (const std::string& name : names) {
    const scenes::ObjectSpec& object = catalog.find(name);
    int successes = 0;
    std::map<std::string, int> others;
    std::vector<double> ms;
    for (int seed = 0; seed < scenes; ++seed) {
      sim::SceneGeneratorConfig scene = config.render.sample.scene;
      scene.target = name;
      robot::SimRobot robot(
          sim::generate_scene(catalog, scene, 23, static_cast<std::uint64_t>(seed)),
          experiments::sim_robot_config(config.robot));
      const auto start = std::chrono::steady_clock::now();
      const robot::GraspResult r =
          robot::execute_grasp(robot, object, 1, robot.world().T_world_object(1), grasping);
      ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count());
      if (r.outcome == robot::GraspOutcome::success) {
        ++successes;
      } else {
        ++others[robot::to_string(r.outcome)];
      }
    }
    const double first = ms.front();
    std::sort(ms.begin(), ms.end());
    std::string other;
    for (const auto& [reason, n] : others)
      other += (other.empty() ? "" : ", ") + reason + " " + std::to_string(n);
    std::cout << "| " << name << " | " << successes << " / " << scenes << " | "
              << (other.empty() ? "—" : other) << " | " << static_cast<int>(ms[ms.size() / 2])
              << " / " << static_cast<int>(first) << " |\n";
    all += successes;
    total += scenes;
  }
  std::cout << "\nall: " << all << " / " << total << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: posetriage_grasp_bench CONFIG [scenes per object] [object ...]\n";
    return 2;
  }
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "posetriage_grasp_bench: " << e.what() << "\n";
    return 2;
  }
}
