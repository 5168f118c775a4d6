#include "core/pipeline/triage_pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <numeric>
#include <optional>

#include "core/error.hpp"
#include "core/geometry/point_blocks.hpp"
#include "core/metrics/visibility.hpp"
#include "core/parallel.hpp"
#include "core/registration/icp_scene.hpp"
#include "core/timing.hpp"

namespace posetriage::core::pipeline {

std::string_view to_string(UncertainPolicy policy) {
  return policy == UncertainPolicy::top2 ? "top2" : "give_up";
}
std::string_view to_string(ExhaustedPolicy policy) {
  return policy == ExhaustedPolicy::grasp ? "grasp" : "give_up";
}
std::string_view to_string(Stage stage) {
  switch (stage) {
    case Stage::estimate:
      return "estimate";
    case Stage::detect:
      return "detect";
    case Stage::attribute:
      return "attribute";
    case Stage::mitigate:
      return "mitigate";
    case Stage::decide:
      return "decide";
  }
  return "?";
}

std::string_view to_string(Decision decision) {
  return decision == Decision::grasp ? "grasp" : "give_up";
}

ConfigProblem check(const PipelineConfig& config) {
  if (config.max_rounds < 0 || config.max_rounds > 16) {
    return {"max_rounds", "must be 0..16, got " + std::to_string(config.max_rounds)};
  }
  if (!(config.min_attribution >= 0.0 && config.min_attribution <= 1.0)) {
    return {"min_attribution", "must be in [0, 1], got " + format_number(config.min_attribution)};
  }
  const VisibilityGate& v = config.visibility;
  if (!(v.tolerance > 0.0 && v.tolerance <= 0.5)) {
    return {"visibility.tolerance", "must be in (0, 0.5] m, got " + format_number(v.tolerance)};
  }
  if (!(v.max_seen_through >= 0.0 && v.max_seen_through <= 1.0)) {
    return {"visibility.max_seen_through",
            "must be in [0, 1], got " + format_number(v.max_seen_through)};
  }
  if (!(v.max_occluded >= 0.0 && v.max_occluded <= 1.0)) {
    return {"visibility.max_occluded", "must be in [0, 1], got " + format_number(v.max_occluded)};
  }
  return {};
}

void validate(const PipelineConfig& config) {
  const ConfigProblem problem = check(config);
  if (!problem.key.empty()) throw InputError("pipeline", problem.key + " " + problem.message);
}

namespace {

using Clock = std::chrono::steady_clock;

StageRecord record(Stage stage, int round, std::string decision = {}, std::string detail = {}) {
  StageRecord r;
  r.stage = stage;
  r.round = round;
  r.decision = std::move(decision);
  r.detail = std::move(detail);
  return r;
}

// An estimate with what the detector needs: the ICP run (and where it started) on a cloud.
struct Estimate {
  geometry::PointCloud scene;
  Eigen::Isometry3d T_start = Eigen::Isometry3d::Identity();
  registration::IcpResult icp;
  metrics::AlignmentMetrics metrics;
  double score = 0.0;
  bool new_view = false;  // the cloud holds views other than the scene camera's
};

// The shared steps of a triage run: estimating, detecting, and the record of both.
class Run {
 public:
  // `can_look` (a mitigation can take another view): whether an occluded view is worth
  // rejecting.
  Run(const Observation& observation, const PipelineConfig& config, TriageResult& result,
      bool can_look = false)
      : obs_(observation), config_(config), result_(result), can_look_(can_look) {}

