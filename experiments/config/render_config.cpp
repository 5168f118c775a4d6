#include "experiments/config/render_config.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "experiments/config/builtin_catalog.hpp"
#include "experiments/config/grasp_file.hpp"
#include "experiments/config/yaml_reader.hpp"

namespace posetriage::experiments::config {

namespace {

void read_scene(YamlReader r, sim::SceneGeneratorConfig& c) {
  r.read("target", c.target)
      .read("distractor_count", c.distractor_count)
      .read("position_jitter", c.position_jitter)
      .read("yaw_jitter", c.yaw_jitter)
      .read("camera_distance_min", c.camera_distance_min)
      .read("camera_distance_max", c.camera_distance_max)
      .read("camera_elevation_min", c.camera_elevation_min)
      .read("camera_elevation_max", c.camera_elevation_max)
      .read("fovy", c.fovy)
      .read("width", c.width)
      .read("height", c.height)
      .read("baseline", c.baseline);
  if (r.has("distractors")) {
    const YAML::Node list = r.take("distractors");
    if (!list.IsSequence()) r.fail("distractors", "must be a list of object names");
    c.distractors.clear();
    for (const auto& item : list)
      c.distractors.push_back(r.convert<std::string>(item, "distractors"));
  }
  if (c.distractor_count < 0) r.fail("distractor_count", "must be >= 0");
  if (c.distractor_count > 0 && c.distractors.empty())
    r.fail("distractors", "must name objects when distractor_count > 0");
  if (!(c.camera_distance_min > 0.0 && c.camera_distance_max >= c.camera_distance_min)) {
    r.fail("camera_distance_max", "must be >= camera_distance_min > 0");
  }
  if (!(c.camera_elevation_min > 0.0 && c.camera_elevation_max >= c.camera_elevation_min &&
        c.camera_elevation_max < 1.5708)) {
    r.fail("camera_elevation_max",
           "must satisfy 0 < camera_elevation_min <= camera_elevation_max < pi/2");
  }
  if (!(c.fovy > 1.0 && c.fovy < 170.0)) r.fail("fovy", "must be in (1, 170) degrees");
  if (c.width < 16 || c.width > 4096) r.fail("width", "must be in [16, 4096]");
  if (c.height < 16 || c.height > 4096) r.fail("height", "must be in [16, 4096]");
  if (!(c.baseline > 0.0)) r.fail("baseline", "must be > 0");
  r.finish();
}

void read_stereo(YamlReader r, sim::SampleConfig& sample) {
  sim::StereoSensorConfig& c = sample.stereo;
  r.read("preset", sample.stereo_preset)
      .read("pattern_density", c.pattern_density)
      .read("projector_power", c.projector_power)
      .read("ambient", c.ambient)
      .read("albedo", c.albedo)
      .read("speckle_sigma", c.speckle_sigma)
      .read("thermal_sigma", c.thermal_sigma)
      .read("min_signal", c.min_signal)
      .read("min_depth", c.min_depth)
      .read("max_depth", c.max_depth)
      .read("rectification_x", c.rectification_x)
      .read("rectification_y", c.rectification_y)
      .read("unit_seed", c.unit_seed)
      .read("max_disparity", c.matcher.max_disparity)
      .read("census_window", c.matcher.census_window)
      .read("aggregation_window", c.matcher.aggregation_window)
      .read("p1", c.matcher.p1)
      .read("p2", c.matcher.p2)
      .read("uniqueness", c.matcher.uniqueness)
      .read("lr_max_difference", c.matcher.lr_max_difference)
      .read("median", c.matcher.median)
      .read("threads", c.matcher.threads);
  r.finish();
  try {
    sim::validate(c);
    sim::stereo_preset(sample.stereo_preset);
  } catch (const core::InputError& e) {
    throw core::InputError(r.file(), e.what());
  }
}

void read_sensor(YamlReader r, sim::SampleConfig& sample) {
  std::string model = sample.depth_model == sim::DepthModel::stereo ? "stereo" : "parametric";
  r.read("model", model);
  if (model == "stereo") {
    sample.depth_model = sim::DepthModel::stereo;
  } else if (model == "parametric") {
    sample.depth_model = sim::DepthModel::parametric;
  } else {
    r.fail("model", "must be parametric or stereo, got '" + model + "'");
  }
  sim::DepthSensorConfig& c = sample.sensor;
  r.read("lateral_noise", c.lateral_noise)
      .read("axial_noise", c.axial_noise)
      .read("quantization", c.quantization)
      .read("subpixel", c.subpixel)
      .read("flying_pixels", c.flying_pixels)
      .read("discontinuity", c.discontinuity)
      .read("flying_probability", c.flying_probability)
      .read("dropout", c.dropout)
      .read("dropout_base", c.dropout_base)
      .read("dropout_angle", c.dropout_angle)
      .read("dropout_grazing", c.dropout_grazing)
      .read("stereo_shadow", c.stereo_shadow)
      .read("shadow_tolerance", c.shadow_tolerance)
      .read("min_range", c.min_range)
      .read("max_range", c.max_range);
  r.finish();
  try {
    sim::validate(c);
  } catch (const core::InputError& e) {
    throw core::InputError(r.file(), e.what());
  }
}

void read_cases(YamlReader r, sim::ErrorCaseConfig& c) {
  for (const char* old :
       {"nominal_translation", "nominal_rotation", "bad_init_translation_min",
        "bad_init_translation_max", "bad_init_rotation_min", "bad_init_rotation_max"}) {
    if (r.has(old)) {
      r.fail(old,
             "the hypothesis offsets are per case now: cases.hypothesis.<case>.translation "
             "and .rotation, [min, max] each (configs/render.yaml)");
    }
  }
  if (r.has("hypothesis")) {
    YamlReader h = r.section("hypothesis");
    read_hypothesis_offsets(h, c.hypothesis);
    h.finish();
  }
  r.read("visible_min", c.visible_min)
      .read("visible_max", c.visible_max)
      .read("occlusion_attempts", c.occlusion_attempts);
  YamlReader n = r.section("noise");
  sim::ReflectiveConfig& a = c.noise;
  n.read("patches_min", a.patches_min)
      .read("patches_max", a.patches_max)
      .read("radius_min", a.radius_min)
      .read("radius_max", a.radius_max)
      .read("displacement_min", a.displacement_min)
      .read("displacement_max", a.displacement_max)
      .read("nearer_probability", a.nearer_probability)
      .read("hole_probability", a.hole_probability)
      .read("outlier_probability", a.outlier_probability)
      .read("outlier_range", a.outlier_range)
      .read("shifted_patches_min", a.shifted_patches_min)
      .read("shifted_patches_max", a.shifted_patches_max)
      .read("shift_radius_min", a.shift_radius_min)
      .read("shift_radius_max", a.shift_radius_max)
      .read("shift_min", a.shift_min)
      .read("shift_max", a.shift_max);
  n.finish();
  r.finish();
  try {
    sim::validate(c);
  } catch (const core::InputError& e) {
    throw core::InputError(r.file(), e.what());
  }
}

Eigen::Vector4d read_rgba(YamlReader& r) {
  Eigen::Vector4d rgba(0.7, 0.7, 0.7, 1.0);
  if (!r.has("rgba")) return rgba;
  const YAML::Node node = r.take("rgba");
  if (!node.IsSequence() || node.size() != 4) r.fail("rgba", "must be 4 numbers in [0, 1]");
  for (int i = 0; i < 4; ++i) rgba[i] = r.convert<double>(node[i], "rgba");
  return rgba;
}

}  // namespace

namespace {

// One [min, max] pair of a hypothesis offset, within [0, limit].
void read_range(YamlReader& r, const std::string& key, double& min, double& max, double limit,
                const char* unit) {
  if (!r.has(key)) return;
  std::vector<double> range;
  r.read_list(key, range);
  if (range.size() != 2 || !std::isfinite(range[0]) || !std::isfinite(range[1]) || range[0] < 0 ||
      range[1] < range[0] || range[1] > limit) {
    r.fail(key,
           "must be [min, max] with 0 <= min <= max <= " + core::format_number(limit) + " " + unit);
  }
  min = range[0];
  max = range[1];
}

// objects.procedural: how many procedural objects the catalog lists, from which seed, of which
// families, generated into which folder.
void read_procedural(YamlReader r, scenes::ProceduralConfig& c) {
  long long seed = static_cast<long long>(c.seed);
  r.read("count", c.count).read("seed", seed).read("cache_dir", c.cache_dir);
  if (c.count < 0 || c.count > 1'000'000)
    r.fail("count", "must be in [0, 1000000], got " + std::to_string(c.count));
  if (seed < 0) r.fail("seed", "must be >= 0, got " + std::to_string(seed));
  c.seed = static_cast<std::uint64_t>(seed);
  std::vector<std::string> families;
  r.read_list("families", families);
  if (!families.empty()) {
    c.families.clear();
    for (const std::string& name : families) {
      const auto family = scenes::procedural_family_from_string(name);
      if (!family) {
        r.fail("families",
               "must list superquadric, polytope, composite or extrusion, got '" + name + "'");
      }
      if (std::find(c.families.begin(), c.families.end(), *family) != c.families.end())
        r.fail("families", "lists '" + name + "' twice");
      c.families.push_back(*family);
    }
  }
  r.finish();
}

}  // namespace

void read_hypothesis_offsets(YamlReader& section, std::array<sim::HypothesisOffset, 4>& offsets) {
  for (int k = 0; k < 4; ++k) {
    const std::string name = sim::to_string(static_cast<sim::ErrorCase>(k));
    if (!section.has(name)) continue;
    YamlReader c = section.section(name);
    sim::HypothesisOffset& h = offsets[static_cast<std::size_t>(k)];
    read_range(c, "translation", h.translation_min, h.translation_max, 1.0, "m");
    read_range(c, "rotation", h.rotation_min, h.rotation_max, M_PI + 1e-3, "rad");
    c.finish();
  }
}

std::string hypothesis_offsets_yaml(const std::array<sim::HypothesisOffset, 4>& offsets,
                                    const std::string& indent) {
  std::ostringstream os;
  os.precision(8);
  for (int k = 0; k < 4; ++k) {
    const sim::HypothesisOffset& h = offsets[static_cast<std::size_t>(k)];
    os << "\n"
       << indent << sim::to_string(static_cast<sim::ErrorCase>(k)) << ": {translation: ["
       << h.translation_min << ", " << h.translation_max << "], rotation: [" << h.rotation_min
       << ", " << h.rotation_max << "]}";
  }
  return os.str();
}

void read_render_sections(YamlReader& root, RenderConfig& config) {
  read_scene(root.section("scene"), config.sample.scene);
  read_sensor(root.section("sensor"), config.sample);
  read_stereo(root.section("stereo"), config.sample);
  read_cases(root.section("cases"), config.sample.cases);
  YamlReader objects = root.section("objects");
  objects.read("catalog", config.catalog).read("mesh_dir", config.mesh_dir);
  read_procedural(objects.section("procedural"), config.procedural);
  objects.finish();
  YamlReader sim = root.section("simulation");
  sim.read("settle_time", config.sample.settle_time)
      .read("occluder_scale", config.sample.occluder_scale)
      .read("crop_margin", config.sample.crop_margin)
      .read("crop_floor", config.sample.crop_floor);
  if (!(config.sample.settle_time >= 0.0 && config.sample.settle_time <= 10.0)) {
    sim.fail("settle_time", "must be in [0, 10] s");
  }
  if (!(config.sample.occluder_scale > 0.0)) sim.fail("occluder_scale", "must be > 0");
  if (!(config.sample.crop_margin >= 0.0)) sim.fail("crop_margin", "must be >= 0");
  sim.finish();
  // The sensor's stereo baseline is the camera's.
  config.sample.sensor.baseline = config.sample.scene.baseline;
}

RenderConfig load_render_config(const std::string& file) {
  RenderConfig config;
  YamlReader root = YamlReader::load_file(file);
  read_render_sections(root, config);
  root.finish();
  return config;
}

namespace {

// The objects of a parsed catalog file into `catalog`.
void read_catalog_objects(YamlReader& top, const std::string& where, const std::string& mesh_dir,
                          scenes::ObjectCatalog& catalog) {
  for (const char* group : {"builtin", "mesh"}) {
    const YAML::Node list = top.take(group);
    if (!list) continue;
    if (!list.IsSequence()) top.fail(group, "must be a list of objects");
    for (std::size_t i = 0; i < list.size(); ++i) {
      YamlReader r(list[i], where, std::string(group) + "[" + std::to_string(i) + "].");
      scenes::ObjectSpec o;
      std::string shape = group == std::string("mesh") ? "mesh" : "box", mesh;
      std::string grasps;  // a grasp file (experiments/config/grasp_file.hpp)
      r.read("name", o.name)
          .read("mass", o.mass)
          .read("friction", o.friction)
          .read("grasps", grasps);
      o.rgba = read_rgba(r);
      if (o.name.empty()) r.fail("name", "is missing");
      if (!(o.mass > 0.0)) r.fail("mass", "must be > 0");
      if (group == std::string("mesh")) {
        r.read("mesh", mesh);
        if (mesh.empty()) r.fail("mesh", "must name a folder of the mesh directory");
        o.shape = scenes::ShapeKind::mesh;
        const std::filesystem::path folder = std::filesystem::path(mesh_dir) / mesh;
        o.visual_mesh = (folder / "visual.obj").string();
        o.collision_mesh = (folder / "collision.obj").string();
      } else {
        r.read("shape", shape);
        if (shape == "box") {
          o.shape = scenes::ShapeKind::box;
          const YAML::Node size = r.take("size");
          if (!size.IsSequence() || size.size() != 3) r.fail("size", "must be 3 edge lengths (m)");
          for (int k = 0; k < 3; ++k) o.size[k] = r.convert<double>(size[k], "size");
        } else if (shape == "cylinder" || shape == "open_cylinder") {
          o.shape =
              shape == "cylinder" ? scenes::ShapeKind::cylinder : scenes::ShapeKind::open_cylinder;
          double diameter = 0.0, height = 0.0;
          r.read("diameter", diameter).read("height", height);
          o.size = Eigen::Vector3d(diameter, diameter, height);
          if (o.shape == scenes::ShapeKind::open_cylinder) {
            r.read("wall", o.wall);
            if (!(o.wall > 0.0 && 2.0 * o.wall < diameter && o.wall < height)) {
              r.fail("wall", "must be > 0 and thinner than the can");
            }
          }
        } else {
          r.fail("shape", "must be box, cylinder or open_cylinder, got '" + shape + "'");
        }
        if (!(o.size.array() > 0.0).all()) r.fail("size", "must be positive");
      }
      r.finish();
      if (!grasps.empty()) attach_grasp_file(grasps, o);
      catalog.objects.push_back(o);
    }
  }
  top.finish();
}

}  // namespace

scenes::ObjectCatalog parse_catalog(const std::string& yaml, const std::string& where,
                                    const std::string& mesh_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw core::InputError(
        where, "invalid YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  YamlReader top(root, where, "");
  scenes::ObjectCatalog catalog;
  // yaml-cpp throws for shapes the checks do not foresee (a node reached through a scalar): still
  // bad input, named by the file.
  try {
    read_catalog_objects(top, where, mesh_dir, catalog);
  } catch (const YAML::Exception& e) {
    throw core::InputError(where, std::string("malformed object catalog: ") + e.what());
  }
  return catalog;
}

scenes::ObjectCatalog load_catalog(const RenderConfig& config) {
  scenes::ObjectCatalog catalog =
      parse_catalog(kBuiltinCatalog, "scenes/objects.yaml (built in)", config.mesh_dir);
  // The configured procedural objects (generated into the cache folder on first use); any other
  // procedural/<seed> resolves on demand through find().
  catalog.procedural_cache = config.procedural.cache_dir;
  for (const std::uint64_t seed : scenes::procedural_seeds(config.procedural))
    catalog.objects.push_back(scenes::procedural_object(seed, config.procedural.cache_dir));
  if (!config.catalog.empty()) {
    std::ifstream in(config.catalog);
    if (!in) throw core::InputError(config.catalog, "cannot read object catalog");
    std::stringstream text;
    text << in.rdbuf();
    for (auto& o : parse_catalog(text.str(), config.catalog, config.mesh_dir).objects) {
      catalog.objects.push_back(o);
    }
  }
  return catalog;
}

std::vector<std::string> expand_object_names(const std::vector<std::string>& names,
                                             const scenes::ObjectCatalog& catalog,
                                             const std::string& where) {
  std::vector<std::string> expanded;
  for (const std::string& name : names) {
    if (name != "procedural") {
      expanded.push_back(name);
      continue;
    }
    const std::size_t before = expanded.size();
    for (const scenes::ObjectSpec& o : catalog.objects)
      if (scenes::parse_procedural_name(o.name)) expanded.push_back(o.name);
    if (expanded.size() == before) {
      throw core::InputError(where,
                             "'procedural' stands for the configured procedural objects, "
                             "but objects.procedural.count is 0");
    }
  }
  return expanded;
}

sim::ErrorCase parse_case_option(const std::string& text) {
  const auto error_case = sim::error_case_from_string(text);
  if (!error_case)
    throw core::InputError("--case",
                           "must be none, noise, bad_init or occlusion, got '" + text + "'");
  return *error_case;
}

void apply_sensor_option(const std::string& text, sim::SampleConfig& sample) {
  if (text == "stereo") {
    sample.depth_model = sim::DepthModel::stereo;
  } else if (text == "parametric") {
    sample.depth_model = sim::DepthModel::parametric;
  } else if (!text.empty()) {
    throw core::InputError("--sensor", "must be parametric or stereo, got '" + text + "'");
  }
}

std::string to_yaml(const RenderConfig& config) {
  const sim::SceneGeneratorConfig& s = config.sample.scene;
  const sim::DepthSensorConfig& d = config.sample.sensor;
  const sim::ErrorCaseConfig& c = config.sample.cases;
  const sim::ReflectiveConfig& n = c.noise;
  std::ostringstream os;
  os.precision(8);
  os << std::boolalpha;
  std::string distractors;
  for (const auto& name : s.distractors) distractors += (distractors.empty() ? "" : ", ") + name;
  os << "scene:\n  target: " << s.target << "\n  distractors: [" << distractors << "]\n"
     << "  distractor_count: " << s.distractor_count << "\n  position_jitter: " << s.position_jitter
     << "\n  yaw_jitter: " << s.yaw_jitter << "\n  camera_distance_min: " << s.camera_distance_min
     << "\n  camera_distance_max: " << s.camera_distance_max
     << "\n  camera_elevation_min: " << s.camera_elevation_min
     << "\n  camera_elevation_max: " << s.camera_elevation_max << "\n  fovy: " << s.fovy
     << "\n  width: " << s.width << "\n  height: " << s.height << "\n  baseline: " << s.baseline
     << "\n";
  const sim::StereoSensorConfig& st = config.sample.stereo;
  os << "stereo:\n  preset: " << config.sample.stereo_preset
     << "\n  pattern_density: " << st.pattern_density
     << "\n  projector_power: " << st.projector_power << "\n  ambient: " << st.ambient
     << "\n  albedo: " << st.albedo << "\n  speckle_sigma: " << st.speckle_sigma
     << "\n  thermal_sigma: " << st.thermal_sigma << "\n  min_signal: " << st.min_signal
     << "\n  min_depth: " << st.min_depth << "\n  max_depth: " << st.max_depth
     << "\n  rectification_x: " << st.rectification_x
     << "\n  rectification_y: " << st.rectification_y << "\n  unit_seed: " << st.unit_seed
     << "\n  max_disparity: " << st.matcher.max_disparity
     << "\n  census_window: " << st.matcher.census_window
     << "\n  aggregation_window: " << st.matcher.aggregation_window << "\n  p1: " << st.matcher.p1
     << "\n  p2: " << st.matcher.p2 << "\n  uniqueness: " << st.matcher.uniqueness
     << "\n  lr_max_difference: " << st.matcher.lr_max_difference
     << "\n  median: " << st.matcher.median << "\n  threads: " << st.matcher.threads << "\n";
  os << "sensor:\n  model: "
     << (config.sample.depth_model == sim::DepthModel::stereo ? "stereo" : "parametric")
     << "\n  lateral_noise: " << d.lateral_noise << "\n  axial_noise: " << d.axial_noise
     << "\n  quantization: " << d.quantization << "\n  subpixel: " << d.subpixel
     << "\n  flying_pixels: " << d.flying_pixels << "\n  discontinuity: " << d.discontinuity
     << "\n  flying_probability: " << d.flying_probability << "\n  dropout: " << d.dropout
     << "\n  dropout_base: " << d.dropout_base << "\n  dropout_angle: " << d.dropout_angle
     << "\n  dropout_grazing: " << d.dropout_grazing << "\n  stereo_shadow: " << d.stereo_shadow
     << "\n  shadow_tolerance: " << d.shadow_tolerance << "\n  min_range: " << d.min_range
     << "\n  max_range: " << d.max_range << "\n";
  os << "cases:\n  hypothesis:" << hypothesis_offsets_yaml(c.hypothesis, "    ")
     << "\n  visible_min: " << c.visible_min << "\n  visible_max: " << c.visible_max
     << "\n  occlusion_attempts: " << c.occlusion_attempts
     << "\n  noise:\n    patches_min: " << n.patches_min << "\n    patches_max: " << n.patches_max
     << "\n    radius_min: " << n.radius_min << "\n    radius_max: " << n.radius_max
     << "\n    displacement_min: " << n.displacement_min
     << "\n    displacement_max: " << n.displacement_max
     << "\n    nearer_probability: " << n.nearer_probability
     << "\n    hole_probability: " << n.hole_probability
     << "\n    outlier_probability: " << n.outlier_probability
     << "\n    outlier_range: " << n.outlier_range
     << "\n    shifted_patches_min: " << n.shifted_patches_min
     << "\n    shifted_patches_max: " << n.shifted_patches_max
     << "\n    shift_radius_min: " << n.shift_radius_min
     << "\n    shift_radius_max: " << n.shift_radius_max << "\n    shift_min: " << n.shift_min
     << "\n    shift_max: " << n.shift_max << "\n";
  os << "objects:\n  catalog: '" << config.catalog << "'\n  mesh_dir: '" << config.mesh_dir
     << "'\n";
  // The procedural block only where it differs from the default (the hash of older configs stays).
  const scenes::ProceduralConfig& p = config.procedural;
  if (p.count > 0 || p.seed != 0 || !p.cache_dir.empty() ||
      p.families != scenes::ProceduralConfig{}.families) {
    std::string families;
    for (const auto f : p.families)
      families += (families.empty() ? "" : ", ") + scenes::to_string(f);
    os << "  procedural:\n    count: " << p.count << "\n    seed: " << p.seed << "\n    families: ["
       << families << "]\n    cache_dir: '" << p.cache_dir << "'\n";
  }
  os << "simulation:\n  settle_time: " << config.sample.settle_time
     << "\n  occluder_scale: " << config.sample.occluder_scale
     << "\n  crop_margin: " << config.sample.crop_margin
     << "\n  crop_floor: " << config.sample.crop_floor << "\n";
  return os.str();
}

}  // namespace posetriage::experiments::config
