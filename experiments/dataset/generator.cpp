#include "experiments/dataset/generator.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "core/geometry/kdtree.hpp"
#include "core/geometry/sampling.hpp"
#include "core/metrics/alignment.hpp"
#include "core/metrics/pose_error.hpp"
#include "core/pipeline/features.hpp"
#include "core/registration/icp.hpp"
#include "core/registration/model_index.hpp"
#include "experiments/dataset/bop_writer.hpp"
#include "experiments/dataset/dataset_folder.hpp"
#include "experiments/dataset/dataset_layout.hpp"
#include "experiments/dataset/dataset_readme.hpp"
#include "experiments/dataset/h5_file.hpp"
#include "experiments/dataset/sample_table.hpp"
#include "experiments/dataset/worker_pool.hpp"
#include "experiments/io/progress.hpp"
#include "experiments/io/sha256.hpp"
#include "experiments/loop/object_models.hpp"
#include "experiments/loop/robot_setup.hpp"
#include "experiments/revision.hpp"
#include "robot/grasp.hpp"
#include "robot/mujoco/sim_backend.hpp"
#include "robot/mujoco/sim_robot.hpp"
#include "sim/renderer.hpp"
#include "sim/sample.hpp"
#include "sim/scene_generator.hpp"

namespace posetriage::experiments::dataset {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr std::uint64_t kDrawStream = 16;  // sample.cpp's streams are 0-5

// ---- objects -----------------------------------------------------------------------------------

// What ICP, the metrics and ADD(-S) need of one object. The mesh and the model cloud are made
// for every object at the start (the BOP models and the HDF5 hold them); the model index and the
// k-d tree, megabytes and tens of milliseconds each, when a sample first needs them.
struct ObjectModel {
  BopModel bop;
  std::vector<Eigen::Vector3d> points;  // model cloud P_M (object frame)
  std::unique_ptr<core::registration::ModelIndex> index;
  std::unique_ptr<core::geometry::KdTree> tree;
};

// How many objects a process keeps the index and tree of; the least recently drawn loses them.
constexpr std::size_t kHeldModels = 16;

// Case and target of sample i, from its own stream (independent of the split).
std::pair<sim::ErrorCase, std::size_t> draw_sample(const config::DatasetSettings& d,
                                                   std::size_t targets, std::uint64_t seed,
                                                   std::uint64_t i) {
  std::mt19937_64 rng(sim::stream_seed(seed, i, kDrawStream));
  const double total = std::accumulate(d.case_weights.begin(), d.case_weights.end(), 0.0);
  double x = static_cast<double>(rng() >> 11) * 0x1.0p-53 * total;
  int c = 0;
  while (c < 3 && (x >= d.case_weights[c] || d.case_weights[c] == 0.0)) x -= d.case_weights[c++];
  while (d.case_weights[c] == 0.0) --c;  // rounding at the top end
  return {static_cast<sim::ErrorCase>(c), static_cast<std::size_t>(rng() % targets)};
}

// ---- one run -----------------------------------------------------------------------------------

class Generation {
 public:
  Generation(config::SceneConfig config, const GenerateOptions& options)
      : config_(std::move(config)), options_(options), layout_{fs::path(options.out)} {
    catalog_ = config::load_catalog(config_.render);
    std::vector<std::string> names =
        config::expand_object_names(config_.dataset.objects, catalog_, "dataset.objects");
    if (names.empty()) names.push_back(config_.render.sample.scene.target);
    std::set<std::string> all(names.begin(), names.end());
    all.insert(config_.render.sample.scene.distractors.begin(),
               config_.render.sample.scene.distractors.end());
    int unlisted = 0;
    for (const std::string& name : all) {
      const scenes::ObjectSpec& spec = catalog_.find(name);
      auto m = std::make_unique<ObjectModel>();
      // BOP ids: the catalog's order, then procedural objects it does not list in name order.
      const auto listed = std::find_if(catalog_.objects.begin(), catalog_.objects.end(),
                                       [&](const scenes::ObjectSpec& o) { return &o == &spec; });
      m->bop.obj_id = listed != catalog_.objects.end()
                          ? static_cast<int>(listed - catalog_.objects.begin()) + 1
                          : static_cast<int>(catalog_.objects.size()) + ++unlisted;
      m->bop.spec = &spec;
      m->bop.mesh = scenes::surface_mesh(spec);  // a missing mesh file fails here, before any work
      m->points = loop::model_cloud(m->bop.mesh, config_.registration.model);
      by_name_[name] = &m->bop;
      models_[name] = std::move(m);
    }
    for (const std::string& name : names) targets_.push_back(models_.at(name).get());
    size_ = shard_size(config_.dataset.num_samples, options_.shard, options_.shards);
    chunks_ = (size_ + config_.dataset.chunk_size - 1) / config_.dataset.chunk_size;
  }

