#include "experiments/config/scene_config.hpp"

#include <cmath>
#include <fstream>
#include <numeric>
#include <sstream>

#include "core/error.hpp"
#include "experiments/config/yaml_reader.hpp"
#include "experiments/io/sha256.hpp"
#include "sim/error_case.hpp"

namespace posetriage::experiments::config {

namespace {

constexpr const char* kCaseNames[] = {"none", "noise", "bad_init", "occlusion"};

void read_dataset(YamlReader r, DatasetSettings& d) {
  if (r.has("model_points")) {
    r.fail("model_points",
           "is model.points now: the model cloud of the training data and of the loop is one "
           "setting (the model section)");
  }
  r.read("num_samples", d.num_samples)
      .read("points", d.points)
      .read("chunk_size", d.chunk_size)
      .read("depth_scale", d.depth_scale)
      .read("isolated_radius", d.isolated_radius)
      .read("isolated_neighbours", d.isolated_neighbours)
      .read("grasp_labels", d.grasp_labels);
  if (r.has("objects")) {
    const YAML::Node list = r.take("objects");
    if (!list.IsSequence()) r.fail("objects", "must be a list of catalog object names");
    d.objects.clear();
    for (const auto& item : list) d.objects.push_back(r.convert<std::string>(item, "objects"));
    if (d.objects.empty())
      r.fail("objects", "is empty: name at least one object (or leave the key out)");
  }
  YamlReader weights = r.section("case_weights");
  for (int c = 0; c < 4; ++c) weights.read(kCaseNames[c], d.case_weights[c]);
  weights.finish();
  for (int c = 0; c < 4; ++c) {
    if (!(d.case_weights[c] >= 0.0) || !std::isfinite(d.case_weights[c])) {
      r.fail(std::string("case_weights.") + kCaseNames[c], "must be a finite weight >= 0");
    }
  }
  if (!(std::accumulate(d.case_weights.begin(), d.case_weights.end(), 0.0) > 0.0)) {
    r.fail("case_weights", "sum to 0: give at least one error case a positive weight");
  }
  if (d.num_samples < 1)
    r.fail("num_samples", "must be >= 1, got " + std::to_string(d.num_samples));
  if (d.points < 16 || d.points > 1'000'000)
    r.fail("points", "must be in [16, 1000000], got " + std::to_string(d.points));
  if (d.chunk_size < 1 || d.chunk_size > 100000) {
    r.fail("chunk_size", "must be in [1, 100000], got " + std::to_string(d.chunk_size));
  }
  if (!(d.isolated_radius >= 0.0 && d.isolated_radius <= 0.1))
    r.fail("isolated_radius", "must be in [0, 0.1] m");
  if (d.isolated_neighbours < 1 || d.isolated_neighbours > 64)
    r.fail("isolated_neighbours", "must be in [1, 64]");
  if (!(d.depth_scale > 0.0 && d.depth_scale <= 10.0))
    r.fail("depth_scale", "must be in (0, 10] mm per unit");
  r.finish();
}

SceneConfig read_config(YamlReader root) {
  SceneConfig config;
  read_render_sections(root, config.render);
  read_register_sections(root, config.registration);
  read_dataset(root.section("dataset"), config.dataset);
  read_robot_section(root.section("robot"), config.robot);
  root.finish();
  // Every named object must be in the catalog (mesh files are checked when the run starts).
  const scenes::ObjectCatalog catalog = load_catalog(config.render);
  for (const std::string& name :
       expand_object_names(config.dataset.objects, catalog, root.file() + ": dataset.objects")) {
    try {
      catalog.find(name);
    } catch (const core::InputError& e) {
      throw core::InputError(root.file(), std::string("dataset.objects: ") + e.what());
    }
  }
  return config;
}

}  // namespace

SceneConfig load_scene_config(const std::string& file) {
  return read_config(YamlReader::load_file(file));
}

SceneConfig parse_scene_config(const std::string& yaml, const std::string& where) {
  return read_config(YamlReader::load_text(yaml, where));
}

std::string to_yaml(const SceneConfig& config) {
  const DatasetSettings& d = config.dataset;
  std::ostringstream os;
  os.precision(10);
  os << to_yaml(config.render) << to_yaml(config.registration);
  os << "dataset:\n  num_samples: " << d.num_samples << "\n  points: " << d.points
     << "\n  chunk_size: " << d.chunk_size << "\n  depth_scale: " << d.depth_scale
     << "\n  isolated_radius: " << d.isolated_radius
     << "\n  isolated_neighbours: " << d.isolated_neighbours
     << "\n  grasp_labels: " << (d.grasp_labels ? "true" : "false") << "\n";
  if (!d.objects.empty()) {
    os << "  objects: [";
    for (std::size_t i = 0; i < d.objects.size(); ++i) os << (i ? ", " : "") << d.objects[i];
    os << "]\n";
  }
  os << "  case_weights:\n";
  for (int c = 0; c < 4; ++c) os << "    " << kCaseNames[c] << ": " << d.case_weights[c] << "\n";
  os << to_yaml(config.robot);
  return os.str();
}

std::string config_hash(const SceneConfig& config) {
  return io::sha256_hex(to_yaml(config)).substr(0, 16);
}

}  // namespace posetriage::experiments::config
