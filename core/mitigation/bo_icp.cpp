#include "core/mitigation/bo_icp.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <random>
#include <sstream>

#include "core/error.hpp"
#include "core/geometry/kdtree.hpp"
#include "core/geometry/pose.hpp"
#include "core/mitigation/gaussian_process.hpp"
#include "core/registration/icp_scene.hpp"
#include "core/timing.hpp"

namespace posetriage::core::mitigation {

namespace {

using Clock = std::chrono::steady_clock;

// Throws InputError("bo_icp.<key>") unless `ok`.
void require(bool ok, const char* key, const std::string& what, double value) {
  if (ok) return;
  std::ostringstream os;
  os << what << ", got " << value;
  throw InputError(std::string("bo_icp.") + key, os.str());
}

// One ICP run from a start, with its search score.
struct Candidate {
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();  // rotation offset of the start, rad
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();  // centroid offset of the start, m
  registration::IcpResult icp;
  double score = -std::numeric_limits<double>::infinity();
  bool searched = false;  // a search run (not the incoming estimate)
};

// Why the search stopped early, if it did.
enum class Halt { none, target, stagnated, evaluations, own_evaluations, time, own_time };

// One BO-ICP run: the prepared scene, the scoring structures, the budget and every evaluation.
class Search {
 public:
  Search(const BoIcpConfig& config, const Input& input, const Budget& budget,
         Clock::time_point start)
      : config_(config),
        input_(input),
        model_(*input.model),
        start_(start),
        scene_(input.scene, input.icp.voxel_size,
               input.icp.direction == registration::CorrespondenceDirection::model_to_scene),
        scene_tree_(finite_points(input.scene)) {
    // The inner ICP runs are the configured ICP, shortened.
    inner_icp_ = input.icp;
    inner_icp_.max_iterations = std::min(input.icp.max_iterations, config.inner_icp_iterations);
    // The score's model points: an even stride over the model cloud.
    const std::vector<Eigen::Vector3d>& model = model_.points();
    const std::size_t wanted = config.score_model_points > 0
                                   ? static_cast<std::size_t>(config.score_model_points)
                                   : model.size();
    const std::size_t stride =
        std::max<std::size_t>(1, model.size() / std::max<std::size_t>(1, wanted));
    for (std::size_t i = 0; i < model.size(); i += stride) score_model_.push_back(model[i]);
    model_centroid_ = geometry::centroid(model);
    scene_centroid_ = geometry::centroid(scene_tree_.points());
    // Axes of the rotation offsets: z along the table normal.
    const Eigen::Vector3d up =
        input.up_scene.norm() > 0.0 ? input.up_scene.normalized() : Eigen::Vector3d::UnitZ();
    R_up_ = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), up).toRotationMatrix();
    // The ICP-run limit is the tighter of the budget's and the config's; one is kept for the final
    // run.
    max_runs_ = std::numeric_limits<int>::max();
    if (budget.max_evaluations > 0) max_runs_ = budget.max_evaluations;
    if (config.max_evaluations > 0 && config.max_evaluations < max_runs_) {
      max_runs_ = config.max_evaluations;
      own_runs_limit_ = true;
    }
    max_seconds_ = std::numeric_limits<double>::infinity();
    if (budget.max_seconds > 0.0) max_seconds_ = budget.max_seconds;
    if (config.max_seconds > 0.0 && config.max_seconds < max_seconds_) {
      max_seconds_ = config.max_seconds;
      own_time_limit_ = true;
    }
  }

  static std::vector<Eigen::Vector3d> finite_points(const geometry::PointCloud& cloud) {
    std::vector<Eigen::Vector3d> points;
    for (const Eigen::Vector3d& p : cloud.points) {
      if (p.allFinite()) points.push_back(p);
    }
    return points;
  }

  // The start of ICP for a rotation offset and a centroid offset (see BoIcpConfig).
  Eigen::Isometry3d start_pose(const Eigen::Vector3d& rpy, const Eigen::Vector3d& xyz) const {
    const Eigen::Matrix3d R_offset =
        geometry::pose_from_xyz_rpy(Eigen::Vector3d::Zero(), rpy[0], rpy[1], rpy[2]).linear();
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R_up_ * R_offset * R_up_.transpose() * input_.T_scene_model.linear();
    T.translation() = scene_centroid_ + xyz - T.linear() * model_centroid_;
    return T;
  }