  void run(std::ostream& report);

 private:
  void prepare_folder();
  std::vector<int> pending_chunks() const;
  void run_chunks(const std::vector<int>& chunks, std::atomic<int>& next, const SampleTick& tick);
  void run_chunk(int chunk, const std::function<void(bool)>& tick);
  void produce(std::uint64_t i, BopSceneWriter& bop, int im_id, SampleTable& table);
  void finalise_shard();
  void write_models(H5File& file) const;
  void build_index(ObjectModel& model);
  json identity() const;

  config::SceneConfig config_;
  GenerateOptions options_;
  DatasetLayout layout_;
  scenes::ObjectCatalog catalog_;
  std::map<std::string, std::unique_ptr<ObjectModel>> models_;
  std::map<std::string, const BopModel*> by_name_;
  std::vector<ObjectModel*> targets_;
  std::deque<ObjectModel*> held_;  // objects holding their index, least recently used first
  int size_ = 0, chunks_ = 0;
  bool camera_written_ = false;
  std::unique_ptr<ShardClaim> claim_;  // the shard's lock, held for the run
  // Mean cost per accepted sample, ms (in this process: one worker only).
  struct {
    double sample = 0, render = 0, sensor = 0, clouds = 0, icp = 0, grasp = 0, images = 0;
    double indices = 0;  // building model indices and trees
    int samples = 0, built = 0;
  } timing_;
};

json Generation::identity() const {
  return {{"format", kDatasetFormat},
          {"version", kDatasetVersion},
          {"config_hash", config::config_hash(config_)},
          {"seed", options_.seed},
          {"num_samples", config_.dataset.num_samples},
          {"shards", options_.shards},
          {"points", config_.dataset.points}};
}

void Generation::prepare_folder() {
  claim_ = std::make_unique<ShardClaim>(layout_, identity(), options_.shard, options_.shards);
  // Every shard writes the same bytes here, so concurrent shards may race harmlessly.
  write_file_atomic(layout_.config().string(), config::to_yaml(config_));
  write_file_atomic(layout_.readme().string(), dataset_readme(config_));
  std::vector<BopModel> bop;
  for (const auto& [name, m] : models_) bop.push_back(m->bop);
  write_bop_models(layout_.bop().string(), bop);
}

std::vector<int> Generation::pending_chunks() const {
  std::vector<int> pending;
  for (int j = 0; j < chunks_; ++j) {
    const fs::path file = layout_.chunk_file(options_.shard, options_.shards, j);
    if (!fs::exists(file)) {
      pending.push_back(j);
      continue;
    }
    // A chunk file that does not read back whole (a crash before its bytes reached the disk) is
    // generated again.
    try {
      SampleTable::read(H5File::open(file.string()));
    } catch (const core::InputError&) {
      std::error_code ec;
      fs::remove(file, ec);
      pending.push_back(j);
    }
  }
  return pending;
}

void Generation::produce(std::uint64_t i, BopSceneWriter& bop, int im_id, SampleTable& table) {
  const auto [error_case, target] = draw_sample(config_.dataset, targets_.size(), options_.seed, i);
  ObjectModel& model = *targets_[target];
  sim::SampleConfig sample_config = config_.render.sample;
  sample_config.scene.target = model.bop.spec->name;
  const auto reject = [&](RejectReason reason) {
    table.rejected_index.push_back(i);
    table.rejected_reason.push_back(static_cast<std::int8_t>(reason));
  };
  sim::Sample s;
  auto start = std::chrono::steady_clock::now();
  const auto lap = [&start](double& total) {
    const auto now = std::chrono::steady_clock::now();
    total += std::chrono::duration<double, std::milli>(now - start).count();
    start = now;
  };
  try {
    s = sim::make_sample(catalog_, sample_config, error_case, options_.seed, i);
    lap(timing_.sample);
    timing_.render += s.render_ms;
    timing_.sensor += s.sensor_ms;
  } catch (const core::InputError& e) {
    if (e.where() == "scene.camera") return reject(RejectReason::not_in_view);
    if (e.where() == "cases.visible_min") return reject(RejectReason::occlusion_failed);
    throw;
  }
  const std::size_t n = static_cast<std::size_t>(config_.dataset.points);
  std::size_t crop_points = 0;
  const core::geometry::PointCloud scene = core::pipeline::target_cloud(
      s.target, config::target_cloud_config(config_.dataset), &crop_points);
  if (scene.size() < n) return reject(RejectReason::few_points);
  if (s.clean_target.size() < n) return reject(RejectReason::few_clean_points);
  const core::geometry::PointCloud clean = core::geometry::select(
      s.clean_target, core::geometry::farthest_point_sampling(s.clean_target.points, n));
  lap(timing_.clouds);
  build_index(model);
  lap(timing_.indices);
  const core::registration::IcpResult icp =
      core::registration::icp(*model.index, scene, s.T_cam_object_init, config_.registration.icp);
  const core::metrics::AlignmentMetrics a = core::metrics::alignment_metrics(
      *model.tree, scene.points, icp.T_scene_model, config_.registration.metrics);
  lap(timing_.icp);
  std::int8_t grasp_outcome = -1;
  double grasp_lift = 0.0;
  if (config_.dataset.grasp_labels) {
    // The same objects at their settled poses, with the arm beside the table (occluders have
    // no contacts and stay out), picked with the plain-ICP estimate.
    loop::use_validated_grasps(*model.bop.spec, config_.robot);
    robot::mujoco::SimRobot arm(robot::mujoco::settled_scene(s),
                                config::sim_robot_config(config_.robot), 0.2);
    const robot::GraspResult g =
        robot::mujoco::execute_grasp(arm, *model.bop.spec, 1, s.T_world_cam * icp.T_scene_model,
                                     config::grasp_config(config_.robot));
    grasp_outcome = static_cast<std::int8_t>(g.outcome);
    grasp_lift = g.lift;
    lap(timing_.grasp);
  }
  bop.add(im_id, s);
  lap(timing_.images);
  ++timing_.samples;

  const auto put_cloud = [](std::vector<float>& column, const core::geometry::PointCloud& cloud) {
    for (const auto& p : cloud.points) {
      for (int k = 0; k < 3; ++k) column.push_back(static_cast<float>(p[k]));
    }
  };
  const auto put_pose = [](std::vector<double>& column, const Eigen::Isometry3d& T) {
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) column.push_back(T(r, c));
    }
  };
  table.sample_index.push_back(i);
  table.sample_seed.push_back(sim::stream_seed(options_.seed, i, 0));
  table.error_case.push_back(static_cast<std::int8_t>(error_case));
  table.object_id.push_back(model.bop.obj_id);
  put_cloud(table.scene_points, scene);
  put_cloud(table.clean_points, clean);
  put_pose(table.T_cam_object, s.T_cam_object);
  put_pose(table.T_cam_object_init, s.T_cam_object_init);
  put_pose(table.T_cam_object_icp, icp.T_scene_model);
  table.fitness_1.push_back(a.fitness_1);
  table.fitness_2.push_back(a.fitness_2);
  table.rmse_inlier.push_back(a.rmse_inlier);
  table.d_model_scene.push_back(a.d_model_scene);
  table.d_scene_model.push_back(a.d_scene_model);
  table.chamfer.push_back(a.chamfer);
  table.add.push_back(core::metrics::add_error(model.points, icp.T_scene_model, s.T_cam_object));
  table.adds.push_back(core::metrics::adds_error(model.points, icp.T_scene_model, s.T_cam_object));
  table.adds_hypothesis.push_back(
      core::metrics::adds_error(model.points, s.T_cam_object_init, s.T_cam_object));
  table.visible_fraction.push_back(s.visible_fraction);
  table.icp_converged.push_back(icp.converged ? 1 : 0);
  table.icp_iterations.push_back(icp.iterations);
  table.crop_points.push_back(static_cast<std::int32_t>(crop_points));
  table.artifact_pixels.push_back(static_cast<std::int32_t>(s.artifact_pixels));
  table.bop_scene_id.push_back(-1);  // set by run_chunk
  table.bop_im_id.push_back(im_id);
  table.grasp_outcome.push_back(grasp_outcome);
  table.grasp_lift.push_back(grasp_lift);
  if (!camera_written_ && !fs::exists(layout_.bop() / "camera.json")) {
    write_bop_camera(layout_.bop().string(), s.clean.camera, config_.dataset.depth_scale);
  }
  camera_written_ = true;
}