  // ICP from T_start on `scene` (without `run_icp`: T_start as it stands), then the metrics and
  // the overlap score.
  Estimate estimate(geometry::PointCloud scene, const Eigen::Isometry3d& T_start, int round,
                    bool run_icp = true) {
    Estimate e;
    e.scene = std::move(scene);
    e.T_start = T_start;
    StageRecord r = record(Stage::estimate, round);
    Clock::time_point start = Clock::now();
    if (run_icp) {
      // ICP's scene and the metrics' search blocks over the same points: one task each.
      std::optional<registration::IcpScene> prepared;
      parallel_for(2, [&](std::size_t task) {
        if (task == 0) {
          prepared.emplace(registration::prepare_scene(e.scene, config_.icp));
        } else {
          scene_blocks_.assign(e.scene.points);
        }
      });
      e.icp = icp(*obs_.model, *prepared, T_start, config_.icp);
      e.icp.time_ms = ms_since(start);
    } else {
      scene_blocks_.assign(e.scene.points);
      e.icp.T_scene_model = T_start;
      e.icp.converged = true;
      e.icp.status = registration::IcpStatus::converged;
      e.icp.scene_points = e.scene.size();
    }
    const double icp_ms = ms_since(start);
    start = Clock::now();
    if (!e.scene.empty()) {
      e.metrics = metrics::alignment_metrics(obs_.model->blocks(), scene_blocks_,
                                             e.icp.T_scene_model, config_.metrics);
      e.score = mitigation::overlap_score(e.metrics, obs_.model->points(), e.scene.points,
                                          e.icp.T_scene_model);
    } else {
      e.score = -std::numeric_limits<double>::infinity();
    }
    const double metrics_ms = ms_since(start);
    result_.ms.estimate += icp_ms;
    result_.ms.metrics += metrics_ms;
    r.decision = std::string(to_string(e.icp.status));
    r.detail = run_icp ? "ICP " + r.decision + " after " + std::to_string(e.icp.iterations) +
                             " iterations on " + std::to_string(e.scene.size()) + " points"
                       : "the mitigation's estimate as it stands, on " +
                             std::to_string(e.scene.size()) + " points (no ICP)";
    r.T_scene_model = e.icp.T_scene_model;
    r.metrics = e.metrics;
    r.score = e.score;
    r.ms = icp_ms + metrics_ms;
    result_.trace.push_back(r);
    return e;
  }

  // The detector's verdict on an estimate.
  bool detect(const FailureDetector& detector, const Estimate& e, int round, double& p) {
    const Clock::time_point start = Clock::now();
    p = e.scene.empty() ? 0.0
                        : detector.success_probability(detector_features(
                              e.metrics, e.icp.T_scene_model, e.T_start, obs_.model->diameter()));
    // A broken model must not decide: a NaN compares false and would reject every round.
    if (!(p >= 0.0 && p <= 1.0)) {
      throw InputError("detector", "returned P(success) = " + format_number(p) +
                                       ", not a probability (a broken model?)");
    }
    bool accept = p >= detector.threshold();
    StageRecord r = record(Stage::detect, round);
    r.p_success = p;
    r.detail = "P(success) " + std::to_string(p) + " against threshold " +
               std::to_string(detector.threshold());
    if (obs_.depth != nullptr && !e.scene.empty()) {
      const VisibilityGate& gate = config_.visibility;
      const metrics::Visibility seen = metrics::visibility(
          obs_.model->points(), e.icp.T_scene_model, *obs_.depth, obs_.camera, gate.tolerance);
      r.seen_through = seen.seen_through_fraction();
      r.occluded = seen.occluded_fraction();
      if (gate.enabled) {
        const bool through = r.seen_through > gate.max_seen_through;
        // Occlusion rejects only while another view can be taken and none has been: once one
        // has seen what the scene camera could not, the scene camera's occlusion no longer says
        // that the pose is not pinned down.
        const bool hidden = can_look_ && !e.new_view && r.occluded > gate.max_occluded;
        r.detail += "; seen through " + std::to_string(100.0 * r.seen_through) + " % (at most " +
                    std::to_string(100.0 * gate.max_seen_through) + " %), near side occluded " +
                    std::to_string(100.0 * r.occluded) + " % (at most " +
                    std::to_string(100.0 * gate.max_occluded) + " %)";
        if (accept && (through || hidden)) r.detail += ": rejected by visibility";
        accept = accept && !through && !hidden;
      }
    }
    r.decision = accept ? "accept" : "reject";
    r.ms = ms_since(start);
    result_.ms.detect += r.ms;
    result_.trace.push_back(r);
    return accept;
  }

