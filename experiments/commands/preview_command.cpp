// posetriage preview: ideal, parametric and stereo depth of one scene side by side in one PNG;
// with several --object names, one row per object (a sheet, e.g. of procedural objects).

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "experiments/commands/commands.hpp"
#include "experiments/config/render_config.hpp"
#include "experiments/io/depth_colour.hpp"
#include "experiments/io/png_writer.hpp"
#include "sim/sample.hpp"

namespace posetriage::experiments::commands {

namespace {

struct PreviewOptions {
  std::string config;
  std::string error_case = "none";
  std::uint64_t seed = 1;
  std::uint64_t index = 0;
  std::string out;
  std::vector<std::string> objects;  ///< targets, one row each ("": the config's scene.target)
};

// Paints `depth` into columns [x0, x0 + width) from row y0 of `canvas` on one colour scale for
// all panels of a row.
void paint(std::vector<std::uint8_t>& canvas, int canvas_width, int x0, int y0,
           const core::geometry::DepthImage& depth, float lo, float hi) {
  for (int v = 0; v < depth.height; ++v) {
    for (int u = 0; u < depth.width; ++u) {
      io::colour_depth(depth.at(u, v), lo, hi,
                       &canvas[(static_cast<std::size_t>(y0 + v) * canvas_width + x0 + u) * 3]);
    }
  }
}

int run_preview(const PreviewOptions& options) {
  config::RenderConfig config =
      options.config.empty() ? config::RenderConfig{} : config::load_render_config(options.config);
  const sim::ErrorCase error_case = config::parse_case_option(options.error_case);
  const scenes::ObjectCatalog catalog = config::load_catalog(config);
  std::vector<std::string> targets = options.objects;
  if (targets.empty()) targets.push_back(config.sample.scene.target);
  for (const std::string& name : targets) {
    try {
      catalog.find(name);
    } catch (const core::InputError& e) {
      throw core::InputError("--object", e.what());
    }
  }
  // One row per target: ideal | parametric | stereo, 8 white pixels between panels and rows.
  const int w = config.sample.scene.width, h = config.sample.scene.height, gap = 8;
  const int canvas_width = 3 * w + 2 * gap, rows = static_cast<int>(targets.size());
  const int canvas_height = rows * h + (rows - 1) * gap;
  std::vector<std::uint8_t> canvas(static_cast<std::size_t>(canvas_width) * canvas_height * 3, 255);
  std::string scales;
  for (int row = 0; row < rows; ++row) {
    config.sample.scene.target = targets[static_cast<std::size_t>(row)];
    config.sample.depth_model = sim::DepthModel::parametric;
    const sim::Sample parametric =
        sim::make_sample(catalog, config.sample, error_case, options.seed, options.index);
    config.sample.depth_model = sim::DepthModel::stereo;
    const sim::Sample stereo =
        sim::make_sample(catalog, config.sample, error_case, options.seed, options.index);
    // The colour scale spans the ideal depth, so that errors show as colour shifts.
    const core::geometry::DepthImage& ideal = parametric.clean.depth;
    const auto [lo, hi] = io::depth_range(ideal);
    const int y0 = row * (h + gap);
    for (int v = 0; v < h; ++v) {
      for (int x = 0; x < 3; ++x) {
        std::fill_n(&canvas[(static_cast<std::size_t>(y0 + v) * canvas_width + x * (w + gap)) * 3],
                    w * 3, 0);
      }
    }
    paint(canvas, canvas_width, 0, y0, ideal, lo, hi);
    paint(canvas, canvas_width, w + gap, y0, parametric.depth, lo, hi);
    paint(canvas, canvas_width, 2 * (w + gap), y0, stereo.depth, lo, hi);
    std::ostringstream scale;
    scale << (row ? "; " : "") << targets[static_cast<std::size_t>(row)] << " " << lo << "-" << hi
          << " m";
    scales += scale.str();
  }
  io::write_png_rgb(options.out, canvas_width, canvas_height, canvas);
  std::cout << "wrote " << options.out << ": ideal | parametric | stereo depth of the "
            << options.error_case << " scene (seed " << options.seed << ", index " << options.index
            << "), " << (rows > 1 ? "one row per object, " : "") << "colour scale " << scales
            << "\n";
  return 0;
}

}  // namespace

void add_preview_command(CLI::App& app, std::function<int()>& run) {
  auto options = std::make_shared<PreviewOptions>();
  app.add_option("--config", options->config, "render config (YAML), e.g. configs/render.yaml");
  app.add_option("--case", options->error_case, "error case: none, noise, bad_init or occlusion");
  app.add_option("--seed", options->seed, "run seed")->check(whole_number(0));
  app.add_option("--index", options->index, "sample index within the run")->check(whole_number(0));
  app.add_option("--object", options->objects,
                 "target object(s), one row each (e.g. --object procedural/0 procedural/1; "
                 "default: scene.target)");
  app.add_option("--out", options->out, "output PNG")->required();
  app.callback([&run, options] { run = [options] { return run_preview(*options); }; });
}

}  // namespace posetriage::experiments::commands