void Generation::build_index(ObjectModel& model) {
  const auto held = std::find(held_.begin(), held_.end(), &model);
  if (held != held_.end()) {
    held_.erase(held);
    held_.push_back(&model);
    return;
  }
  model.index =
      std::make_unique<core::registration::ModelIndex>(model.points, config_.registration.index);
  model.tree = std::make_unique<core::geometry::KdTree>(model.points);
  ++timing_.built;
  held_.push_back(&model);
  if (held_.size() > kHeldModels) {
    held_.front()->index.reset();
    held_.front()->tree.reset();
    held_.pop_front();
  }
}

void Generation::run_chunk(int chunk, const std::function<void(bool)>& tick) {
  const int k = options_.shard, m = options_.shards, c = config_.dataset.chunk_size;
  const int scene_id = chunk * m + k;
  const fs::path scene = layout_.scene(scene_id);
  const fs::path partial = layout_.scenes() / (".partial-" + number6(scene_id));
  std::error_code ec;
  fs::remove_all(partial, ec);  // left by a killed attempt
  SampleTable table;
  table.points = config_.dataset.points;
  try {
    BopSceneWriter bop(partial.string(), config_.dataset.depth_scale, by_name_);
    for (int p = chunk * c; p < std::min((chunk + 1) * c, size_); ++p) {
      const std::uint64_t i = static_cast<std::uint64_t>(k) + static_cast<std::uint64_t>(p) * m;
      const std::size_t before = table.size();
      produce(i, bop, static_cast<int>(table.size()), table);
      tick(table.size() > before);
    }
    bop.finish();
  } catch (...) {
    fs::remove_all(partial, ec);  // nothing of an unfinished chunk stays behind
    throw;
  }
  for (auto& id : table.bop_scene_id) id = scene_id;
  // Commit: the chunk file is written aside, the scene folder moved into place, then the chunk
  // file renamed into place: its presence marks the chunk done. A failure before that last
  // rename leaves no trace of the chunk.
  const fs::path file = layout_.chunk_file(k, m, chunk);
  const std::string tmp = file.string() + ".partial-" + std::to_string(::getpid());
  try {
    H5File h5 = H5File::create(tmp);
    table.write(h5);
    h5.close();
    sync_file(tmp);
    fs::remove_all(scene);
    if (table.size() > 0) fs::rename(partial, scene);
    fs::rename(tmp, file);
  } catch (const fs::filesystem_error& e) {
    fs::remove(tmp, ec);
    fs::remove_all(partial, ec);
    fs::remove_all(scene, ec);
    throw core::InputError(file.string(),
                           std::string("cannot commit the chunk: ") + e.code().message());
  } catch (...) {
    fs::remove(tmp, ec);
    fs::remove_all(partial, ec);
    fs::remove_all(scene, ec);
    throw;
  }
  fs::remove_all(partial, ec);  // a chunk without samples has no scene folder
}

