// posetriage grasps: an object's grasp set computed, validated in physics and written for a
// person to look at, edit and reuse (a grasp file, and a picture of the grasps from two sides).

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>

#include "core/error.hpp"
#include "core/geometry/point_cloud.hpp"
#include "experiments/commands/commands.hpp"
#include "experiments/config/grasp_file.hpp"
#include "experiments/config/render_config.hpp"
#include "experiments/config/robot_config.hpp"
#include "experiments/config/scene_config.hpp"
#include "experiments/io/output_dir.hpp"
#include "experiments/io/png_writer.hpp"
#include "robot/mujoco/grasp_validation.hpp"
#include "scenes/scene_spec.hpp"
#include "sim/scene_generator.hpp"
#include "sim/world.hpp"

namespace posetriage::experiments::commands {

namespace {

struct GraspsOptions {
  std::string object;
  std::string config = "configs/run.yaml";
  std::string out;
  std::string cache;
  bool force = false;
};

constexpr int kShown = 12;                  // grasps drawn in the picture, best first
constexpr int kWidth = 480, kHeight = 360;  // pixels of each of the two views

// The object at its nominal pose with the first kShown grasps drawn as jaws (two pads and the
// approach line, green for robust to red for not) and two cameras on opposite sides.
scenes::SceneSpec picture_scene(const scenes::ObjectSpec& object,
                                const std::vector<robot::Grasp>& grasps) {
  scenes::SceneSpec spec;
  spec.name = "grasps_" + object.name;
  spec.camera.width = kWidth;
  spec.camera.height = kHeight;
  scenes::PlacedObject placed;
  placed.object = object;
  placed.T_world_object = sim::nominal_target_pose(object);
  spec.objects.push_back(placed);
  const Eigen::AlignedBox3d box = core::geometry::bounds(scenes::surface_mesh(object).vertices);
  const Eigen::Vector3d centre = placed.T_world_object * box.center();
  std::ostringstream geoms;
  geoms.precision(6);
  const auto marker = [&](const Eigen::Isometry3d& T, const Eigen::Vector3d& half,
                          const std::string& rgba) {
    geoms << "    <geom type=\"box\" size=\"" << scenes::mjcf_numbers(half) << "\" pos=\""
          << scenes::mjcf_numbers(T.translation()) << "\" quat=\"" << scenes::mjcf_quat(T.linear())
          << "\" contype=\"0\" conaffinity=\"0\" rgba=\"" << rgba << "\"/>\n";
  };
  for (int k = 0; k < std::min<int>(kShown, static_cast<int>(grasps.size())); ++k) {
    const robot::Grasp& g = grasps[static_cast<std::size_t>(k)];
    const Eigen::Isometry3d T = placed.T_world_object * g.T_object_tcp;
    const double r = std::clamp(g.robustness, 0.0, 1.0);
    std::ostringstream rgba;
    rgba << 1.0 - r << " " << r << " 0.1 0.9";
    for (const double side : {1.0, -1.0}) {
      Eigen::Isometry3d pad = T;
      pad.translate(Eigen::Vector3d(0.0, side * (g.width / 2.0 + 0.003), -0.015));
      marker(pad, Eigen::Vector3d(0.01, 0.003, 0.02), rgba.str());
    }
    Eigen::Isometry3d line = T;
    line.translate(Eigen::Vector3d(0.0, 0.0, -0.08));
    marker(line, Eigen::Vector3d(0.002, 0.002, 0.045), rgba.str());
  }
  // Two views from opposite sides, 40 degrees above the table.
  const double distance = 0.25 + 1.5 * box.sizes().maxCoeff();
  for (const double side : {1.0, -1.0}) {
    const Eigen::Vector3d eye =
        centre + distance * Eigen::Vector3d(side * 0.55, -side * 0.45, 0.7).normalized();
    const Eigen::Isometry3d T = sim::look_at(eye, centre);
    Eigen::VectorXd xyaxes(6);
    xyaxes << T.linear().col(0), -T.linear().col(1);
    geoms << "    <camera name=\"view" << (side > 0 ? "a" : "b") << "\" pos=\""
          << scenes::mjcf_numbers(eye) << "\" xyaxes=\"" << scenes::mjcf_numbers(xyaxes)
          << "\" fovy=\"45\"/>\n";
  }
  spec.extra_bodies = geoms.str();
  return spec;
}

// The two views side by side.
void write_picture(const std::string& path, const scenes::ObjectSpec& object,
                   const std::vector<robot::Grasp>& grasps) {
  sim::SimWorld world(picture_scene(object, grasps));
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(2 * kWidth * kHeight * 3));
  for (int view = 0; view < 2; ++view) {
    const sim::LabeledView v =
        world.render_camera(view == 0 ? "viewa" : "viewb", kWidth, kHeight, true, true, false);
    for (int y = 0; y < kHeight; ++y) {
      std::copy_n(v.rgb.begin() + static_cast<std::ptrdiff_t>(y) * kWidth * 3, kWidth * 3,
                  rgb.begin() + (static_cast<std::ptrdiff_t>(y) * 2 * kWidth + view * kWidth) * 3);
    }
  }
  io::write_png_rgb(path, 2 * kWidth, kHeight, rgb);
}

int run_grasps(const GraspsOptions& options) {
  const config::SceneConfig config = config::load_scene_config(options.config);
  const scenes::ObjectCatalog catalog = config::load_catalog(config.render);
  const scenes::ObjectSpec& object = catalog.find(options.object);
  io::OutputDir out(options.out, options.force);
  const robot::GraspConfig grasping = config::grasp_config(config.robot);
  std::vector<robot::Grasp> grasps;
  std::string summary;
  if (object.shape == scenes::ShapeKind::mesh) {
    robot::mujoco::GraspValidationConfig validation;
    validation.cache_dir = options.cache;
    const robot::mujoco::GraspSet set = robot::mujoco::validated_grasps(
        object, grasping, config::sim_robot_config(config.robot), validation);
    grasps = set.grasps;
    std::ostringstream os;
    os << grasps.size() << " grasps held in physics of " << set.candidates << " sampled ("
       << set.executed << " trials, "
       << (set.loaded ? std::string("read from ") + set.file
                      : std::to_string(set.rests) + " resting poses, " +
                            std::to_string(set.seconds) + " s")
       << ")";
    summary = os.str();
  } else {
    // Built-in shapes: their analytic grasps (not validated).
    scenes::ObjectSpec plain = object;
    plain.grasps.clear();
    grasps = robot::object_grasps(plain, grasping.max_opening - 0.01);
    summary = std::to_string(grasps.size()) + " analytic grasps (not validated)";
  }
  if (grasps.empty()) {
    std::cout << "no grasp fits: no grasp of '" << object.name << "' fits the "
              << grasping.max_opening << " m hand and holds it; nothing written\n";
    return 1;
  }
  std::vector<scenes::AnnotatedGrasp> annotated;
  for (const robot::Grasp& g : grasps) annotated.push_back({g.T_object_tcp, g.width, g.robustness});
  config::write_grasp_file((out.dir() / "grasps.yaml").string(), object.name, true, annotated);
  write_picture((out.dir() / "grasps.png").string(), object, grasps);
  out.commit();
  std::cout << "grasps of '" << object.name << "': " << summary << "; written to "
            << out.target().string() << " (grasps.yaml, grasps.png)\n";
  return 0;
}

}  // namespace

void add_grasps_command(CLI::App& app, std::function<int()>& run) {
  auto options = std::make_shared<GraspsOptions>();
  app.add_option("--object", options->object, "catalog name of the object")->required();
  app.add_option("--config", options->config,
                 "scene config with the objects and robot sections (default configs/run.yaml)");
  app.add_option("--out", options->out, "output folder (must not exist, unless --force)")
      ->required();
  app.add_option("--cache", options->cache,
                 "folder of validated grasp sets, read and written (default: none)");
  app.add_flag("--force", options->force, "replace an existing output folder");
  app.callback([&run, options] { run = [options] { return run_grasps(*options); }; });
}

}  // namespace posetriage::experiments::commands