  // Runs `m` from estimate `e` and estimates again from its result (on the cloud it returns).
  Estimate mitigate(mitigation::Mitigation& m, const Estimate& e, ErrorCase source,
                    const CaseProbabilities& p, int round) {
    mitigation::Input input;
    input.model = obs_.model;
    input.scene = e.scene;
    input.full_scene = obs_.full_scene;
    input.T_world_scene = obs_.T_world_scene;
    input.T_scene_model_init = obs_.T_scene_model_init;
    input.T_scene_model = e.icp.T_scene_model;
    input.up_scene = obs_.up_scene;
    if (obs_.depth && !e.new_view) input.camera = obs_.camera;
    input.support = obs_.support;
    input.attribution = source;
    input.probabilities = p;
    input.icp = config_.icp;
    input.metrics = config_.metrics;
    const Clock::time_point start = Clock::now();
    mitigation::Result out = m.run(input, config_.budget);
    StageRecord r = record(Stage::mitigate, round, std::string(m.name()));
    r.mitigated = m.source();
    r.ms = ms_since(start);
    r.detail = std::string(mitigation::to_string(out.stop)) +
               (out.message.empty() ? "" : ": " + out.message);
    r.T_scene_model = out.T_scene_model;
    r.score = out.score;
    r.evaluations = out.evaluations;
    r.views = out.views;
    r.steps = out.trace;
    result_.ms.mitigate += r.ms;
    result_.evaluations += out.evaluations;
    result_.views += out.views;
    result_.trace.push_back(r);
    // A mitigation that produced nothing leaves the estimate as it was.
    if (out.stop == mitigation::StopReason::not_applicable ||
        out.stop == mitigation::StopReason::failed || out.scene.empty()) {
      return e;
    }
    Estimate next = estimate(std::move(out.scene), out.T_scene_model, round, out.refit);
    next.new_view = e.new_view || (out.views > 0 && !out.scene_is_input_view);
    return next;
  }

  void finish(const Estimate& e, Decision decision, std::string reason, double p, bool accepted) {
    result_.decision = decision;
    result_.reason = std::move(reason);
    result_.T_scene_model = e.icp.T_scene_model;
    result_.scene = e.scene;
    result_.metrics = e.metrics;
    result_.score = e.score;
    result_.p_success = p;
    result_.accepted = accepted;
    StageRecord r =
        record(Stage::decide, result_.rounds, std::string(to_string(decision)), result_.reason);
    r.T_scene_model = e.icp.T_scene_model;
    result_.trace.push_back(r);
  }