// Workers take the next pending chunk from a shared counter, so that none idles while another
// still has a queue.
void Generation::run_chunks(const std::vector<int>& chunks, std::atomic<int>& next,
                            const std::function<void(bool)>& tick) {
  for (int n = next++; n < static_cast<int>(chunks.size()); n = next++)
    run_chunk(chunks[static_cast<std::size_t>(n)], tick);
}

void Generation::write_models(H5File& file) const {
  for (const auto& [name, m] : models_) {
    std::vector<float> points;
    for (const auto& p : m->points) {
      for (int k = 0; k < 3; ++k) points.push_back(static_cast<float>(p[k]));
    }
    const std::string path = "/models/obj_" + number6(m->bop.obj_id);
    file.write(path, points, {m->points.size(), 3});
    file.set_attribute(path, "name", name);
    file.set_attribute(path, "obj_id", static_cast<std::int64_t>(m->bop.obj_id));
  }
}

void Generation::finalise_shard() {
  const int k = options_.shard, m = options_.shards;
  const fs::path file = layout_.shard_file(k, m);
  if (!fs::exists(file)) {
    SampleTable all;
    all.points = config_.dataset.points;
    for (int j = 0; j < chunks_; ++j)
      all.append(SampleTable::read(H5File::open(layout_.chunk_file(k, m, j).string())));
    all.sort_by_index();
    const std::string tmp = file.string() + ".partial-" + std::to_string(::getpid());
    std::error_code ec;
    try {
      H5File h5 = H5File::create(tmp);
      all.write(h5);
      write_models(h5);
      h5.set_attribute("/", "format", std::string("posetriage-samples"));
      h5.set_attribute("/", "version", static_cast<std::int64_t>(kDatasetVersion));
      h5.set_attribute("/", "config_hash", config::config_hash(config_));
      h5.set_attribute("/", "seed", static_cast<std::int64_t>(options_.seed));
      h5.set_attribute("/", "shard", static_cast<std::int64_t>(k));
      h5.set_attribute("/", "shards", static_cast<std::int64_t>(m));
      h5.set_attribute("/", "num_samples", static_cast<std::int64_t>(config_.dataset.num_samples));
      h5.close();
    } catch (...) {
      fs::remove(tmp, ec);
      throw;
    }
    fs::rename(tmp, file, ec);
    if (ec) throw core::InputError(file.string(), "cannot move into place: " + ec.message());
  }
  if (!fs::exists(layout_.shard_record(k, m))) {
    std::map<int, std::string> names;
    for (const auto& [name, model] : models_) names[model->bop.obj_id] = name;
    write_shard_record(layout_, k, m, SampleTable::read(H5File::open(file.string())), names);
  }
  std::error_code ec;
  fs::remove_all(layout_.chunk_dir(k, m), ec);
  fs::remove(layout_.root / ".chunks", ec);  // only if no other shard is still running
}

