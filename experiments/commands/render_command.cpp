// posetriage render: one simulated scene of an error case, written as images, clouds and labels.

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/io/cloud_io.hpp"
#include "experiments/commands/commands.hpp"
#include "experiments/config/render_config.hpp"
#include "experiments/io/depth_colour.hpp"
#include "experiments/io/json_pose.hpp"
#include "experiments/io/output_dir.hpp"
#include "experiments/io/png_writer.hpp"
#include "experiments/revision.hpp"
#include "sim/sample.hpp"

namespace posetriage::experiments::commands {

namespace {

struct RenderOptions {
  std::string config;
  std::string error_case = "none";
  std::uint64_t seed = 1;
  std::uint64_t index = 0;
  std::string out;
  std::string sensor;
  std::string object;  ///< the target, overriding scene.target ("" keeps the config's)
  bool force = false;
};

// Depth in millimetres as uint16 (0 = no measurement), as BOP stores it with depth_scale 1.
std::vector<std::uint16_t> depth_mm(const core::geometry::DepthImage& depth) {
  std::vector<std::uint16_t> mm(depth.depth.size());
  for (std::size_t i = 0; i < mm.size(); ++i) {
    mm[i] =
        static_cast<std::uint16_t>(std::clamp(std::lround(depth.depth[i] * 1000.0), 0L, 65535L));
  }
  return mm;
}

// A colour-mapped preview for people (missing depth is black).
std::vector<std::uint8_t> depth_preview(const core::geometry::DepthImage& depth) {
  const auto [lo, hi] = io::depth_range(depth);
  std::vector<std::uint8_t> rgb(depth.depth.size() * 3, 0);
  for (std::size_t i = 0; i < depth.depth.size(); ++i)
    io::colour_depth(depth.depth[i], lo, hi, &rgb[3 * i]);
  return rgb;
}

void write_json(const std::string& path, const nlohmann::json& j) {
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) throw core::InputError(path, "cannot write");
}

// Writes every output of one sample into `dir`.
void write_sample(const std::string& dir, const sim::Sample& s, const RenderOptions& options,
                  const config::RenderConfig& config) {
  const int w = s.clean.depth.width, h = s.clean.depth.height;
  io::write_png_rgb(dir + "/rgb.png", w, h, s.clean.rgb);
  io::write_png_gray16(dir + "/depth.png", w, h, depth_mm(s.depth));
  io::write_png_rgb(dir + "/depth_preview.png", w, h, depth_preview(s.depth));
  std::vector<std::uint16_t> ids(s.clean.object_id.begin(), s.clean.object_id.end());
  io::write_png_gray16(dir + "/seg.png", w, h, ids);
  if (!s.ir_left.pixels.empty()) {
    // The IR pair of the stereo model, for people to look at (grey as RGB).
    for (const auto& [name, ir] :
         {std::pair{"ir_left.png", &s.ir_left}, {"ir_right.png", &s.ir_right}}) {
      std::vector<std::uint8_t> rgb(ir->pixels.size() * 3);
      for (std::size_t i = 0; i < ir->pixels.size(); ++i)
        rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = ir->pixels[i];
      io::write_png_rgb(dir + "/" + name, ir->width, ir->height, rgb);
    }
  }
  core::io::write_point_cloud(dir + "/scene.ply", s.scene);
  core::io::write_point_cloud(dir + "/object.ply", s.target);
  const core::geometry::PinholeCamera& K = s.clean.camera;
  write_json(dir + "/camera.json", {{"width", K.width},
                                    {"height", K.height},
                                    {"K", {{K.fx, 0.0, K.cx}, {0.0, K.fy, K.cy}, {0.0, 0.0, 1.0}}},
                                    {"depth_scale", 1.0},
                                    {"depth_unit", "mm"},
                                    {"T_world_cam", io::matrix_json(s.T_world_cam)}});
  write_json(dir + "/gt.json", {{"case", sim::to_string(s.error_case)},
                                {"label", static_cast<int>(s.error_case)},
                                {"object", s.spec.objects.front().object.name},
                                {"object_id", 1},
                                {"T_cam_object", io::matrix_json(s.T_cam_object)},
                                {"T_cam_object_init", io::matrix_json(s.T_cam_object_init)},
                                {"visible_fraction", s.visible_fraction},
                                {"artifact_pixels", s.artifact_pixels},
                                {"shifted_points", s.shifted_points},
                                {"seed", options.seed},
                                {"index", options.index},
                                {"revision", kGitRevision},
                                {"config", config::to_yaml(config)}});
}

int run_render(const RenderOptions& options) {
  config::RenderConfig config =
      options.config.empty() ? config::RenderConfig{} : config::load_render_config(options.config);
  config::apply_sensor_option(options.sensor, config.sample);
  const sim::ErrorCase error_case = config::parse_case_option(options.error_case);
  if (!options.object.empty()) config.sample.scene.target = options.object;
  const scenes::ObjectCatalog catalog = config::load_catalog(config);
  try {
    catalog.find(config.sample.scene.target);
  } catch (const core::InputError& e) {
    throw core::InputError(options.object.empty() ? "scene.target" : "--object", e.what());
  }
  io::OutputDir out(options.out, options.force);
  const sim::Sample sample =
      sim::make_sample(catalog, config.sample, error_case, options.seed, options.index);
  write_sample(out.dir().string(), sample, options, config);
  out.commit();
  std::cout << "rendered " << sim::to_string(error_case) << " scene (seed " << options.seed
            << ", index " << options.index << ") of '" << sample.spec.objects.front().object.name
            << "' to " << out.target().string() << ": " << sample.target.size()
            << " target points, visible fraction " << sample.visible_fraction << ", render "
            << sample.render_ms << " ms, sensor " << sample.sensor_ms << " ms\n";
  return 0;
}

}  // namespace

void add_render_command(CLI::App& app, std::function<int()>& run) {
  auto options = std::make_shared<RenderOptions>();
  app.add_option("--config", options->config, "render config (YAML), e.g. configs/render.yaml");
  app.add_option("--case", options->error_case, "error case: none, noise, bad_init or occlusion");
  app.add_option("--seed", options->seed, "run seed")->check(whole_number(0));
  app.add_option("--index", options->index, "sample index within the run")->check(whole_number(0));
  app.add_option("--out", options->out, "output folder (must not exist, unless --force)")
      ->required();
  app.add_option("--sensor", options->sensor,
                 "depth sensor model: parametric or stereo (overrides the config)");
  app.add_option("--object", options->object,
                 "target object (catalog name, e.g. procedural/7; overrides scene.target)");
  app.add_flag("--force", options->force, "replace an existing output folder");
  app.callback([&run, options] { run = [options] { return run_render(*options); }; });
}

}  // namespace posetriage::experiments::commands
