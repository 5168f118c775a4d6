// posetriage refine: the estimate -> detect -> attribute -> mitigate loop on recorded frames in
// the BOP layout, from another estimator's results CSV or from the ground truth moved by a
// known offset; BOP results, traces and (with ground truth) the pose metrics per object.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "core/metrics/pose_error.hpp"
#include "core/pipeline/features.hpp"
#include "core/pipeline/scene_crop.hpp"
#include "core/pipeline/triage_pipeline.hpp"
#include "core/registration/model_index.hpp"
#include "experiments/benchmark/benchmark.hpp"
#include "experiments/bop/bop_dataset.hpp"
#include "experiments/bop/bop_metrics.hpp"
#include "experiments/commands/commands.hpp"
#include "experiments/config/benchmark_config.hpp"
#include "experiments/config/mitigation_config.hpp"
#include "experiments/config/scene_config.hpp"
#include "experiments/dataset/bop_writer.hpp"
#include "experiments/io/json_pose.hpp"
#include "experiments/io/output_dir.hpp"
#include "experiments/io/progress.hpp"
#include "experiments/loop/methods.hpp"
#include "experiments/revision.hpp"

namespace posetriage::experiments::commands {

namespace {

namespace pl = core::pipeline;
using nlohmann::json;

struct RefineOptions {
  std::string bop;
  std::string split = "test";
  std::string out;
  bool force = false;
  std::string hypotheses;
  std::vector<double> perturb;  // metres, degrees
  std::uint64_t seed = 1;
  std::string method = "posetriage";
  std::string crop = "hypothesis";
  std::string loop_config = "configs/benchmark.yaml";
  std::string scenes, objects;
  int limit = 0;
  bool quiet = false;
};

// "48,49" -> {48, 49}.
std::set<int> id_list(const std::string& text, const std::string& option) {
  std::set<int> ids;
  std::stringstream words(text);
  for (std::string w; std::getline(words, w, ',');) {
    if (w.empty() || w.find_first_not_of("0123456789") != std::string::npos || w.size() > 9) {
      throw core::InputError(option, "must be a comma-separated list of ids, got '" + text + "'");
    }
    ids.insert(std::stoi(w));
  }
  return ids;
}

// One hypothesis to refine: where it comes from and, with ground truth, the instance it is of.
struct Hypothesis {
  std::size_t image = 0;  // index into the dataset's images
  int obj_id = 0;
  double score = 1.0;
  Eigen::Isometry3d T_init = Eigen::Isometry3d::Identity();
  const bop::BopGroundTruth* truth = nullptr;
};

// The ground truth moved by exactly `metres` in a random direction and turned by `degrees` about
// a random axis through the object's origin; the draw depends only on (seed, scene, image, gt).
Eigen::Isometry3d perturbed(const Eigen::Isometry3d& T, double metres, double degrees,
                            std::uint64_t seed, const bop::BopImage& image, int gt_index) {
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(image.scene_id),
                    static_cast<std::uint32_t>(image.im_id), static_cast<std::uint32_t>(gt_index)};
  std::mt19937_64 rng(seq);
  std::normal_distribution<double> normal;
  const auto direction = [&] {
    Eigen::Vector3d d;
    do d = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    while (d.norm() < 1e-9);
    return d.normalized();
  };
  Eigen::Isometry3d out = T;
  const Eigen::Vector3d axis = direction();
  out.linear() = Eigen::AngleAxisd(degrees * M_PI / 180.0, axis).toRotationMatrix() * T.linear();
  out.translation() = T.translation() + metres * direction();
  return out;
}

// The hypotheses of the run, each matched to a ground-truth instance where there is one.
std::vector<Hypothesis> make_hypotheses(const RefineOptions& o, bop::BopDataset& data,
                                        const bop::BopSelection& selection) {
  std::vector<Hypothesis> out;
  const auto& images = data.images();
  if (!o.hypotheses.empty()) {
    std::map<std::pair<int, int>, std::size_t> index;
    for (std::size_t i = 0; i < images.size(); ++i)
      index[{images[i].scene_id, images[i].im_id}] = i;
    for (const bop::BopEstimate& e : bop::read_bop_results(o.hypotheses)) {
      if (!selection.scenes.empty() && !selection.scenes.count(e.scene_id)) continue;
      if (!selection.objects.empty() && !selection.objects.count(e.obj_id)) continue;
      const auto at = index.find({e.scene_id, e.im_id});
      if (at == index.end()) {
        throw core::InputError(o.hypotheses, "scene " + std::to_string(e.scene_id) + " image " +
                                                 std::to_string(e.im_id) + " is not in " + o.bop +
                                                 "/" + o.split);
      }
      Hypothesis h;
      h.image = at->second;
      h.obj_id = e.obj_id;
      h.score = e.score;
      h.T_init = e.T_cam_object;
      // The instance of the same object nearest to the hypothesis.
      double best = std::numeric_limits<double>::infinity();
      for (const bop::BopGroundTruth& t : images[h.image].truth) {
        const double d = (t.T_cam_object.translation() - h.T_init.translation()).norm();
        if (t.obj_id == h.obj_id && d < best) best = d, h.truth = &t;
      }
      data.object(h.obj_id);  // an obj_id without a model is refused before any work
      out.push_back(h);
    }
  } else {
    if (!data.has_truth())
      throw core::InputError("--perturb",
                             "needs scene_gt.json in the split (or give --hypotheses)");
    for (std::size_t i = 0; i < images.size(); ++i) {
      for (const bop::BopGroundTruth& t : images[i].truth) {
        Hypothesis h;
        h.image = i;
        h.obj_id = t.obj_id;
        h.truth = &t;
        h.T_init =
            perturbed(t.T_cam_object, o.perturb[0], o.perturb[1], o.seed, images[i], t.gt_index);
        data.object(h.obj_id);
        out.push_back(h);
      }
    }
  }
  if (o.limit > 0 && static_cast<int>(out.size()) > o.limit)
    out.resize(static_cast<std::size_t>(o.limit));
  return out;
}

// What one hypothesis gave.
struct Refined {
  Hypothesis h;
  Eigen::Isometry3d T_icp = Eigen::Isometry3d::Identity(), T_final = Eigen::Isometry3d::Identity();
  double ms = 0.0, icp_ms = 0.0, crop_ms = 0.0;
  std::size_t crop_points = 0, target_points = 0;
  json trace;
  bool detected = false, detector_ran = false;  // the detector's first verdict on the ICP estimate
  std::string attributed;                       // the first attribution, "" if none
  std::string decision;
  int width = 640;  // of the image, pixels (MSPD)
  json crop;        // what the hypothesis crop found
};

int refine(const RefineOptions& o) {
  // Options first: nothing is read or written before they make sense.
  if (o.method != "icp" && o.method != "posetriage")
    throw core::InputError("--method", "must be icp or posetriage, got '" + o.method + "'");
  if (o.crop != "mask" && o.crop != "hypothesis")
    throw core::InputError("--crop", "must be mask or hypothesis, got '" + o.crop + "'");
  if (o.hypotheses.empty() == o.perturb.empty()) {
    throw core::InputError("refine",
                           "give either --hypotheses RESULTS.csv or --perturb METRES DEGREES");
  }
  if (!o.perturb.empty() &&
      (o.perturb.size() != 2 || !(o.perturb[0] >= 0.0 && o.perturb[0] <= 1.0) ||
       !(o.perturb[1] >= 0.0 && o.perturb[1] <= 180.0))) {
    throw core::InputError("--perturb", "needs METRES in [0, 1] and DEGREES in [0, 180]");
  }
  const config::BenchmarkConfig loop = config::load_benchmark_config(o.loop_config);
  const config::SceneConfig scene = config::load_scene_config(loop.scene_config);
  io::OutputDir out(o.out, o.force);
  bop::BopSelection selection;
  if (!o.scenes.empty()) selection.scenes = id_list(o.scenes, "--scenes");
  if (!o.objects.empty()) selection.objects = id_list(o.objects, "--objects");
  bop::BopDataset data(o.bop, o.split, selection, scene.registration.model.points);
  if (o.crop == "mask" && !data.has_truth())
    throw core::InputError("--crop", "mask needs scene_gt.json and mask_visib/");
  const std::vector<Hypothesis> hypotheses = make_hypotheses(o, data, selection);
  if (hypotheses.empty())
    throw core::InputError("refine", "no hypothesis to refine in the selection");

  // The loop as the benchmark runs it: the scene config's ICP, metrics and target cloud; the
  // shipped models; the offline mitigations (next-best-view needs a robot: occlusion is
  // reported as needing a new view and the pipeline's policy goes on).
  const config::Method method =
      o.method == "icp" ? config::Method::icp : config::Method::posetriage;
  loop::LoopMethods methods(loop, {method}, scene);
  std::map<int, std::unique_ptr<core::registration::ModelIndex>> indices;

  std::vector<Refined> results;
  io::Progress progress(static_cast<int>(hypotheses.size()), 0, !o.quiet, "hypotheses");
  std::size_t loaded = static_cast<std::size_t>(-1);
  core::geometry::DepthImage depth;
  std::shared_ptr<const core::geometry::DepthImage> shared_depth;  // for the visibility test
  for (const Hypothesis& h : hypotheses) {
    const bop::BopImage& image = data.images()[h.image];
    if (h.image != loaded) {
      depth = data.depth(image);
      shared_depth = std::make_shared<const core::geometry::DepthImage>(depth);
      loaded = h.image;
    }
    const bop::BopObject& object = data.object(h.obj_id);
    auto& index = indices[h.obj_id];
    if (!index)
      index =
          std::make_unique<core::registration::ModelIndex>(object.points, scene.registration.index);
    Refined r;
    r.h = h;
    r.width = depth.width;
    const auto start = std::chrono::steady_clock::now();
    // The target cloud, as the simulator's: crop, isolated points out, farthest points to N.
    pl::Observation obs;
    obs.model = index.get();
    obs.T_scene_model_init = h.T_init;
    obs.depth = shared_depth;
    obs.camera = image.camera;
    core::geometry::PointCloud crop;
    if (o.crop == "mask") {
      if (h.truth == nullptr)
        throw core::InputError(o.hypotheses,
                               "--crop mask: a hypothesis matches no annotated instance");
      crop = pl::crop_mask(depth, image.camera,
                           data.visible_mask(image, h.truth->gt_index, depth.width, depth.height));
    } else {
      std::vector<Eigen::Vector3d> placed;
      placed.reserve(object.points.size());
      for (const Eigen::Vector3d& p : object.points) placed.push_back(h.T_init * p);
      const pl::HypothesisCrop c = pl::crop_around_hypothesis(
          depth, image.camera, h.T_init * object.centre, 0.5 * object.diameter * 1.25, placed);
      crop = c.cloud;
      obs.up_scene = c.up_cam;
      if (c.plane_removed) obs.support = core::mitigation::SupportPlane{c.up_cam, c.plane_offset};
      r.crop = {{"sphere_points", c.sphere_points},
                {"plane_removed", c.plane_removed},
                {"components", c.components},
                {"overlapped", c.overlapped}};
    }
    r.crop_points = crop.size();
    obs.scene = pl::target_cloud(crop, config::target_cloud_config(scene.dataset));
    r.target_points = obs.scene.size();
    r.crop_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    loop::MethodScene recorded;  // no robot, no truth: what a recorded frame has
    const pl::TriageResult result = methods.run(method, obs, recorded);
    r.ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    r.icp_ms = result.ms.estimate + result.ms.metrics;
    r.T_icp = result.T_icp;
    r.T_final = result.T_scene_model;
    r.decision = std::string(pl::to_string(result.decision));
    r.trace = benchmark::trace_json(result);
    for (const pl::StageRecord& s : result.trace) {
      if (s.stage == pl::Stage::detect && s.round == 0)
        r.detector_ran = true, r.detected = s.decision == "accept";
      if (s.stage == pl::Stage::attribute && r.attributed.empty()) r.attributed = s.decision;
    }
    results.push_back(std::move(r));
    progress.tick(true);
  }
  progress.finish();

  // BOP results: the method's poses; time is per image (the sum over its hypotheses), as BOP has
  // it.
  std::map<std::pair<int, int>, double> image_seconds;
  for (const Refined& r : results) {
    const bop::BopImage& image = data.images()[r.h.image];
    image_seconds[{image.scene_id, image.im_id}] += r.ms / 1000.0;
  }
  std::vector<bop::BopEstimate> estimates;
  std::string traces;
  for (const Refined& r : results) {
    const bop::BopImage& image = data.images()[r.h.image];
    bop::BopEstimate e;
    e.scene_id = image.scene_id;
    e.im_id = image.im_id;
    e.obj_id = r.h.obj_id;
    e.score = r.h.score;
    e.T_cam_object = r.T_final;
    e.time = image_seconds[{image.scene_id, image.im_id}];
    estimates.push_back(e);
    json line = {{"scene_id", image.scene_id},
                 {"im_id", image.im_id},
                 {"obj_id", r.h.obj_id},
                 {"gt_index", r.h.truth ? r.h.truth->gt_index : -1},
                 {"T_init", io::matrix_json(r.h.T_init)},
                 {"crop_points", r.crop_points},
                 {"crop", r.crop},
                 {"target_points", r.target_points},
                 {"crop_ms", r.crop_ms},
                 {"ms", r.ms},
                 {"decision", r.decision},
                 {"trace", r.trace}};
    traces += line.dump() + "\n";
  }
  const std::string method_name = o.method == "icp" ? "icp" : "posetriage";
  dataset::write_file_atomic(
      (out.dir() / ("posetriage_" + data.name() + "-" + o.split + ".csv")).string(),
      bop::bop_results_csv(estimates));
  dataset::write_file_atomic((out.dir() / "traces.jsonl").string(), traces);

  // With ground truth: the pose metrics of the hypotheses, plain ICP and the method.
  std::vector<double> ms;
  for (const Refined& r : results) ms.push_back(r.ms);
  std::sort(ms.begin(), ms.end());
  const double median_ms = ms[ms.size() / 2];
  std::cout << "refined " << results.size() << " hypotheses with " << method_name << ": median "
            << median_ms << " ms per hypothesis (crop included)\n";
  if (data.has_truth()) {
    bop::MetricsTable table;
    for (const Refined& r : results) {
      if (r.h.truth == nullptr) continue;
      const bop::BopObject& object = data.object(r.h.obj_id);
      const bop::BopImage& image = data.images()[r.h.image];
      table.add(object, image, r.width, "hypothesis", r.h.T_init, r.h.truth->T_cam_object);
      table.add(object, image, r.width, "icp", r.T_icp, r.h.truth->T_cam_object);
      if (o.method == "posetriage") {
        table.add(object, image, r.width, "posetriage", r.T_final, r.h.truth->T_cam_object);
        const bool icp_ok =
            core::metrics::adds_error(object.points, r.T_icp, r.h.truth->T_cam_object) < 0.01;
        if (r.detector_ran) table.add_detection(r.detected, icp_ok);
        table.add_attribution(r.attributed.empty() ? "accepted" : r.attributed);
      }
    }
    json metrics = table.json_summary();
    metrics["dataset"] = data.name();
    metrics["split"] = o.split;
    metrics["method"] = method_name;
    metrics["crop"] = o.crop;
    metrics["hypotheses"] =
        o.hypotheses.empty()
            ? json{{"perturb_m", o.perturb[0]}, {"perturb_deg", o.perturb[1]}, {"seed", o.seed}}
            : json{{"results", o.hypotheses}};
    metrics["ms_median"] = median_ms;
    metrics["revision"] = kGitRevision;
    dataset::write_file_atomic((out.dir() / "metrics.json").string(), metrics.dump(2) + "\n");
    const std::string report = table.markdown(
        "# posetriage refine on " + data.name() + "/" + o.split + "\n\n" +
        std::to_string(results.size()) + " hypotheses, " +
        (o.hypotheses.empty() ? "the ground truth moved by " + core::format_number(o.perturb[0]) +
                                    " m and " + core::format_number(o.perturb[1]) + " deg"
                              : "from " + o.hypotheses) +
        ", crop " + o.crop + ", median " + core::format_number(median_ms) +
        " ms per hypothesis, revision " + kGitRevision + "\n\n");
    dataset::write_file_atomic((out.dir() / "report.md").string(), report);
    std::cout << report;
  }
  out.commit();
  std::cout << "wrote " << out.target().string() << "/\n";
  return 0;
}

}  // namespace

