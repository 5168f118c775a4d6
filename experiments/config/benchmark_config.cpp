#include "experiments/config/benchmark_config.hpp"

#include <algorithm>
#include <set>

#include "experiments/config/render_config.hpp"
#include "experiments/config/yaml_reader.hpp"

namespace posetriage::experiments::config {

std::string to_string(Method method) {
  switch (method) {
    case Method::hypothesis:
      return "hypothesis";
    case Method::icp:
      return "icp";
    case Method::posetriage:
      return "posetriage";
    case Method::global_registration:
      return "global_registration";
    case Method::oracle:
      return "oracle";
    case Method::always_mitigate:
      return "always_mitigate";
  }
  return "unknown";
}

namespace {
constexpr Method kMethods[] = {Method::hypothesis, Method::icp,
                               Method::posetriage, Method::global_registration,
                               Method::oracle,     Method::always_mitigate};
}  // namespace

std::optional<Method> method_from_string(const std::string& name) {
  for (const Method m : kMethods) {
    if (name == to_string(m)) return m;
  }
  return std::nullopt;
}

std::string method_names() {
  std::string names;
  for (const Method m : kMethods) names += (names.empty() ? "" : ", ") + to_string(m);
  return names;
}

namespace {

BenchmarkConfig read(YamlReader root) {
  BenchmarkConfig c;
  {
    YamlReader s = root.section("scenes");
    std::vector<std::string> cases;
    s.read("config", c.scene_config)
        .read("per_case", c.per_case)
        .read_list("cases", cases)
        .read_list("objects", c.objects);
    s.read("seed", c.seed);
    if (s.has("hypothesis")) {
      std::array<sim::HypothesisOffset, 4> offsets = sim::default_hypothesis_offsets();
      YamlReader h = s.section("hypothesis");
      read_hypothesis_offsets(h, offsets);
      h.finish();
      c.hypothesis = offsets;
    }
    if (c.scene_config.empty()) s.fail("config", "name the scene config (configs/run.yaml)");
    if (c.per_case < 1 || c.per_case > 100000)
      s.fail("per_case", "must be 1..100000, got " + std::to_string(c.per_case));
    if (!cases.empty()) {
      c.cases.clear();
      for (const std::string& name : cases) {
        const std::optional<core::ErrorCase> e = core::error_case_from_string(name);
        if (!e)
          s.fail("cases", "'" + name + "' is not an error case (none, noise, bad_init, occlusion)");
        if (std::find(c.cases.begin(), c.cases.end(), *e) != c.cases.end())
          s.fail("cases", "names '" + name + "' twice");
        c.cases.push_back(*e);
      }
    }
    if (std::set<std::string>(c.objects.begin(), c.objects.end()).size() != c.objects.size()) {
      s.fail("objects", "names an object twice");
    }
    s.finish();
  }
  std::vector<std::string> methods;
  root.read_list("methods", methods);
  if (!methods.empty()) {
    c.methods.clear();
    for (const std::string& name : methods) {
      const std::optional<Method> parsed = method_from_string(name);
      if (!parsed) root.fail("methods", "'" + name + "' is not a method (" + method_names() + ")");
      const Method m = *parsed;
      if (std::find(c.methods.begin(), c.methods.end(), m) != c.methods.end())
        root.fail("methods", "names '" + name + "' twice");
      c.methods.push_back(m);
    }
  }
  {
    YamlReader m = root.section("models");
    m.read("detector", c.detector)
        .read("attributor", c.attributor)
        .read("detector_threshold", c.detector_threshold);
    if (c.detector.empty()) m.fail("detector", "name the detector model file");
    if (c.attributor.empty()) m.fail("attributor", "name the attributor model file");
    if (!(c.detector_threshold <= 1.0))
      m.fail("detector_threshold", "must be <= 1 (< 0: the model file's)");
    m.finish();
  }
  {
    YamlReader m = root.section("mitigation");
    m.read("config", c.mitigation_config);
    if (c.mitigation_config.empty())
      m.fail("config", "name the mitigation config (configs/mitigation.yaml)");
    m.finish();
  }
  {
    YamlReader p = root.section("pipeline");
    namespace pl = core::pipeline;
    p.read("max_rounds", c.pipeline.max_rounds).read("min_attribution", c.pipeline.min_attribution);
    p.read_choice("uncertain", c.pipeline.uncertain,
                  {{"top2", pl::UncertainPolicy::top2}, {"give_up", pl::UncertainPolicy::give_up}});
    p.read_choice(
        "exhausted", c.pipeline.exhausted,
        {{"grasp", pl::ExhaustedPolicy::grasp}, {"give_up", pl::ExhaustedPolicy::give_up}});
    {
      YamlReader v = p.section("visibility");
      v.read("enabled", c.pipeline.visibility.enabled)
          .read("tolerance", c.pipeline.visibility.tolerance)
          .read("max_seen_through", c.pipeline.visibility.max_seen_through)
          .read("max_occluded", c.pipeline.visibility.max_occluded);
      v.finish();
    }
    const pl::ConfigProblem problem = pl::check(c.pipeline);
    if (!problem.key.empty()) p.fail(problem.key, problem.message);
    p.finish();
  }
  {
    YamlReader g = root.section("global_registration");
    core::registration::GlobalRegistrationConfig& r = c.global_registration;
    g.read("voxel_size", r.voxel_size)
        .read("normal_radius", r.normal_radius)
        .read("feature_radius", r.feature_radius);
    g.read("max_iterations", r.max_iterations).read("samples", r.samples);
    g.read("correspondence_randomness", r.correspondence_randomness)
        .read("similarity_threshold", r.similarity_threshold);
    g.read("max_correspondence_distance", r.max_correspondence_distance)
        .read("inlier_fraction", r.inlier_fraction);
    g.read("min_scene_points", r.min_scene_points).read("refine", r.refine_enabled);
    g.read("refine_max_correspondence_distance", r.refine.max_correspondence_distance);
    try {
      core::registration::validate(r);
    } catch (const core::InputError& e) {
      // "GlobalRegistrationConfig.feature_radius" -> the key as the file spells it.
      std::string key = e.where().substr(e.where().rfind('.') + 1);
      if (key == "max_correspondence_distance" && e.where().find("refine") != std::string::npos)
        key = "refine_max_correspondence_distance";
      g.fail(key, std::string(e.what()).substr(e.where().size() + 2));
    }
    g.finish();
  }
  {
    YamlReader s = root.section("scoring");
    s.read("adds_threshold", c.adds_threshold).read("auc_max", c.auc_max).read("grasp", c.grasp);
    require_positive(s, "adds_threshold", c.adds_threshold);
    require_positive(s, "auc_max", c.auc_max);
    s.finish();
  }
  root.finish();
  return c;
}

}  // namespace

BenchmarkConfig load_benchmark_config(const std::string& file) {
  return read(YamlReader::load_file(file));
}

BenchmarkConfig parse_benchmark_config(const std::string& yaml, const std::string& where) {
  return read(YamlReader::load_text(yaml, where));
}

}  // namespace posetriage::experiments::config
