// Simulated frame cost: MuJoCo + OSMesa render of a 640x480 scene, the parametric depth sensor
// and back-projection, per stage and for the whole frame, and the active-stereo model per
// preset, on the built-in cracker box scene.
//
//   LP_NUM_THREADS=1 build/posetriage_render_bench    (one thread: llvmpipe rasterises on
//                                                      all cores unless told otherwise)
//
// bm_stereo/<preset>/<threads> runs the matcher (and the IR synthesis) on that many threads.

#include <benchmark/benchmark.h>

#include <memory>

#include "core/geometry/point_cloud.hpp"
#include "sim/active_stereo.hpp"
#include "sim/depth_sensor.hpp"
#include "sim/sample.hpp"
#include "sim/scene_generator.hpp"
#include "sim/world.hpp"

namespace {

using namespace posetriage;

scenes::ObjectCatalog catalog() {
  scenes::ObjectSpec box;
  box.name = "cracker_box";
  box.shape = scenes::ShapeKind::box;
  box.size = Eigen::Vector3d(0.060, 0.158, 0.210);
  box.mass = 0.411;
  return scenes::ObjectCatalog{{box}};
}

// One settled scene shared by every benchmark.
sim::SimWorld& world() {
  static const std::unique_ptr<sim::SimWorld> w = [] {
    auto created = std::make_unique<sim::SimWorld>(
        sim::generate_scene(catalog(), sim::SceneGeneratorConfig{}, 1, 0));
    created->settle(1.0);
    return created;
  }();
  return *w;
}

void bm_render_depth(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(world().render(false));
}

void bm_render_rgb_depth_projector(benchmark::State& state) {
  for (auto _ : state) {
    benchmark::DoNotOptimize(world().render(true));
    benchmark::DoNotOptimize(world().render(false, true, true));
  }
}

void bm_sensor(benchmark::State& state) {
  const sim::LabeledView camera = world().render(false);
  const sim::LabeledView projector = world().render(false, true, true);
  const Eigen::Isometry3d T_cam_projector = camera.T_world_cam.inverse() * projector.T_world_cam;
  const sim::DepthSensorConfig config;
  std::uint64_t seed = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(sim::apply_depth_sensor(camera.depth, camera.camera, &projector.depth,
                                                     T_cam_projector, config, ++seed));
  }
}

void bm_back_projection(benchmark::State& state) {
  const sim::LabeledView camera = world().render(false);
  core::geometry::PointCloud points;
  std::vector<std::int32_t> ids;
  for (auto _ : state) {
    sim::back_project_labeled(camera.depth, camera.object_id, camera.camera, points, ids);
    benchmark::DoNotOptimize(points);
  }
}

// The whole frame: camera (RGB + depth + ids) and projector views, sensor, back-projection.
void bm_frame(benchmark::State& state) {
  const sim::DepthSensorConfig config;
  core::geometry::PointCloud points;
  std::vector<std::int32_t> ids;
  std::uint64_t seed = 0;
  for (auto _ : state) {
    const sim::LabeledView camera = world().render(true);
    const sim::LabeledView projector = world().render(false, true, true);
    const core::geometry::DepthImage depth = sim::apply_depth_sensor(
        camera.depth, camera.camera, &projector.depth,
        camera.T_world_cam.inverse() * projector.T_world_cam, config, ++seed);
    sim::back_project_labeled(depth, camera.object_id, camera.camera, points, ids);
    benchmark::DoNotOptimize(points);
  }
}

// The active-stereo model on the same scene, with the IR pair of a preset: IR renders (left,
// right, projector), pattern lighting and noise, matching, reprojection; the argument is the
// number of threads, the counters are the mean ms of each stage.
void bm_stereo(benchmark::State& state, const std::string& preset_name) {
  scenes::SceneSpec spec = sim::generate_scene(catalog(), sim::SceneGeneratorConfig{}, 1, 0);
  const sim::StereoPreset preset = sim::stereo_preset(preset_name);
  spec.camera.ir_width = preset.width;
  spec.camera.ir_height = preset.height;
  spec.camera.ir_focal = preset.focal;
  spec.camera.ir_baseline = preset.baseline;
  sim::SimWorld stereo_world(spec);
  stereo_world.settle(1.0);
  const core::geometry::PinholeCamera camera = stereo_world.render(false).camera;
  sim::StereoSensorConfig config;
  config.matcher.threads = static_cast<int>(state.range(0));
  // One frame first: the IR renderer's context and the matcher's working memory are made once
  // per thread and then reused by every frame.
  benchmark::DoNotOptimize(sim::stereo_depth(stereo_world, camera, config, 0));
  std::uint64_t seed = 0;
  double render = 0.0, infrared = 0.0, match = 0.0, depth = 0.0;
  for (auto _ : state) {
    const sim::StereoFrame frame = sim::stereo_depth(stereo_world, camera, config, ++seed);
    render += frame.render_ms;
    infrared += frame.infrared_ms;
    match += frame.match_ms;
    depth += frame.depth_ms;
    benchmark::DoNotOptimize(frame);
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["render_ms"] = render / n;
  state.counters["infrared_ms"] = infrared / n;
  state.counters["match_ms"] = match / n;
  state.counters["depth_ms"] = depth / n;
}

}  // namespace

BENCHMARK_CAPTURE(bm_stereo, fast, std::string("fast"))
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(bm_stereo, d415, std::string("d415"))
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(bm_render_depth)->Unit(benchmark::kMillisecond);
BENCHMARK(bm_render_rgb_depth_projector)->Unit(benchmark::kMillisecond);
BENCHMARK(bm_sensor)->Unit(benchmark::kMillisecond);
BENCHMARK(bm_back_projection)->Unit(benchmark::kMillisecond);
BENCHMARK(bm_frame)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