  // The paper's objective on the score's model points against the whole scene.
  double search_score(const Eigen::Isometry3d& T_scene_model) const {
    const double tau1_sq = input_.metrics.fitness_threshold_1 * input_.metrics.fitness_threshold_1;
    const double tau3_sq =
        input_.metrics.rmse_inlier_threshold * input_.metrics.rmse_inlier_threshold;
    std::size_t within_1 = 0, within_3 = 0;
    double inlier_sq = 0.0;
    for (const Eigen::Vector3d& m : score_model_) {
      const double sq = scene_tree_.nearest(T_scene_model * m).squared_distance;
      within_1 += sq < tau1_sq;
      if (sq < tau3_sq) {
        ++within_3;
        inlier_sq += sq;
      }
    }
    metrics::AlignmentMetrics metrics;
    metrics.fitness_1 = static_cast<double>(within_1) / static_cast<double>(score_model_.size());
    metrics.rmse_inlier = within_3 ? std::sqrt(inlier_sq / static_cast<double>(within_3)) : 0.0;
    return overlap_score(metrics, score_model_, scene_tree_.points(), T_scene_model);
  }

  // Scores the incoming estimate as it is (evaluation 0).
  void score_incoming() {
    const Clock::time_point t0 = Clock::now();
    incoming_.icp.T_scene_model = input_.T_scene_model;
    incoming_.icp.status = registration::IcpStatus::converged;
    incoming_.score = search_score(input_.T_scene_model);
    best_ = incoming_;
    trace_.push_back({"incoming estimate", incoming_.score, ms_since(t0), input_.T_scene_model});
  }

  // True while another search run fits the budget (one run stays reserved for the final ICP).
  bool may_run() {
    if (halt_ != Halt::none) return false;
    if (runs_ + 1 >= max_runs_) {
      halt_ = own_runs_limit_ ? Halt::own_evaluations : Halt::evaluations;
      return false;
    }
    if (ms_since(start_) >= 1000.0 * max_seconds_) {
      halt_ = own_time_limit_ ? Halt::own_time : Halt::time;
      return false;
    }
    return true;
  }

  // Runs the inner ICP from one start and records it; returns its score.
  double evaluate(const Eigen::Vector3d& rpy, const Eigen::Vector3d& xyz, const std::string& what) {
    const Clock::time_point t0 = Clock::now();
    Candidate c;
    c.rpy = rpy;
    c.xyz = xyz;
    c.searched = true;
    c.icp = icp(model_, scene_, start_pose(rpy, xyz), inner_icp_);
    c.score = search_score(c.icp.T_scene_model);
    ++runs_;
    // Patience counts the runs since the best score last rose by min_improvement.
    if (c.score >= best_.score + config_.min_improvement) last_improvement_ = runs_;
    if (c.score > best_.score) best_ = c;
    if (c.score >= config_.target_score) {
      halt_ = Halt::target;
    } else if (config_.patience > 0 && runs_ - last_improvement_ >= config_.patience) {
      halt_ = Halt::stagnated;
    }
    trace_.push_back({what, c.score, ms_since(t0), c.icp.T_scene_model});
    return c.score;
  }

