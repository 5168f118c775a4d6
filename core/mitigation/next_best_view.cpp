#include "core/mitigation/next_best_view.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <unordered_map>

#include "core/error.hpp"
#include "core/metrics/alignment.hpp"
#include "core/registration/icp.hpp"
#include "core/timing.hpp"

namespace posetriage::core::mitigation {

std::string_view to_string(ViewPlanner planner) {
  switch (planner) {
    case ViewPlanner::field:
      return "field";
    case ViewPlanner::discrete:
      return "discrete";
  }
  return "unknown";
}

std::optional<ViewPlanner> view_planner_from_string(std::string_view name) {
  if (name == "field") return ViewPlanner::field;
  if (name == "discrete") return ViewPlanner::discrete;
  return std::nullopt;
}

std::vector<Eigen::Vector3d> target_points(const std::vector<Eigen::Vector3d>& view_world,
                                           const TargetRegion& target,
                                           const std::vector<Occluder>& solids,
                                           const NextBestViewConfig& config) {
  std::vector<Eigen::Vector3d> kept;
  const double reach = target.radius + config.crop_margin;
  for (const Eigen::Vector3d& p : view_world) {
    if (!p.allFinite() || (p - target.centre).squaredNorm() > reach * reach) continue;
    if (target.up.dot(p) - target.table_height < config.table_clearance) continue;
    const bool in_occluder = std::any_of(solids.begin(), solids.end(), [&](const Occluder& o) {
      return o.contains(p, config.occluder_margin);
    });
    if (!in_occluder) kept.push_back(p);
  }
  return kept;
}

namespace {

using Clock = std::chrono::steady_clock;

// The table's height along `up`: the most populated 2 mm layer of observed points around and
// below the target (the support plane), or nullopt if none are there.
std::optional<double> table_height(const std::vector<Eigen::Vector3d>& observed,
                                   const TargetRegion& t) {
  constexpr double kLayer = 0.002;
  std::unordered_map<long long, int> layers;
  for (const Eigen::Vector3d& p : observed) {
    const double h = t.up.dot(p);
    if (!p.allFinite() || h > t.up.dot(t.centre)) continue;
    if ((p - t.centre - (h - t.up.dot(t.centre)) * t.up).norm() > t.radius + 0.1) continue;
    ++layers[static_cast<long long>(std::floor(h / kLayer))];
  }
  if (layers.empty()) return std::nullopt;
  const auto best =
      std::max_element(layers.begin(), layers.end(),
                       [](const auto& a, const auto& b) { return a.second < b.second; });
  return (static_cast<double>(best->first) + 0.5) * kLayer;
}

// The target as the estimate places it, world frame; the table through its lowest point unless
// `table` (measured) is given.
TargetRegion target_region(const Input& input, const Eigen::Isometry3d& T_scene_model,
                           std::optional<double> table = std::nullopt) {
  TargetRegion t;
  t.surface = transformed(input.model->points(), input.T_world_scene * T_scene_model);
  t.centre = centroid(t.surface);
  t.up = (input.T_world_scene.linear() * input.up_scene).normalized();
  t.radius = 0.0;
  t.table_height = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p : t.surface) {
    t.radius = std::max(t.radius, (p - t.centre).norm());
    t.table_height = std::min(t.table_height, t.up.dot(p));
  }
  if (table) t.table_height = *table;
  return t;
}

bool near_any(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& points,
              double distance) {
  return std::any_of(points.begin(), points.end(),
                     [&](const Eigen::Vector3d& q) { return (p - q).norm() < distance; });
}

// Camera positions to ask for, best first, none within path_spacing of a `visited` one.
std::vector<Eigen::Vector3d> plan_views(const NextBestViewConfig& config,
                                        const std::vector<Eigen::Vector3d>& observed,
                                        const Eigen::Vector3d& camera, const TargetRegion& target,
                                        const std::vector<Occluder>& occluders,
                                        const std::vector<Eigen::Vector3d>& visited,
                                        std::string& note) {
  std::vector<Eigen::Vector3d> eyes;
  const auto add = [&](const Eigen::Vector3d& eye) {
    if (near_any(eye, visited, config.path_spacing) || near_any(eye, eyes, config.path_spacing))
      return;
    eyes.push_back(eye);
  };
  if (config.planner == ViewPlanner::field) {
    // The view where the field stagnates first.
    const FieldPath path =
        integrate_field(camera, target.centre, occluder_points(occluders), target.up, config.field);
    note = "field " + std::string(path.stagnated ? "stagnated" : "ran out of steps") + " after " +
           std::to_string(path.positions.size() - 1) + " steps, |v| " +
           std::to_string(path.final_speed);
    // Fallbacks spread evenly back along the whole path (a long path near the equator may end
    // out of reach, far from where it left reachable ground).
    double length = 0.0;
    for (std::size_t k = 1; k < path.positions.size(); ++k)
      length += (path.positions[k] - path.positions[k - 1]).norm();
    const double spacing = std::max(config.path_spacing, length / std::max(1, config.max_attempts));
    double since = spacing;  // arc length since the last position taken
    for (std::size_t k = path.positions.size(); k-- > 0;) {
      if (k + 1 < path.positions.size())
        since += (path.positions[k + 1] - path.positions[k]).norm();
      if (since + 1e-9 < spacing) continue;
      const std::size_t before = eyes.size();
      add(path.positions[k]);
      if (eyes.size() > before) since = 0.0;
    }
  } else {
    const std::vector<ViewCandidate> ranked = rank_views(observed, target, config.discrete);
    note = "discrete: " + std::to_string(ranked.size()) + " candidates, best expected visible " +
           (ranked.empty() ? std::string("-") : std::to_string(ranked.front().visible_fraction));
    for (const ViewCandidate& c : ranked) add(c.eye);
  }
  if (static_cast<int>(eyes.size()) > config.max_attempts)
    eyes.resize(std::max(0, config.max_attempts));
  return eyes;
}

// ICP on a new view: from the current estimate and from the first ICP's hypothesis, the better
// by the overlap objective on the whole new cloud, then refined on the points within each
// trim distance of the model at the estimate (occluder remnants farther off stop pulling).
struct Fit {
  IcpResult icp;
  PointCloud cloud;  // what the last ICP ran on
  int evaluations = 0;
};

Fit fit_views(const Input& input, const PointCloud& cloud, const Eigen::Isometry3d& T_scene_model,
              const NextBestViewConfig& config) {
  const std::vector<Eigen::Vector3d>& model = input.model->points();
  Fit best;
  double best_score = -std::numeric_limits<double>::infinity();
  std::vector<Eigen::Isometry3d> starts{T_scene_model};
  if (config.restart_from_hypothesis) starts.push_back(input.T_scene_model_init);
  for (const Eigen::Isometry3d& start : starts) {
    const IcpResult r = icp(*input.model, cloud, start, input.icp);
    ++best.evaluations;
    const AlignmentMetrics m =
        alignment_metrics(input.model->tree(), cloud.points, r.T_scene_model, input.metrics);
    const double score = overlap_score(m, model, cloud.points, r.T_scene_model);
    if (score > best_score) {
      best_score = score;
      best.icp = r;
    }
  }
  best.cloud = cloud;
  for (double distance : config.trim_distances) {
    PointCloud trimmed;
    const Eigen::Isometry3d T_model_scene = best.icp.T_scene_model.inverse();
    for (const Eigen::Vector3d& p : cloud.points) {
      if (input.model->tree().nearest(T_model_scene * p).squared_distance < distance * distance) {
        trimmed.points.push_back(p);
      }
    }
    if (static_cast<int>(trimmed.size()) < config.min_points) break;
    best.icp = icp(*input.model, trimmed, best.icp.T_scene_model, input.icp);
    ++best.evaluations;
    best.cloud = std::move(trimmed);
  }
  return best;
}

}  // namespace

