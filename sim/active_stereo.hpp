#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "core/geometry/camera.hpp"
#include "sim/stereo_matcher.hpp"
#include "sim/world.hpp"

namespace posetriage::sim {

/// An active-stereo depth camera simulated on the CPU: a dot projector lights the scene, two IR
/// cameras see it, semi-global matching turns the pair into depth. Resolution, focal length and
/// baseline come from the scene's CameraSpec (ir_*), which the presets fill.
struct StereoSensorConfig {
  double pattern_density = 0.12;  ///< share of projector pixels that are dots
  double projector_power = 70.0;  ///< dot irradiance at 1 m, 8-bit units (about 190 at 0.6 m)
  double ambient = 12.0;          ///< 8-bit units of ambient infrared
  double albedo = 0.8;            ///< infrared albedo of every surface
  double speckle_sigma = 0.027;   ///< multiplicative speckle, Gamma-distributed with mean 1
  double thermal_sigma = 0.25;    ///< additive noise, 8-bit units
  double min_signal = 4.0;        ///< 8-bit units: darker 7 x 7 neighbourhoods give no depth
  double min_depth = 0.2;         ///< m, nearer is invalid
  double max_depth = 10.0;        ///< m, farther is invalid
  // The unit's rectification residual (sim/stereo_rectification.hpp), px of the IR images, RMS
  // over the image. Vertical 0.3 px: it brings the plane-fit sub-pixel RMS of the default unit
  // to 0.07-0.08 px, the 0.08 px that Intel's depth-RMS formula uses for a D400 (the simulated
  // rig alone gives 0.03-0.04 px). Horizontal 0.05 px: a depth bias of 0.2 % of z at 1 m in the
  // fast preset, well inside the D400 datasheet's absolute error (<= 2 % at 2 m, 0.25 px here)
  // and of the order of Intel's tare calibration accuracy levels (0.1 / 0.2 % of z).
  double rectification_x = 0.05;  ///< px RMS: horizontal residual, adds to every disparity
  double rectification_y = 0.3;   ///< px RMS: vertical residual, misaligns the matched rows
  std::uint64_t unit_seed = 1;    ///< the simulated camera unit, whose residual it draws
  StereoMatcherConfig matcher;
};

/// Checks the configuration; throws core::InputError("stereo.<key>", ...).
void validate(const StereoSensorConfig& config);

/// Camera presets: resolution, focal length and baseline of the IR pair.
struct StereoPreset {
  std::string name;
  int width;
  int height;
  double focal;
  double baseline;
};
/// "fast" (640 x 360, f 460, b 0.0545 m: half a D415), "d415" (1280 x 720, f 920, b 0.0545 m)
/// or "d435" (848 x 480, f 430, b 0.050 m); throws core::InputError("stereo.preset", ...).
StereoPreset stereo_preset(const std::string& name);

/// The infrared images and the depth they give, with the time of each stage.
struct StereoFrame {
  GrayImage left;
  GrayImage right;
  core::geometry::DepthImage depth;  ///< in the depth camera's frame and resolution (`camera`)
  double render_ms = 0.0;            ///< ideal depth of both IR cameras and the projector
  double infrared_ms = 0.0;          ///< pattern lighting and sensor noise of the IR pair
  double match_ms = 0.0;             ///< semi-global matching
  double depth_ms = 0.0;             ///< signal mask, z = f b / d and reprojection
};

/// Renders the IR pair of `world` (ideal depth of both cameras and the projector), lights it
/// with the dot pattern (the right camera looking through the unit's rectification residual),
/// adds the sensor noise, matches and reprojects the depth into the depth
/// camera (same optical centre as the left IR camera, intrinsics `camera`). Deterministic in
/// `seed`, for every config.matcher.threads. The matcher's working memory is kept per calling
/// thread between frames.
/// `reflective` (may be empty) marks the target's reflective surface (object frame, target id 1;
/// see reflective_region): there the pattern is lost (1) or saturates (2) in the IR images.
StereoFrame stereo_depth(SimWorld& world, const core::geometry::PinholeCamera& camera,
                         const StereoSensorConfig& config, std::uint64_t seed,
                         const std::function<int(const Eigen::Vector3d&)>& reflective = {});

}  // namespace posetriage::sim