void Generation::run(std::ostream& report) {
  prepare_folder();
  const int k = options_.shard, m = options_.shards;
  const std::vector<int> pending =
      fs::exists(layout_.shard_file(k, m)) ? std::vector<int>{} : pending_chunks();
  int pending_samples = 0;
  for (int j : pending)
    pending_samples +=
        std::min((j + 1) * config_.dataset.chunk_size, size_) - j * config_.dataset.chunk_size;
  io::Progress progress(size_, size_ - pending_samples, options_.progress);
  const int workers =
      std::max(1, std::min<int>(options_.workers, static_cast<int>(pending.size())));
  try {
    run_workers(
        workers,
        [&](std::atomic<int>& next, const SampleTick& tick) { run_chunks(pending, next, tick); },
        [&progress](bool accepted) { progress.tick(accepted); }, options_.out);
  } catch (...) {
    progress.finish();
    throw;
  }
  progress.finish();
  finalise_shard();
  write_manifest(layout_, identity(), config::to_yaml(config_));

  const json record = read_json(layout_.shard_record(k, m));
  report << "posetriage generate (revision " << kGitRevision << "): " << shard_name(k, m) << " of "
         << options_.out << ", seed " << options_.seed << ", " << size_ << " sample indices, "
         << pending_samples << " generated now in " << std::fixed;
  report.precision(1);
  report << progress.seconds() << " s (" << std::setprecision(2) << progress.rate()
         << " samples/s, " << workers << " worker(s))\n";
  report << "samples: " << record["samples"] << ", rejected: " << record["rejected"] << "\n";
  report << "per case: " << record["per_case"].dump()
         << "\nper object: " << record["per_object"].dump() << "\n";
  if (!record["rejected_by_reason"].empty())
    report << "rejected: " << record["rejected_by_reason"].dump() << "\n";
  if (timing_.samples > 0) {
    const double n = timing_.samples;
    report << "ms per sample: simulation " << timing_.sample / n << " (renders "
           << timing_.render / n << ", sensor and crop " << timing_.sensor / n
           << "), isolated points + FPS " << timing_.clouds / n << ", ICP + metrics "
           << timing_.icp / n << ", grasp " << timing_.grasp / n << ", BOP images "
           << timing_.images / n << ", model indices " << timing_.indices / n << " ("
           << timing_.built << " built for " << models_.size() << " objects)\n";
  }
}

}  // namespace

void generate_dataset(config::SceneConfig config, const GenerateOptions& options,
                      std::ostream& report) {
  if (options.out.empty()) throw core::InputError("--out", "must name a folder");
  if (options.shards < 1) throw core::InputError("--shard", "M of K/M must be >= 1");
  if (options.shard < 0 || options.shard >= options.shards) {
    throw core::InputError("--shard", "K of K/M must satisfy 0 <= K < M, got " +
                                          std::to_string(options.shard) + "/" +
                                          std::to_string(options.shards));
  }
  if (options.workers < 1 || options.workers > 256)
    throw core::InputError("--workers", "must be in [1, 256]");
  if (options.num < 0) throw core::InputError("--num", "must be >= 1");
  if (options.workers > 1 && sim::gl_started_in_this_process()) {
    throw core::InputError("--workers",
                           "worker processes must be started before this process renders "
                           "anything (run generation with workers first, or use one worker)");
  }
  if (options.num > 0) config.dataset.num_samples = options.num;
  // A file size limit (ulimit -f) then fails the write with a clean error instead of a signal.
  std::signal(SIGXFSZ, SIG_IGN);
  Generation(std::move(config), options).run(report);
}

}  // namespace posetriage::experiments::dataset
