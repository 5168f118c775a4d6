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
  t.surface = geometry::transformed(input.model->points(), input.T_world_scene * T_scene_model);
  t.centre = geometry::centroid(t.surface);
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
  registration::IcpResult icp;
  geometry::PointCloud cloud;  // what the last ICP ran on
  int evaluations = 0;
};

Fit fit_views(const Input& input, const geometry::PointCloud& cloud,
              const Eigen::Isometry3d& T_scene_model, const NextBestViewConfig& config) {
  const std::vector<Eigen::Vector3d>& model = input.model->points();
  Fit best;
  double best_score = -std::numeric_limits<double>::infinity();
  std::vector<Eigen::Isometry3d> starts{T_scene_model};
  if (config.restart_from_hypothesis) starts.push_back(input.T_scene_model_init);
  if (config.centroid_starts > 0) {
    for (const Eigen::Isometry3d& T :
         centroid_starts(geometry::centroid(model), cloud.points, T_scene_model.linear(),
                         input.up_scene, config.centroid_starts))
      starts.push_back(T);
  }
  for (const Eigen::Isometry3d& start : starts) {
    const registration::IcpResult r = icp(*input.model, cloud, start, input.icp);
    ++best.evaluations;
    const metrics::AlignmentMetrics m = metrics::alignment_metrics(
        input.model->tree(), cloud.points, r.T_scene_model, input.metrics);
    const double score = overlap_score(m, model, cloud.points, r.T_scene_model);
    if (score > best_score) {
      best_score = score;
      best.icp = r;
    }
  }
  best.cloud = cloud;
  for (double distance : config.trim_distances) {
    geometry::PointCloud trimmed;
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

namespace {

// One run of next-best-view: the observations so far (the input's first) with the cameras that
// took them, the views asked for, and the estimate fitted to the new views.
class ViewSession {
 public:
  ViewSession(const NextBestViewConfig& config, ViewSource& source, const Input& input,
              const Budget& budget)
      : config_(config), source_(source), input_(input), budget_(budget) {}

  Result run();

 private:
  struct Observation {
    std::vector<Eigen::Vector3d> points;  // world frame
    Eigen::Vector3d camera;
  };
  // Where the new view's camera stands, if one was reached.
  struct Capture {
    std::optional<View> view;
    bool out_of_time = false;
  };

  Result finish(StopReason stop, std::string message);
  std::vector<Occluder> all_occluders() const;
  std::vector<Eigen::Vector3d> plan(const std::vector<Occluder>& in_sight);
  Capture capture_first_reachable(const std::vector<Eigen::Vector3d>& eyes);
  void fit_new_views();
  Result conclude();

  const NextBestViewConfig& config_;
  ViewSource& source_;
  const Input& input_;
  const Budget& budget_;
  const Clock::time_point start_ = Clock::now();
  Result result_;
  TargetRegion target_;
  std::optional<double> table_;
  Eigen::Isometry3d T_scene_world_ = Eigen::Isometry3d::Identity();
  std::vector<Observation> observations_;
  std::vector<Eigen::Vector3d> observed_;  // all their points, for ray-casting
  std::vector<Eigen::Vector3d> visited_;
  std::vector<std::string> skipped_;
  geometry::PointCloud new_cloud_;  // the new views' target points before trimming
  bool have_estimate_ = false;
  bool cut_at_hypothesis_ = false;  // a view's cut has been tried about the hypothesis
  StopReason stop_ = StopReason::finished;
  std::string message_;
};

Result ViewSession::finish(StopReason stop, std::string message) {
  result_.stop = stop;
  result_.message = std::move(message);
  result_.ms = ms_since(start_);
  return result_;
}

// The occluders every observation shows for the target where it is believed to be.
std::vector<Occluder> ViewSession::all_occluders() const {
  std::vector<Occluder> found;
  for (const Observation& o : observations_) {
    for (Occluder& occluder : extract_occluders(o.points, o.camera, target_, config_.occluders))
      found.push_back(std::move(occluder));
  }
  return found;
}

// The next views to ask for, best first; the plan avoids every occluder seen so far, from the
// last camera.
std::vector<Eigen::Vector3d> ViewSession::plan(const std::vector<Occluder>& in_sight) {
  const Clock::time_point plan_start = Clock::now();
  const std::vector<Occluder> occluders = result_.views == 0 ? in_sight : all_occluders();
  std::string sizes;
  for (const Occluder& o : in_sight) {
    sizes += " " + std::to_string(o.points) + " pts at " +
             std::to_string((o.centre - target_.centre).norm()) + " m,";
  }
  std::string plan_note;
  const std::vector<Eigen::Vector3d> eyes = plan_views(
      config_, observed_, observations_.back().camera, target_, occluders, visited_, plan_note);
  const std::string note = "table at " + std::to_string(target_.table_height) +
                           " m, target radius " + std::to_string(target_.radius) + "; ";
  result_.trace.push_back({"plan " + std::to_string(result_.views + 1) + ": " +
                               std::to_string(in_sight.size()) + " occluder(s) in sight (" + sizes +
                               "), " + note + plan_note,
                           result_.score, ms_since(plan_start), result_.T_scene_model});
  return eyes;
}

// Asks for the planned views in order until one is reached.
ViewSession::Capture ViewSession::capture_first_reachable(
    const std::vector<Eigen::Vector3d>& eyes) {
  Capture c;
  for (const Eigen::Vector3d& eye : eyes) {
    if (budget_.max_seconds > 0.0 && ms_since(start_) > 1e3 * budget_.max_seconds) {
      c.out_of_time = true;
      return c;
    }
    const Clock::time_point move_start = Clock::now();
    ViewAttempt attempt = source_.capture_from(look_at(eye, target_.centre, target_.up));
    visited_.push_back(eye);
    if (!attempt.view) {
      skipped_.push_back(attempt.reason);
      result_.trace.push_back({"view skipped: " + attempt.reason, result_.score,
                               ms_since(move_start), result_.T_scene_model});
      continue;
    }
    c.view = std::move(attempt.view);
    const Eigen::Vector3d reached = c.view->T_world_cam.translation() - target_.centre;
    const double elevation = std::asin(std::clamp(target_.up.dot(reached.normalized()), -1.0, 1.0));
    result_.trace.push_back({"view " + std::to_string(result_.views + 1) + " captured at " +
                                 std::to_string(reached.norm()) + " m, elevation " +
                                 std::to_string(elevation) + " rad, " +
                                 std::to_string(c.view->points_world.size()) + " points",
                             result_.score, ms_since(move_start), result_.T_scene_model});
    return c;
  }
  return c;
}

// The target's points of the new views without the occluders' solids; ICP on them. Each round
// re-finds the occluders (in every observation) around the improved estimate.
void ViewSession::fit_new_views() {
  const Clock::time_point icp_start = Clock::now();
  const std::vector<Eigen::Vector3d>& model = input_.model->points();
  for (int round = 0; round < std::max(1, config_.refine_rounds); ++round) {
    // Solids from the input's observation only, where the occlusion was diagnosed: with a poor
    // estimate a new view's own target points could pass for occluders and be cut away.
    std::vector<Occluder> solids;
    const Observation& first = observations_.front();
    for (const Occluder& o :
         extract_occluders(first.points, first.camera, target_, config_.occluders)) {
      const Occluder whole = whole_occluder(o, first.points, target_, config_.occluders);
      solids.push_back(
          extruded(whole, (whole.centre - first.camera).normalized(), config_.occluder_depth));
    }
    geometry::PointCloud cloud;
    if (config_.fuse) {
      // The input's cloud without what lies in the occluders, plus the new points.
      cloud.points = geometry::transformed(
          target_points(geometry::transformed(input_.scene.points, input_.T_world_scene), target_,
                        solids, config_),
          T_scene_world_);
    }
    for (std::size_t k = 1; k < observations_.size(); ++k) {
      const std::vector<Eigen::Vector3d> fresh = geometry::transformed(
          target_points(observations_[k].points, target_, solids, config_), T_scene_world_);
      cloud.points.insert(cloud.points.end(), fresh.begin(), fresh.end());
    }
    if (static_cast<int>(cloud.size()) < config_.min_points) {
      result_.trace.push_back({"view " + std::to_string(result_.views) + ": only " +
                                   std::to_string(cloud.size()) + " target points, not used",
                               result_.score, ms_since(icp_start), result_.T_scene_model});
      // Cut about an estimate far off (on the occluder), a small target can be left out of its
      // own view: cut about the hypothesis instead, once, before giving the view up.
      if (!have_estimate_ && !cut_at_hypothesis_ && config_.occluders_at_hypothesis &&
          !input_.T_scene_model_init.isApprox(input_.T_scene_model, 1e-9)) {
        cut_at_hypothesis_ = true;
        target_ = target_region(input_, input_.T_scene_model_init, table_);
        --round;
        continue;
      }
      return;
    }
    const Fit fit = fit_views(
        input_, cloud, have_estimate_ ? result_.T_scene_model : input_.T_scene_model, config_);
    result_.evaluations += fit.evaluations;
    result_.icp = fit.icp;
    result_.scene = fit.cloud;
    result_.T_scene_model = fit.icp.T_scene_model;
    result_.metrics = metrics::alignment_metrics(input_.model->tree(), result_.scene.points,
                                                 result_.T_scene_model, input_.metrics);
    result_.score =
        overlap_score(result_.metrics, model, result_.scene.points, result_.T_scene_model);
    have_estimate_ = true;
    new_cloud_ = std::move(cloud);
    result_.trace.push_back({"icp on view " + std::to_string(result_.views) + ", round " +
                                 std::to_string(round + 1) + " (" + std::to_string(solids.size()) +
                                 " occluder solids, " + std::to_string(new_cloud_.size()) +
                                 " points, " + std::to_string(result_.scene.size()) +
                                 " after trimming)",
                             result_.score, ms_since(icp_start), result_.T_scene_model});
    // Later rounds and views plan around the target where it now is.
    target_ = target_region(input_, result_.T_scene_model, table_);
  }
}

// The result once no more views are taken: the input's estimate if no view gave a usable cloud
// or if it explains the new cloud better.
Result ViewSession::conclude() {
  if (!have_estimate_) {
    result_.T_scene_model = input_.T_scene_model;
    result_.scene = input_.scene;
    return finish(stop_ == StopReason::finished ? StopReason::failed : stop_,
                  "no usable view: " + message_);
  }
  const std::vector<Eigen::Vector3d>& model = input_.model->points();
  const metrics::AlignmentMetrics before = metrics::alignment_metrics(
      input_.model->tree(), new_cloud_.points, input_.T_scene_model, input_.metrics);
  const double before_score = overlap_score(before, model, new_cloud_.points, input_.T_scene_model);
  const metrics::AlignmentMetrics after = metrics::alignment_metrics(
      input_.model->tree(), new_cloud_.points, result_.T_scene_model, input_.metrics);
  if (before_score > overlap_score(after, model, new_cloud_.points, result_.T_scene_model)) {
    result_.T_scene_model = input_.T_scene_model;
    result_.metrics = metrics::alignment_metrics(input_.model->tree(), result_.scene.points,
                                                 input_.T_scene_model, input_.metrics);
    result_.score =
        overlap_score(result_.metrics, model, result_.scene.points, input_.T_scene_model);
    message_ += "; the input's estimate fits the new cloud better and is kept";
  }
  return finish(stop_, message_);
}

Result ViewSession::run() {
  result_.T_scene_model = input_.T_scene_model;
  result_.scene = input_.scene;
  if (input_.model->points().empty())
    return finish(StopReason::not_applicable, "the model has no points");

  // What the planner knows: the target at the estimate, the observation in the world frame.
  target_ = target_region(input_, input_.T_scene_model);
  std::vector<Eigen::Vector3d> first_observation = geometry::transformed(
      input_.full_scene.empty() ? input_.scene.points : input_.full_scene.points,
      input_.T_world_scene);
  // The table as observed: an estimate sunk into it or tilted must not move the table.
  table_ = table_height(first_observation, target_);
  target_ = target_region(input_, input_.T_scene_model, table_);
  T_scene_world_ = input_.T_world_scene.inverse();
  int view_limit = std::max(0, config_.max_views);
  if (budget_.max_views > 0) view_limit = std::min(view_limit, budget_.max_views);
  observed_ = first_observation;
  observations_.push_back({std::move(first_observation), input_.T_world_scene.translation()});
  visited_.push_back(observations_.front().camera);

  while (true) {
    if (result_.views >= view_limit) {
      stop_ = StopReason::views;
      message_ = "view budget of " + std::to_string(view_limit) + " reached";
      break;
    }
    // Occluders between the last camera and the target; none left means the view is clear.
    const Observation& last = observations_.back();
    std::vector<Occluder> in_sight =
        extract_occluders(last.points, last.camera, target_, config_.occluders);
    if (in_sight.empty() && result_.views == 0 && config_.occluders_at_hypothesis &&
        !input_.T_scene_model_init.isApprox(input_.T_scene_model, 1e-9)) {
      // An estimate ICP pulled onto the occluder has nothing in front of it; the target where
      // the hypothesis expects it may. Then the first view is planned and cut about that.
      const TargetRegion expected = target_region(input_, input_.T_scene_model_init, table_);
      in_sight = extract_occluders(last.points, last.camera, expected, config_.occluders);
      if (!in_sight.empty()) {
        target_ = expected;
        result_.trace.push_back({"occluders found in front of the hypothesis, not the estimate",
                                 result_.score, ms_since(start_), result_.T_scene_model});
      }
    }
    if (in_sight.empty()) {
      if (result_.views == 0)
        return finish(StopReason::not_applicable, "no occluder between the camera and the target");
      message_ =
          "no occluder left between view " + std::to_string(result_.views) + " and the target";
      break;
    }
    const std::vector<Eigen::Vector3d> eyes = plan(in_sight);
    Capture capture = capture_first_reachable(eyes);
    if (capture.out_of_time) {
      stop_ = StopReason::time;
      message_ = "time budget reached";
      break;
    }
    if (!capture.view) {
      stop_ = have_estimate_ ? StopReason::finished : StopReason::failed;
      message_ = "none of " + std::to_string(eyes.size()) + " planned views was reachable" +
                 (skipped_.empty() ? std::string() : " (last: " + skipped_.back() + ")");
      break;
    }
    ++result_.views;
    observations_.push_back(
        {std::move(capture.view->points_world.points), capture.view->T_world_cam.translation()});
    observed_.insert(observed_.end(), observations_.back().points.begin(),
                     observations_.back().points.end());
    fit_new_views();
  }
  return conclude();
}

}  // namespace

Result NextBestView::run(const Input& input, const Budget& budget) {
  if (input.model == nullptr) throw InputError("next_best_view", "the input has no model");
  return ViewSession(config_, source_, input, budget).run();
}

NextBestView::NextBestView(ViewSource& source, NextBestViewConfig config)
    : source_(source), config_(std::move(config)) {}

}  // namespace posetriage::core::mitigation
