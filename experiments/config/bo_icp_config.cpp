#include "experiments/config/bo_icp_config.hpp"

#include <sstream>

#include "core/error.hpp"
#include "experiments/config/yaml_reader.hpp"

namespace posetriage::experiments::config {

core::mitigation::BoIcpConfig read_bo_icp_config(YamlReader& section) {
  core::mitigation::BoIcpConfig c;
  // The seed is read as a signed integer so that a negative value is an error, not a wrap.
  long long seed = static_cast<long long>(c.seed);
  section.read("rotation_samples", c.rotation_samples)
      .read("rotation_iterations", c.rotation_iterations)
      .read("translation_samples", c.translation_samples)
      .read("translation_iterations", c.translation_iterations)
      .read("roll_range", c.roll_range)
      .read("pitch_range", c.pitch_range)
      .read("yaw_range", c.yaw_range)
      .read("translation_min_half_extent", c.translation_min_half_extent)
      .read("translation_extent_scale", c.translation_extent_scale)
      .read("target_score", c.target_score)
      .read("patience", c.patience)
      .read("min_improvement", c.min_improvement)
      .read("max_evaluations", c.max_evaluations)
      .read("max_seconds", c.max_seconds)
      .read("xi", c.xi)
      .read("refit_every", c.refit_every)
      .read("gp_restarts", c.gp_restarts)
      .read("gp_fit_evaluations", c.gp_fit_evaluations)
      .read("acquisition_global_evaluations", c.acquisition_global_evaluations)
      .read("acquisition_local_evaluations", c.acquisition_local_evaluations)
      .read("inner_icp_iterations", c.inner_icp_iterations)
      .read("score_model_points", c.score_model_points)
      .read("seed", seed);
  if (seed < 0) section.fail("seed", "must be >= 0, got " + std::to_string(seed));
  c.seed = static_cast<std::uint64_t>(seed);
  // Range checks live with the config in core; here they gain the file's name.
  try {
    core::mitigation::validate(c);
  } catch (const core::InputError& e) {
    const std::string prefix = "bo_icp.";
    const std::string key = e.where().substr(e.where().rfind(prefix) == 0 ? prefix.size() : 0);
    const std::string what = e.what();
    section.fail(key, what.substr(std::min(what.size(), e.where().size() + 2)));
  }
  section.finish();
  return c;
}

core::mitigation::BoIcpConfig load_bo_icp_config(const std::string& file) {
  YamlReader root = YamlReader::load_file(file);
  YamlReader section = root.section("bo_icp");
  return read_bo_icp_config(section);
}

std::string to_yaml(const core::mitigation::BoIcpConfig& c) {
  std::ostringstream os;
  os.precision(10);
  os << "bo_icp:\n"
     << "  rotation_samples: " << c.rotation_samples << "\n"
     << "  rotation_iterations: " << c.rotation_iterations << "\n"
     << "  translation_samples: " << c.translation_samples << "\n"
     << "  translation_iterations: " << c.translation_iterations << "\n"
     << "  roll_range: " << c.roll_range << "\n"
     << "  pitch_range: " << c.pitch_range << "\n"
     << "  yaw_range: " << c.yaw_range << "\n"
     << "  translation_min_half_extent: " << c.translation_min_half_extent << "\n"
     << "  translation_extent_scale: " << c.translation_extent_scale << "\n"
     << "  target_score: " << c.target_score << "\n"
     << "  patience: " << c.patience << "\n"
     << "  min_improvement: " << c.min_improvement << "\n"
     << "  max_evaluations: " << c.max_evaluations << "\n"
     << "  max_seconds: " << c.max_seconds << "\n"
     << "  xi: " << c.xi << "\n"
     << "  refit_every: " << c.refit_every << "\n"
     << "  gp_restarts: " << c.gp_restarts << "\n"
     << "  gp_fit_evaluations: " << c.gp_fit_evaluations << "\n"
     << "  acquisition_global_evaluations: " << c.acquisition_global_evaluations << "\n"
     << "  acquisition_local_evaluations: " << c.acquisition_local_evaluations << "\n"
     << "  inner_icp_iterations: " << c.inner_icp_iterations << "\n"
     << "  score_model_points: " << c.score_model_points << "\n"
     << "  seed: " << c.seed << "\n";
  return os.str();
}

}  // namespace posetriage::experiments::config