 private:
  const Observation& obs_;
  const PipelineConfig& config_;
  TriageResult& result_;
  geometry::PointBlocks scene_blocks_;  // over the scene of the estimate being made
  bool can_look_;
};

void require_model(const Observation& observation) {
  if (observation.model == nullptr) throw InputError("pipeline", "the observation has no model");
}

}  // namespace

TriagePipeline::TriagePipeline(const FailureDetector& detector, const ErrorAttributor& attributor,
                               Mitigations mitigations, PipelineConfig config)
    : detector_(detector),
      attributor_(attributor),
      mitigations_(mitigations),
      config_(std::move(config)) {
  validate(config_);
}

TriageResult TriagePipeline::run(const Observation& observation) const {
  require_model(observation);
  const Clock::time_point start = Clock::now();
  TriageResult result;
  Run run(observation, config_, result,
          mitigations_[static_cast<std::size_t>(ErrorCase::occlusion)] != nullptr);
  Estimate current = run.estimate(observation.scene, observation.T_scene_model_init, 0);
  result.T_icp = current.icp.T_scene_model;
  double p = 0.0;
  result.first_accepted = run.detect(detector_, current, 0, p);
  result.first_p_success = p;
  const auto done = [&](Decision decision, std::string reason, bool accepted) {
    run.finish(current, decision, std::move(reason), p, accepted);
    result.ms.total = ms_since(start);
    return result;
  };
  if (result.first_accepted)
    return done(Decision::grasp, "the detector accepts the ICP estimate", true);

  std::deque<ErrorCase> pending;      // sources still to try from the last attribution
  CaseProbabilities probabilities{};  // that attribution's, passed on to the mitigations
  for (int round = 1; round <= config_.max_rounds; ++round) {
    if (pending.empty()) {
      const Clock::time_point t = Clock::now();
      JudgedEstimate judged;
      judged.model = observation.model;
      judged.T_scene_model = current.icp.T_scene_model;
      probabilities = attributor_.probabilities(current.scene, judged);
      for (const double q : probabilities) {
        if (!(q >= 0.0 && q <= 1.0 + 1e-6)) {
          throw InputError(attributor_.name(),
                           "returned a probability of " + format_number(q) + " (a broken model?)");
        }
      }
      std::array<int, 4> order{0, 1, 2, 3};
      std::stable_sort(order.begin(), order.end(),
                       [&](int a, int b) { return probabilities[a] > probabilities[b]; });
      const double top = probabilities[static_cast<std::size_t>(order[0])];
      StageRecord r = record(Stage::attribute, round, to_string(static_cast<ErrorCase>(order[0])));
      r.probabilities = probabilities;
      r.detail = attributor_.name() + ": top probability " + std::to_string(top);
      const bool uncertain = top < config_.min_attribution;
      if (!uncertain) {
        pending.push_back(static_cast<ErrorCase>(order[0]));
      } else if (config_.uncertain == UncertainPolicy::top2) {
        pending.push_back(static_cast<ErrorCase>(order[0]));
        pending.push_back(static_cast<ErrorCase>(order[1]));
        r.detail += " (uncertain: trying " + r.decision + ", then " +
                    to_string(static_cast<ErrorCase>(order[1])) + ")";
      } else {
        r.detail += " (uncertain)";
      }
      r.ms = ms_since(t);
      result.ms.attribute += r.ms;
      result.trace.push_back(r);
      if (top <= 0.0)
        return done(Decision::give_up, "the attributor cannot judge the cloud", false);
      if (uncertain && config_.uncertain == UncertainPolicy::give_up) {
        return done(Decision::give_up,
                    "uncertain attribution (top probability " + std::to_string(top) + " < " +
                        std::to_string(config_.min_attribution) + ")",
                    false);
      }
    }
    const ErrorCase source = pending.front();
    pending.pop_front();
    if (source == ErrorCase::none) {
      // The attributor sees no error source: the detector's rejection stands alone.
      return done(Decision::grasp, "the attributor finds no error source; grasping the estimate",
                  false);
    }
    result.rounds = round;
    result.attributed.push_back(source);
    mitigation::Mitigation* m = mitigations_[static_cast<std::size_t>(source)];
    if (m == nullptr) {
      // Without a camera to move (a recorded frame), an occlusion needs a view nobody can take.
      result.trace.push_back(
          record(Stage::mitigate, round, "none",
                 source == ErrorCase::occlusion
                     ? "occlusion needs a new view: no next-best-view without a robot"
                     : "no mitigation for " + to_string(source) + " is available"));
      continue;
    }
    current = run.mitigate(*m, current, source, probabilities, round);
    if (run.detect(detector_, current, round, p)) {
      return done(Decision::grasp,
                  "the detector accepts the estimate after " + std::string(m->name()), true);
    }
  }
  if (config_.max_rounds == 0 || config_.exhausted == ExhaustedPolicy::give_up) {
    return done(Decision::give_up,
                "still rejected after " + std::to_string(result.rounds) + " mitigation rounds",
                false);
  }
  return done(Decision::grasp,
              "still rejected after " + std::to_string(result.rounds) +
                  " mitigation rounds; grasping the last estimate",
              false);
}

TriageResult mitigate_all(const Observation& observation, const Mitigations& mitigations,
                          const PipelineConfig& config) {
  require_model(observation);
  validate(config);
  const Clock::time_point start = Clock::now();
  TriageResult result;
  Run run(observation, config, result);
  const Estimate first = run.estimate(observation.scene, observation.T_scene_model_init, 0);
  result.T_icp = first.icp.T_scene_model;
  Estimate best = first;
  int round = 0;
  for (std::size_t c = 1; c < mitigations.size(); ++c) {
    if (mitigations[c] == nullptr) continue;
    const ErrorCase source = static_cast<ErrorCase>(c);
    CaseProbabilities p{};
    p[c] = 1.0;
    Estimate e = run.mitigate(*mitigations[c], first, source, p, ++round);
    result.attributed.push_back(source);
    if (e.score > best.score) best = std::move(e);
  }
  result.rounds = round;
  run.finish(best, Decision::grasp, "the best of every mitigation by overlap score",
             std::numeric_limits<double>::quiet_NaN(), false);
  result.ms.total = ms_since(start);
  return result;
}

}  // namespace posetriage::core::pipeline