void add_refine_command(CLI::App& app, std::function<int()>& run) {
  auto o = std::make_shared<RefineOptions>();
  app.add_option("--bop", o->bop, "BOP dataset folder (models/, SPLIT/SCENE/...)")->required();
  app.add_option("--split", o->split, "the split folder (test, val, train, ...)");
  app.add_option("--out", o->out,
                 "output folder: BOP results CSV, traces.jsonl, metrics.json, report.md")
      ->required();
  app.add_flag("--force", o->force, "replace an existing, non-empty output folder");
  app.add_option("--hypotheses", o->hypotheses,
                 "a BOP results CSV of another estimator (scene_id,im_id,obj_id,score,R,t,time)");
  app.add_option("--perturb", o->perturb,
                 "the ground truth moved by METRES and turned by DEGREES (random directions)")
      ->expected(2);
  app.add_option("--seed", o->seed, "--perturb: the offsets' seed")->check(whole_number(0));
  app.add_option("--method", o->method,
                 "icp or posetriage (the triage loop with the shipped models)");
  app.add_option("--crop", o->crop,
                 "hypothesis (points around it, support plane removed) or mask (mask_visib)");
  app.add_option("--loop-config", o->loop_config,
                 "benchmark config naming the scene config, models and mitigations");
  app.add_option("--scenes", o->scenes, "only these scene ids, e.g. 48,49");
  app.add_option("--objects", o->objects, "only these obj_ids, e.g. 1,5");
  app.add_option("--limit", o->limit, "at most this many hypotheses")->check(whole_number(1));
  app.add_flag("--quiet", o->quiet, "no progress bar");
  app.callback([&run, o] { run = [o] { return refine(*o); }; });
}

}  // namespace posetriage::experiments::commands