  // One stage: BO over the rotation offsets (translation 0) or the centroid offsets (rotation of
  // the best candidate so far).
  void stage(bool rotation, int samples, int iterations, std::uint64_t stage_seed) {
    Eigen::Vector3d lower, upper;
    if (rotation) {
      upper << config_.roll_range, config_.pitch_range, config_.yaw_range;
    } else {
      const Eigen::AlignedBox3d box = geometry::bounds(scene_tree_.points());
      const Eigen::Vector3d half = 0.5 * box.sizes();
      for (int k = 0; k < 3; ++k) {
        upper[k] = std::max(config_.translation_min_half_extent,
                            config_.translation_extent_scale * half[k]);
      }
    }
    lower = -upper;
    const Eigen::Vector3d fixed_rpy = best_.rpy;
    const auto run_at = [&](const Eigen::Vector3d& x, const std::string& what) {
      return rotation ? evaluate(x, Eigen::Vector3d::Zero(), what) : evaluate(fixed_rpy, x, what);
    };
    const char* name = rotation ? "rotation" : "translation";
    std::vector<Eigen::Vector3d> X;
    std::vector<double> y;
    // The translation stage knows its centre already: the best rotation's own run.
    if (!rotation && best_.searched && best_.xyz.isZero()) {
      X.push_back(Eigen::Vector3d::Zero());
      y.push_back(best_.score);
    }

    // Random starts: a Latin hypercube over the stage's box.
    std::mt19937_64 rng(stage_seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::vector<std::vector<int>> strata(3);
    for (auto& s : strata) {
      for (int i = 0; i < samples; ++i) s.push_back(i);
      std::shuffle(s.begin(), s.end(), rng);
    }
    for (int i = 0; i < samples && may_run(); ++i) {
      Eigen::Vector3d u;
      for (int k = 0; k < 3; ++k)
        u[k] = (strata[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)] + unit(rng)) /
               samples;
      const Eigen::Vector3d x = lower + u.cwiseProduct(upper - lower);
      X.push_back(x);
      y.push_back(run_at(x, std::string(name) + " sample " + std::to_string(i)));
    }
    if (X.empty()) return;

    // BO iterations: fit the GP to every score of the stage, start ICP at the EI maximum.
    GpConfig gp_config;
    gp_config.restarts = config_.gp_restarts;
    gp_config.max_fit_evaluations = config_.gp_fit_evaluations;
    gp_config.seed = stage_seed;
    GaussianProcess gp(lower, upper, gp_config);
    for (int it = 0; it < iterations && may_run(); ++it) {
      Eigen::MatrixXd Xm(static_cast<Eigen::Index>(X.size()), 3);
      for (std::size_t i = 0; i < X.size(); ++i)
        Xm.row(static_cast<Eigen::Index>(i)) = X[i].transpose();
      const Eigen::VectorXd ym =
          Eigen::Map<const Eigen::VectorXd>(y.data(), static_cast<Eigen::Index>(y.size()));
      gp.set_data(Xm, ym);
      if (it % config_.refit_every == 0) gp.fit_hyperparameters();
      const double stage_best = ym.maxCoeff();
      Eigen::Vector3d x = maximise_ei(gp, stage_best);
      // A start the stage already ran teaches the GP nothing: draw a random one instead.
      for (const Eigen::Vector3d& seen : X) {
        if (((x - seen).array() / (upper - lower).array()).matrix().norm() < 1e-4) {
          x = lower + Eigen::Vector3d(unit(rng), unit(rng), unit(rng)).cwiseProduct(upper - lower);
          break;
        }
      }
      X.push_back(x);
      y.push_back(run_at(x, std::string(name) + " bo " + std::to_string(it)));
    }
  }

  // The EI maximum over the box: DIRECT-L globally, then a BOBYQA polish from its best point.
  Eigen::Vector3d maximise_ei(const GaussianProcess& gp, double best) const {
    struct State {
      const GaussianProcess* gp;
      double best, xi, best_ei;
      std::vector<double> best_u;
    } state{&gp, best, config_.xi, -1.0, {0.5, 0.5, 0.5}};
    const auto objective = [](const std::vector<double>& u, std::vector<double>&, void* data) {
      State& s = *static_cast<State*>(data);
      const double ei = s.gp->expected_improvement(
          s.gp->from_unit(Eigen::Vector3d(u[0], u[1], u[2])), s.best, s.xi);
      if (ei > s.best_ei) {
        s.best_ei = ei;
        s.best_u = u;
      }
      return ei;
    };
    const std::vector<double> lo(3, 0.0), hi(3, 1.0);
    const auto run = [&](nlopt::algorithm algorithm, int evaluations, std::vector<double> u) {
      if (evaluations <= 0) return;
      nlopt::opt opt(algorithm, 3);
      opt.set_lower_bounds(lo);
      opt.set_upper_bounds(hi);
      opt.set_max_objective(objective, &state);
      opt.set_maxeval(evaluations);
      if (algorithm == nlopt::LN_BOBYQA) opt.set_initial_step(0.02);
      double value = 0.0;
      try {
        opt.optimize(u, value);
      } catch (const std::exception&) {
        // Round-off: the best point seen is kept by the objective.
      }
    };
    run(nlopt::GN_DIRECT_L, config_.acquisition_global_evaluations, {0.5, 0.5, 0.5});
    run(nlopt::LN_BOBYQA, config_.acquisition_local_evaluations, state.best_u);
    return gp.from_unit(Eigen::Vector3d(state.best_u[0], state.best_u[1], state.best_u[2]));
  }