NextBestView::NextBestView(ViewSource& source, NextBestViewConfig config)
    : source_(source), config_(std::move(config)) {}

Result NextBestView::run(const Input& input, const Budget& budget) {
  const Clock::time_point start = Clock::now();
  if (input.model == nullptr) throw InputError("next_best_view", "the input has no model");
  Result result;
  result.T_scene_model = input.T_scene_model;
  result.scene = input.scene;
  const auto finish = [&](StopReason stop, std::string message) {
    result.stop = stop;
    result.message = std::move(message);
    result.ms = ms_since(start);
    return result;
  };
  const std::vector<Eigen::Vector3d>& model = input.model->points();
  if (model.empty()) return finish(StopReason::not_applicable, "the model has no points");

  // What the planner knows: the target at the estimate, the observation in the world frame.
  TargetRegion target = target_region(input, input.T_scene_model);
  const std::vector<Eigen::Vector3d> first_observation = transformed(
      input.full_scene.empty() ? input.scene.points : input.full_scene.points, input.T_world_scene);
  // The table as observed: an estimate sunk into it or tilted must not move the table.
  const std::optional<double> table = table_height(first_observation, target);
  target = target_region(input, input.T_scene_model, table);
  const Eigen::Isometry3d T_scene_world = input.T_world_scene.inverse();
  int view_limit = std::max(0, config_.max_views);
  if (budget.max_views > 0) view_limit = std::min(view_limit, budget.max_views);

  // Every observation so far (the input's first) with the camera that took it.
  struct Observation {
    std::vector<Eigen::Vector3d> points;
    Eigen::Vector3d camera;
  };
  std::vector<Observation> observations{{first_observation, input.T_world_scene.translation()}};
  std::vector<Eigen::Vector3d> observed = first_observation;  // all their points, for ray-casting
  std::vector<Eigen::Vector3d> visited{observations.front().camera};
  std::vector<std::string> skipped;
  PointCloud new_cloud;  // the new views' target points before trimming
  bool have_estimate = false;
  StopReason stop = StopReason::finished;
  std::string message;
  // The occluders every observation shows for the target where it is believed to be.
  const auto all_occluders = [&](const TargetRegion& t) {
    std::vector<Occluder> found;
    for (const Observation& o : observations) {
      for (Occluder& occluder : extract_occluders(o.points, o.camera, t, config_.occluders)) {
        found.push_back(std::move(occluder));
      }
    }
    return found;
  };

  while (true) {
    if (result.views >= view_limit) {
      stop = StopReason::views;
      message = "view budget of " + std::to_string(view_limit) + " reached";
      break;
    }
    // Occluders between the last camera and the target; none left means the view is clear.
    const Clock::time_point plan_start = Clock::now();
    const Observation& last = observations.back();
    const std::vector<Occluder> in_sight =
        extract_occluders(last.points, last.camera, target, config_.occluders);
    if (in_sight.empty()) {
      if (result.views == 0) {
        return finish(StopReason::not_applicable, "no occluder between the camera and the target");
      }
      message = "no occluder left between view " + std::to_string(result.views) + " and the target";
      break;
    }
    // The plan avoids every occluder seen so far, from the last camera.
    const std::vector<Occluder> occluders = result.views == 0 ? in_sight : all_occluders(target);
    std::string note, sizes;
    for (const Occluder& o : in_sight) {
      sizes += " " + std::to_string(o.points) + " pts at " +
               std::to_string((o.centre - target.centre).norm()) + " m,";
    }
    std::string plan_note;
    const std::vector<Eigen::Vector3d> eyes =
        plan_views(config_, observed, last.camera, target, occluders, visited, plan_note);
    note = "table at " + std::to_string(target.table_height) + " m, target radius " +
           std::to_string(target.radius) + "; ";
    result.trace.push_back({"plan " + std::to_string(result.views + 1) + ": " +
                                std::to_string(in_sight.size()) + " occluder(s) in sight (" +
                                sizes + "), " + note + plan_note,
                            result.score, ms_since(plan_start), result.T_scene_model});

    // Ask for the planned views in order until one is reached.
    std::optional<View> view;
    bool out_of_time = false;
    for (const Eigen::Vector3d& eye : eyes) {
      if (budget.max_seconds > 0.0 && ms_since(start) > 1e3 * budget.max_seconds) {
        out_of_time = true;
        break;
      }
      const Clock::time_point move_start = Clock::now();
      ViewAttempt attempt = source_.capture_from(look_at(eye, target.centre, target.up));
      visited.push_back(eye);
      if (!attempt.view) {
        skipped.push_back(attempt.reason);
        result.trace.push_back({"view skipped: " + attempt.reason, result.score,
                                ms_since(move_start), result.T_scene_model});
        continue;
      }
      view = std::move(attempt.view);
      const Eigen::Vector3d reached = view->T_world_cam.translation() - target.centre;
      const double elevation =
          std::asin(std::clamp(target.up.dot(reached.normalized()), -1.0, 1.0));
      result.trace.push_back({"view " + std::to_string(result.views + 1) + " captured at " +
                                  std::to_string(reached.norm()) + " m, elevation " +
                                  std::to_string(elevation) + " rad, " +
                                  std::to_string(view->points_world.size()) + " points",
                              result.score, ms_since(move_start), result.T_scene_model});
      break;
    }
    if (out_of_time) {
      stop = StopReason::time;
      message = "time budget reached";
      break;
    }
    if (!view) {
      stop = have_estimate ? StopReason::finished : StopReason::failed;
      message = "none of " + std::to_string(eyes.size()) + " planned views was reachable" +
                (skipped.empty() ? std::string() : " (last: " + skipped.back() + ")");
      break;
    }
    ++result.views;
    observations.push_back({std::move(view->points_world.points), view->T_world_cam.translation()});
    observed.insert(observed.end(), observations.back().points.begin(),
                    observations.back().points.end());

    // The target's points of the new views without the occluders' solids; ICP on them. Each
    // round re-finds the occluders (in every observation) around the improved estimate.
    const Clock::time_point icp_start = Clock::now();
    for (int round = 0; round < std::max(1, config_.refine_rounds); ++round) {
      // Solids from the input's observation only, where the occlusion was diagnosed: with a poor
      // estimate a new view's own target points could pass for occluders and be cut away.
      std::vector<Occluder> solids;
      const Observation& first = observations.front();
      for (const Occluder& o :
           extract_occluders(first.points, first.camera, target, config_.occluders)) {
        const Occluder whole = whole_occluder(o, first.points, target, config_.occluders);
        solids.push_back(
            extruded(whole, (whole.centre - first.camera).normalized(), config_.occluder_depth));
      }
      PointCloud cloud;
      if (config_.fuse) {
        // The input's cloud without what lies in the occluders, plus the new points.
        cloud.points =
            transformed(target_points(transformed(input.scene.points, input.T_world_scene), target,
                                      solids, config_),
                        T_scene_world);
      }
      for (std::size_t k = 1; k < observations.size(); ++k) {
        const std::vector<Eigen::Vector3d> fresh = transformed(
            target_points(observations[k].points, target, solids, config_), T_scene_world);
        cloud.points.insert(cloud.points.end(), fresh.begin(), fresh.end());
      }
      if (static_cast<int>(cloud.size()) < config_.min_points) {
        result.trace.push_back({"view " + std::to_string(result.views) + ": only " +
                                    std::to_string(cloud.size()) + " target points, not used",
                                result.score, ms_since(icp_start), result.T_scene_model});
        break;
      }
      const Fit fit = fit_views(
          input, cloud, have_estimate ? result.T_scene_model : input.T_scene_model, config_);
      result.evaluations += fit.evaluations;
      result.icp = fit.icp;
      result.scene = fit.cloud;
      result.T_scene_model = fit.icp.T_scene_model;
      result.metrics = alignment_metrics(input.model->tree(), result.scene.points,
                                         result.T_scene_model, input.metrics);
      result.score =
          overlap_score(result.metrics, model, result.scene.points, result.T_scene_model);
      have_estimate = true;
      new_cloud = std::move(cloud);
      result.trace.push_back({"icp on view " + std::to_string(result.views) + ", round " +
                                  std::to_string(round + 1) + " (" + std::to_string(solids.size()) +
                                  " occluder solids, " + std::to_string(new_cloud.size()) +
                                  " points, " + std::to_string(result.scene.size()) +
                                  " after trimming)",
                              result.score, ms_since(icp_start), result.T_scene_model});
      // Later rounds and views plan around the target where it now is.
      target = target_region(input, result.T_scene_model, table);
    }
  }

  if (!have_estimate) {
    result.T_scene_model = input.T_scene_model;
    result.scene = input.scene;
    return finish(stop == StopReason::finished ? StopReason::failed : stop,
                  "no usable view: " + message);
  }
  // Judged on the new evidence: keep the input's estimate if it explains the new cloud better.
  const AlignmentMetrics before =
      alignment_metrics(input.model->tree(), new_cloud.points, input.T_scene_model, input.metrics);
  const double before_score = overlap_score(before, model, new_cloud.points, input.T_scene_model);
  const AlignmentMetrics after =
      alignment_metrics(input.model->tree(), new_cloud.points, result.T_scene_model, input.metrics);
  if (before_score > overlap_score(after, model, new_cloud.points, result.T_scene_model)) {
    result.T_scene_model = input.T_scene_model;
    result.metrics = alignment_metrics(input.model->tree(), result.scene.points,
                                       input.T_scene_model, input.metrics);
    result.score = overlap_score(result.metrics, model, result.scene.points, input.T_scene_model);
    message += "; the input's estimate fits the new cloud better and is kept";
  }
  return finish(stop, message);
}

}  // namespace posetriage::core::mitigation
