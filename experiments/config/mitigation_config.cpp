#include "experiments/config/mitigation_config.hpp"

#include <algorithm>

#include "core/error.hpp"
#include "experiments/config/bo_icp_config.hpp"
#include "experiments/config/yaml_reader.hpp"

namespace posetriage::experiments::config {

void read_mitigation_sections(YamlReader& root, MitigationConfig& c) {
  for (const char* section : {"icp", "model_index", "metrics", "model"}) {
    if (root.has(section)) {
      root.fail(section,
                "the registrations are configured once, in the scene config (configs/dataset.yaml, "
                "configs/run.yaml): remove this section here");
    }
  }
  {
    YamlReader b = root.section("budget");
    b.read("max_evaluations", c.budget.max_evaluations)
        .read("max_seconds", c.budget.max_seconds)
        .read("max_views", c.budget.max_views);
    if (c.budget.max_evaluations < 0)
      b.fail("max_evaluations", "must be >= 0 (0: the mitigation's own limit)");
    if (!(c.budget.max_seconds >= 0.0))
      b.fail("max_seconds", "must be >= 0 s (0: the mitigation's own limit)");
    if (c.budget.max_views < 0) b.fail("max_views", "must be >= 0 (0: the mitigation's own limit)");
    b.finish();
  }
  {
    YamlReader s = root.section("bo_icp");
    c.bo_icp = read_bo_icp_config(s);
  }
  read_nbv_section(root, c.next_best_view);
  {
    YamlReader n = root.section("noise");
    n.read_choice("method", c.noise,
                  {{"reconstruction", NoiseMitigation::reconstruction},
                   {"robust_icp", NoiseMitigation::robust_icp}});
    n.finish();
  }
  {
    YamlReader s = root.section("robust_icp");
    core::mitigation::RobustIcpConfig& rc = c.robust_icp;
    s.read_list("schedule", rc.schedule)
        .read("stage_iterations", rc.stage_iterations)
        .read("yaw_starts", rc.yaw_starts)
        .read_list("depth_offsets", rc.depth_offsets)
        .read("inlier_distance", rc.inlier_distance)
        .read("image_evaluations", rc.image_evaluations)
        .read("image_restarts", rc.image_restarts)
        .read("cell_pixels", rc.cell_pixels)
        .read("depth_cap", rc.depth_cap)
        .read("depth_weight", rc.depth_weight)
        .read("support_weight", rc.support_weight)
        .read("support_cap", rc.support_cap)
        .read("min_consensus", rc.min_consensus)
        .read("views", rc.views)
        .read_list("view_azimuths", rc.view_azimuths)
        .read("view_elevation", rc.view_elevation)
        .read("view_distance", rc.view_distance)
        .read("view_margin", rc.view_margin)
        .read("view_depth_slack", rc.view_depth_slack)
        .read("table_clearance", rc.table_clearance);
    try {
      core::mitigation::validate(rc);
    } catch (const core::InputError& e) {
      const std::string what = e.what();
      s.fail(e.where().substr(e.where().find('.') + 1),
             what.substr(std::min(what.size(), e.where().size() + 2)));
    }
    s.finish();
  }
  {
    YamlReader r = root.section("reconstruction");
    namespace mit = core::mitigation;
    mit::ReconstructionConfig& rc = c.reconstruction;
    r.read("model", c.reconstruction_model)
        .read("keep_better", rc.keep_better)
        .read("rounds", rc.rounds)
        .read("data_starts", rc.data_starts)
        .read("yaw_starts", rc.yaw_starts)
        .read("converged_translation", rc.converged_translation)
        .read("converged_rotation", rc.converged_rotation)
        .read("max_scene_distance", rc.max_scene_distance);
    r.read_choice("start", c.reconstruction.start,
                  {{"hypothesis", mit::ReconstructionStart::hypothesis},
                   {"estimate", mit::ReconstructionStart::estimate}});
    if (c.reconstruction_model.empty()) r.fail("model", "name the reconstructor model file");
    if (rc.rounds < 1 || rc.rounds > 20) r.fail("rounds", "must be in [1, 20]");
    if (rc.yaw_starts < 1 || rc.yaw_starts > 36) r.fail("yaw_starts", "must be in [1, 36]");
    if (!(rc.converged_translation >= 0.0)) r.fail("converged_translation", "must be >= 0 m");
    if (!(rc.converged_rotation >= 0.0)) r.fail("converged_rotation", "must be >= 0 rad");
    if (!(rc.max_scene_distance >= 0.0))
      r.fail("max_scene_distance", "must be >= 0 m (0: never report failure)");
    r.finish();
  }
}

MitigationConfig load_mitigation_config(const std::string& file) {
  YamlReader root = YamlReader::load_file(file);
  MitigationConfig c;
  read_mitigation_sections(root, c);
  root.finish();
  return c;
}

}  // namespace posetriage::experiments::config