  // The final full ICP, continuing from the best candidate's run (the same as running it from
  // that candidate's start with the full iteration limit).
  Candidate final_run() {
    const Clock::time_point t0 = Clock::now();
    Candidate c = best_;
    c.icp = icp(model_, scene_, best_.icp.T_scene_model, input_.icp);
    c.icp.iterations += best_.icp.iterations;
    c.score = search_score(c.icp.T_scene_model);
    ++runs_;
    trace_.push_back({"final icp", c.score, ms_since(t0), c.icp.T_scene_model});
    return c;
  }

  const BoIcpConfig& config_;
  const Input& input_;
  const registration::ModelIndex& model_;
  Clock::time_point start_;
  registration::IcpScene scene_;
  geometry::KdTree scene_tree_;
  registration::IcpConfig inner_icp_;
  std::vector<Eigen::Vector3d> score_model_;
  Eigen::Vector3d model_centroid_, scene_centroid_;
  Eigen::Matrix3d R_up_;
  int max_runs_ = 0;
  bool own_runs_limit_ = false;
  double max_seconds_ = 0.0;
  bool own_time_limit_ = false;
  int runs_ = 0;
  int last_improvement_ = 0;
  Halt halt_ = Halt::none;
  Candidate incoming_, best_;
  std::vector<Step> trace_;
};

}  // namespace

void validate(const BoIcpConfig& c) {
  require(c.rotation_samples >= 0, "rotation_samples", "must be >= 0", c.rotation_samples);
  require(c.rotation_iterations >= 0, "rotation_iterations", "must be >= 0", c.rotation_iterations);
  require(c.translation_samples >= 0, "translation_samples", "must be >= 0", c.translation_samples);
  require(c.translation_iterations >= 0, "translation_iterations", "must be >= 0",
          c.translation_iterations);
  require(c.rotation_iterations == 0 || c.rotation_samples >= 1, "rotation_samples",
          "must be >= 1 when rotation_iterations > 0", c.rotation_samples);
  require(c.translation_iterations == 0 || c.translation_samples >= 1, "translation_samples",
          "must be >= 1 when translation_iterations > 0", c.translation_samples);
  // Angles up to pi; a rounded pi written in a file (3.1416) is accepted.
  const double max_angle = M_PI + 1e-5;
  require(c.roll_range > 0.0 && c.roll_range <= max_angle, "roll_range", "must be in (0, pi] rad",
          c.roll_range);
  require(c.pitch_range > 0.0 && c.pitch_range <= max_angle, "pitch_range",
          "must be in (0, pi] rad", c.pitch_range);
  require(c.yaw_range > 0.0 && c.yaw_range <= max_angle, "yaw_range", "must be in (0, pi] rad",
          c.yaw_range);
  require(c.translation_min_half_extent > 0.0 && c.translation_min_half_extent <= 10.0,
          "translation_min_half_extent", "must be in (0, 10] m", c.translation_min_half_extent);
  require(c.translation_extent_scale >= 0.0 && c.translation_extent_scale <= 100.0,
          "translation_extent_scale", "must be in [0, 100]", c.translation_extent_scale);
  require(std::isfinite(c.target_score), "target_score", "must be finite", c.target_score);
  require(c.patience >= 0, "patience", "must be >= 0 (0 = never)", c.patience);
  require(c.min_improvement >= 0.0 && std::isfinite(c.min_improvement), "min_improvement",
          "must be >= 0", c.min_improvement);
  require(c.max_evaluations >= 0, "max_evaluations", "must be >= 0 (0 = stages only)",
          c.max_evaluations);
  require(c.max_seconds >= 0.0 && std::isfinite(c.max_seconds), "max_seconds",
          "must be >= 0 s (0 = none)", c.max_seconds);
  require(c.xi >= 0.0 && std::isfinite(c.xi), "xi", "must be >= 0", c.xi);
  require(c.refit_every >= 1, "refit_every", "must be >= 1", c.refit_every);
  require(c.gp_restarts >= 0, "gp_restarts", "must be >= 0", c.gp_restarts);
  require(c.gp_fit_evaluations >= 1, "gp_fit_evaluations", "must be >= 1", c.gp_fit_evaluations);
  require(c.acquisition_global_evaluations >= 1, "acquisition_global_evaluations", "must be >= 1",
          c.acquisition_global_evaluations);
  require(c.acquisition_local_evaluations >= 0, "acquisition_local_evaluations", "must be >= 0",
          c.acquisition_local_evaluations);
  require(c.inner_icp_iterations >= 1, "inner_icp_iterations", "must be >= 1",
          c.inner_icp_iterations);
  require(c.score_model_points >= 0, "score_model_points", "must be >= 0 (0 = all)",
          c.score_model_points);
}

