// Next-best-view on simulated occlusion scenes: plain ICP on the scene camera's crop, then the
// mitigation with the field planner and with the discrete baseline (each from the same scene,
// the arm back in its ready pose):
//   build/posetriage_nbv_bench configs/run.yaml [scenes] [configs/mitigation.yaml] [first seed]
// Prints one line per scene and the summary table: ADD-S < 1 cm before / after, visible fraction
// of the target (scene camera vs the final wrist view, each over the same view without the
// board), views, seconds per mitigation.

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/geometry/kdtree.hpp"
#include "core/geometry/sampling.hpp"
#include "core/metrics/pose_error.hpp"
#include "core/mitigation/next_best_view.hpp"
#include "core/registration/icp.hpp"
#include "experiments/config/nbv_config.hpp"
#include "experiments/io/statistics.hpp"
#include "experiments/loop/mitigations.hpp"
#include "experiments/loop/object_models.hpp"
#include "experiments/loop/pick.hpp"
#include "experiments/loop/robot_setup.hpp"
#include "robot/mujoco/panda_mjcf.hpp"
#include "robot/mujoco/sim_backend.hpp"
#include "robot/view_source.hpp"

namespace {

using namespace posetriage;
using experiments::io::quantile;
namespace mit = core::mitigation;

struct Tally {
  int scenes = 0, success = 0;
  double visible = 0.0;
  int visible_count = 0;
  std::vector<double> seconds;
  std::vector<int> views;
  std::map<std::string, int> stops;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: posetriage_nbv_bench CONFIG [scenes] [NBV_CONFIG] [first seed]\n";
    return 2;
  }
  try {
    const experiments::config::SceneConfig config = experiments::config::load_scene_config(argv[1]);
    const int scenes = argc > 2 ? std::max(1, std::atoi(argv[2])) : 30;
    const experiments::config::NbvSettings settings =
        argc > 3 ? experiments::config::load_nbv_config(argv[3])
                 : experiments::config::NbvSettings{};
    const std::uint64_t first_seed = argc > 4 ? std::strtoull(argv[4], nullptr, 10) : 1;
    const scenes::ObjectCatalog catalog = experiments::config::load_catalog(config.render);
    const std::unique_ptr<robot::Robot> robot =
        experiments::loop::make_robot("sim", config, catalog);
    auto& backend = dynamic_cast<robot::mujoco::SimBackend&>(*robot);
    const double adds_threshold = 0.01;

    Tally before;
    std::map<mit::ViewPlanner, Tally> after;
    experiments::loop::ObjectModels models(catalog, config.registration);
    experiments::config::MitigationConfig mitigation_config;
    mitigation_config.next_best_view = settings;
    int rejected = 0;
    std::printf(
        "seed | object | visible | ADD-S mm | field: ADD-S mm, visible, views, s, stop | discrete: "
        "...\n");
    for (std::uint64_t seed = first_seed; seed < first_seed + static_cast<std::uint64_t>(scenes);
         ++seed) {
      // The scene and plain ICP on the scene camera's crop.
      robot::SceneInfo info;
      try {
        info = backend.prepare({"", "occlusion", seed});
      } catch (const core::InputError& e) {
        ++rejected;
        continue;
      }
      const sim::Sample sample = backend.sample();
      const scenes::ObjectSpec& target = catalog.find(info.object);
      const experiments::loop::ObjectModel& model = models.get(info.object);
      const experiments::loop::Capture capture = experiments::loop::capture_task(backend, info);
      const Eigen::Isometry3d T_cam_world = capture.T_world_cam.inverse();
      const Eigen::Isometry3d T_cam_truth = T_cam_world * info.T_world_object_truth;
      const core::registration::IcpResult icp =
          core::registration::icp(*model.index, capture.crop,
                                  T_cam_world * info.T_world_object_init, config.registration.icp);
      const double adds_before =
          core::metrics::adds_error(model.points, icp.T_scene_model, T_cam_truth);
      ++before.scenes;
      before.success += adds_before < adds_threshold;
      before.visible += sample.visible_fraction;
      ++before.visible_count;
      std::printf("%4llu | %s | %.2f | %6.1f", static_cast<unsigned long long>(seed),
                  target.name.c_str(), sample.visible_fraction, 1e3 * adds_before);

      for (mit::ViewPlanner planner : {mit::ViewPlanner::field, mit::ViewPlanner::discrete}) {
        // The same scene with the arm back in its ready pose.
        if (planner != mit::ViewPlanner::field) backend.adopt(sample);
        const std::unique_ptr<robot::RobotViewSource> source = experiments::loop::wrist_views(
            backend, mitigation_config, config.render.sample.sensor, seed);
        mitigation_config.next_best_view.mitigation.planner = planner;
        const std::unique_ptr<mit::Mitigation> nbv = experiments::loop::make_mitigation(
            core::ErrorCase::occlusion, mitigation_config, {source.get()});
        mit::Input input = experiments::loop::mitigation_input(capture, info, *model.index);
        input.T_scene_model = icp.T_scene_model;
        input.attribution = core::ErrorCase::occlusion;
        input.icp = config.registration.icp;
        input.metrics = config.registration.metrics;
        const mit::Result r = nbv->run(input, mit::Budget{});
        const double adds_after =
            core::metrics::adds_error(model.points, r.T_scene_model, T_cam_truth);

        // Visible fraction in the final wrist view: target pixels over those without the board.
        double visible = -1.0;
        if (r.views > 0 && source->last_frame() && !source->last_frame()->segmentation.empty()) {
          const auto& seg = source->last_frame()->segmentation;
          const double seen =
              static_cast<double>(std::count(seg.begin(), seg.end(), info.object_id));
          const sim::LabeledView clear = backend.sim_robot().world().render_camera(
              robot::mujoco::kPandaWristCamera, source->last_frame()->K.width,
              source->last_frame()->K.height, false, false);
          const double all = static_cast<double>(clear.pixels_of(info.object_id));
          if (all > 0.0) visible = seen / all;
        }
        Tally& t = after[planner];
        ++t.scenes;
        t.success += adds_after < adds_threshold;
        if (visible >= 0.0) {
          t.visible += visible;
          ++t.visible_count;
        }
        t.seconds.push_back(r.ms / 1e3);
        t.views.push_back(r.views);
        ++t.stops[std::string(mit::to_string(r.stop))];
        std::printf(" | %6.1f %.2f %d %.2f %s", 1e3 * adds_after, visible, r.views, r.ms / 1e3,
                    std::string(mit::to_string(r.stop)).c_str());
        if (std::getenv("NBV_TRACE")) {
          std::printf("\n      %s: %s", std::string(mit::to_string(planner)).c_str(),
                      r.message.c_str());
          for (const mit::Step& s : r.trace)
            std::printf("\n        %s (%.0f ms)", s.what.c_str(), s.ms);
          // How much of the cloud the estimate was fitted to lies on the target (truth).
          const core::geometry::KdTree truth_tree(
              core::geometry::transformed(model.points, T_cam_truth));
          std::size_t on = 0, board = 0, low = 0;
          const Eigen::Isometry3d T_occ_world =
              sample.spec.occluders.empty() ? Eigen::Isometry3d::Identity()
                                            : sample.spec.occluders[0].T_world_occluder.inverse();
          const Eigen::Vector3d half = sample.spec.occluders.empty()
                                           ? Eigen::Vector3d::Zero()
                                           : Eigen::Vector3d(sample.spec.occluders[0].size / 2.0);
          for (const Eigen::Vector3d& p : r.scene.points) {
            on += truth_tree.nearest(p).squared_distance < 25e-6;
            const Eigen::Vector3d w = capture.T_world_cam * p;
            board += ((T_occ_world * w).cwiseAbs() - half).maxCoeff() < 0.005;
            low += w.z() < 0.01;
          }
          std::printf(
              "\n        board %zu, below 1 cm %zu; estimate ADD-S from init %.1f mm", board, low,
              1e3 * core::metrics::adds_error(model.points, input.T_scene_model_init, T_cam_truth));
          std::printf("\n        cloud: %zu points, %.1f %% within 5 mm of the true surface",
                      r.scene.size(), 100.0 * on / std::max<std::size_t>(1, r.scene.size()));
        }
      }
      std::printf("\n");
      std::fflush(stdout);
    }

    std::printf(
        "\n%d occlusion scenes (%d rejected by the generator), seeds %llu.., ADD-S < %.0f mm\n",
        before.scenes, rejected, static_cast<unsigned long long>(first_seed), 1e3 * adds_threshold);
    std::printf(
        "| | ADD-S < 1 cm | visible fraction (mean) | views (mean) | s per mitigation (median / "
        "p95) | stops |\n");
    std::printf("| --- | --- | --- | --- | --- | --- |\n");
    std::printf("| plain ICP (scene camera) | %.1f %% (%d/%d) | %.2f | - | - | - |\n",
                100.0 * before.success / std::max(1, before.scenes), before.success, before.scenes,
                before.visible / std::max(1, before.visible_count));
    for (auto& [planner, t] : after) {
      double views = 0.0;
      for (int v : t.views) views += v;
      std::string stops;
      for (const auto& [name, n] : t.stops)
        stops += (stops.empty() ? "" : ", ") + name + " " + std::to_string(n);
      std::printf("| NBV %s | %.1f %% (%d/%d) | %.2f (%d views) | %.2f | %.2f / %.2f | %s |\n",
                  std::string(mit::to_string(planner)).c_str(),
                  100.0 * t.success / std::max(1, t.scenes), t.success, t.scenes,
                  t.visible / std::max(1, t.visible_count), t.visible_count,
                  views / std::max(1, t.scenes), quantile(t.seconds, 0.5),
                  quantile(t.seconds, 0.95), stops.c_str());
    }
  } catch (const std::exception& e) {
    std::cerr << "posetriage_nbv_bench: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