BoIcp::BoIcp(const BoIcpConfig& config) : config_(config) { validate(config_); }

Result BoIcp::run(const Input& input, const Budget& budget) {
  const Clock::time_point start = Clock::now();
  if (input.model == nullptr) throw InputError("bo_icp", "Input::model is required");
  if (input.model->points().empty()) throw InputError("bo_icp", "the model cloud is empty");

  Result result;
  result.T_scene_model = input.T_scene_model;
  result.scene = input.scene;
  result.icp.T_scene_model = input.T_scene_model;
  // An unusable scene leaves the estimate as it is.
  const std::size_t finite = Search::finite_points(input.scene).size();
  if (finite < 3) {
    result.stop = StopReason::not_applicable;
    result.message =
        "the scene cloud has " + std::to_string(finite) + " finite points (needs >= 3)";
    result.ms = ms_since(start);
    return result;
  }

  // The search: the incoming estimate, the rotation stage, the translation stage.
  Search search(config_, input, budget, start);
  search.score_incoming();
  if (config_.rotation_samples + config_.rotation_iterations > 0) {
    search.stage(true, config_.rotation_samples, config_.rotation_iterations, config_.seed);
  }
  if (config_.translation_samples + config_.translation_iterations > 0) {
    search.stage(false, config_.translation_samples, config_.translation_iterations,
                 config_.seed + 1);
  }
  const Candidate searched = search.best_;
  const Candidate polished = search.final_run();

  // The official objective (all model points, the whole scene) decides among the incoming
  // estimate, the best search run and its polish, so the estimate never gets worse.
  const std::vector<Eigen::Vector3d>& model = input.model->points();
  const std::vector<Eigen::Vector3d>& scene = search.scene_tree_.points();
  const auto official = [&](const Eigen::Isometry3d& T, metrics::AlignmentMetrics& m) {
    m = metrics::alignment_metrics(input.model->tree(), scene, T, input.metrics);
    return overlap_score(m, model, scene, T);
  };
  metrics::AlignmentMetrics m_in, m_searched, m_polished;
  const double s_in = official(input.T_scene_model, m_in);
  const double s_searched = official(searched.icp.T_scene_model, m_searched);
  const double s_polished = official(polished.icp.T_scene_model, m_polished);
  if (s_polished >= s_searched && s_polished >= s_in) {
    result.T_scene_model = polished.icp.T_scene_model;
    result.icp = polished.icp;
    result.metrics = m_polished;
    result.score = s_polished;
  } else if (s_searched >= s_in) {
    result.T_scene_model = searched.icp.T_scene_model;
    result.icp = searched.icp;
    result.metrics = m_searched;
    result.score = s_searched;
  } else {
    result.icp = polished.icp;
    result.metrics = m_in;
    result.score = s_in;
  }

  // Why it stopped.
  std::ostringstream message;
  switch (search.halt_) {
    case Halt::target:
      result.stop = StopReason::finished;
      message << "target score " << config_.target_score << " reached";
      break;
    case Halt::stagnated:
      result.stop = StopReason::finished;
      message << "no score gain of " << config_.min_improvement << " in " << config_.patience
              << " ICP runs";
      break;
    case Halt::evaluations:
      result.stop = StopReason::evaluations;
      message << "evaluation budget of " << budget.max_evaluations << " ICP runs reached";
      break;
    case Halt::own_evaluations:
      result.stop = StopReason::finished;
      message << "bo_icp.max_evaluations (" << config_.max_evaluations << ") reached";
      break;
    case Halt::time:
      result.stop = StopReason::time;
      message << "time budget of " << budget.max_seconds << " s reached";
      break;
    case Halt::own_time:
      result.stop = StopReason::finished;
      message << "bo_icp.max_seconds (" << config_.max_seconds << " s) reached";
      break;
    case Halt::none:
      result.stop = StopReason::finished;
      message << "all stages ran";
      break;
  }
  message << "; score " << s_in << " -> " << result.score;
  if (result.score == s_in && result.T_scene_model.isApprox(input.T_scene_model)) {
    message << " (kept the incoming estimate)";
  }
  result.message = message.str();
  result.evaluations = search.runs_;
  result.trace = std::move(search.trace_);
  result.ms = ms_since(start);
  return result;
}

}  // namespace posetriage::core::mitigation
