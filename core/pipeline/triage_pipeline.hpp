#pragma once

// The triage loop (paper Sec. III, Fig. 2): estimate the pose with ICP, score the alignment,
// ask the failure detector whether a grasp would succeed; if not, ask the attributor why, run
// the mitigation made for that source, estimate again and ask the detector again, for at most
// K rounds; then grasp or give up. Every stage appends to the trace. Grasping is the caller's
// (robot layer): the pipeline says whether and with which estimate.

#include <Eigen/Geometry>
#include <array>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/error_case.hpp"
#include "core/geometry/camera.hpp"
#include "core/geometry/point_cloud.hpp"
#include "core/metrics/alignment.hpp"
#include "core/mitigation/mitigation.hpp"
#include "core/pipeline/stages.hpp"
#include "core/registration/icp.hpp"
#include "core/registration/model_index.hpp"

namespace posetriage::core::pipeline {

/// What to do with a predicted failure whose top attribution is below min_attribution.
enum class UncertainPolicy {
  top2,     ///< mitigate the most likely source, then (still rejected) the second
  give_up,  ///< do not grasp
};

/// What to do when the detector still rejects after max_rounds mitigations.
enum class ExhaustedPolicy {
  grasp,    ///< grasp with the last estimate anyway
  give_up,  ///< do not grasp
};

std::string_view to_string(UncertainPolicy policy);
std::string_view to_string(ExhaustedPolicy policy);

/// The visibility test beside the detector (metrics::visibility of the model at the estimate in
/// the scene camera's depth image): an estimate the detector accepts is rejected all the same
/// when more than max_seen_through of its measured model points lie where the camera saw
/// farther than them by more than tolerance (space seen empty), or when more than max_occluded
/// of its near side is hidden by something in front (a view that cannot pin the pose down;
/// applied only while an occlusion mitigation can take another view and none has).
struct VisibilityGate {
  bool enabled = true;
  double tolerance = 0.01;        ///< m
  double max_seen_through = 1.0;  ///< fraction of the model points with a measurement (1: off)
  double max_occluded = 0.12;     ///< fraction of the model's near side
};

struct PipelineConfig {
  int max_rounds = 2;  ///< K: mitigation rounds at most (0: detect only, a rejection gives up)
  double min_attribution = 0.5;  ///< a top probability below this is an uncertain attribution
  UncertainPolicy uncertain = UncertainPolicy::top2;
  ExhaustedPolicy exhausted = ExhaustedPolicy::grasp;
  registration::IcpConfig icp;  ///< every estimate (the first and each re-estimate)
  metrics::AlignmentMetricsConfig metrics;
  mitigation::Budget budget;  ///< per mitigation run
  VisibilityGate visibility;  ///< needs Observation::depth
};

/// The first setting of a config out of range, by its key ("max_rounds", "min_attribution") and
/// what is wrong with it; an empty key if there is none. Config readers name the key in their file.
struct ConfigProblem {
  std::string key;
  std::string message;  ///< e.g. "must be 0..16, got 20"
};
ConfigProblem check(const PipelineConfig& config);

/// Throws core::InputError("pipeline", ...) naming the bad value (check's first problem).
void validate(const PipelineConfig& config);

/// One capture of the target, as every stage sees it.
struct Observation {
  const registration::ModelIndex* model = nullptr;  ///< the target's model (required)
  geometry::PointCloud scene;  ///< the target cloud (target_cloud of the crop), scene frame, m
  geometry::PointCloud
      full_scene;  ///< the whole capture (next-best-view looks for occluders in it)
  Eigen::Isometry3d T_world_scene = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_scene_model_init = Eigen::Isometry3d::Identity();  ///< the initial hypothesis
  Eigen::Vector3d up_scene = Eigen::Vector3d::UnitZ();  ///< table normal, scene frame
  /// The scene camera's depth image, when the scene frame is that camera's (optional: without
  /// it the visibility gate does not run).
  std::shared_ptr<const geometry::DepthImage> depth;
  geometry::PinholeCamera camera;                   ///< its intrinsics
  std::optional<mitigation::SupportPlane> support;  ///< the table the target stands on, if known
};

/// The mitigation per error case (index core::ErrorCase); nullptr where none is available (e.g.
/// next-best-view without a robot), which the pipeline reports and skips.
using Mitigations = std::array<mitigation::Mitigation*, 4>;

/// The kinds of stage a triage runs, in their order within a round.
enum class Stage { estimate, detect, attribute, mitigate, decide };
std::string_view to_string(Stage stage);

/// One stage of one round.
struct StageRecord {
  Stage stage = Stage::estimate;
  int round = 0;         ///< 0: the first estimate; r >= 1: mitigation round r
  std::string decision;  ///< detect: accept / reject; attribute: the source chosen; mitigate:
                         ///< its name; decide: grasp / give_up
  std::string detail;    ///< for people: ICP status, a mitigation's stop reason, why
  double p_success = std::numeric_limits<double>::quiet_NaN();  ///< detect
  /// detect: the fraction of the model seen through and of its near side occluded (NaN
  /// without a depth image)
  double seen_through = std::numeric_limits<double>::quiet_NaN();
  double occluded = std::numeric_limits<double>::quiet_NaN();
  CaseProbabilities probabilities{};                                ///< attribute
  Eigen::Isometry3d T_scene_model = Eigen::Isometry3d::Identity();  ///< estimate, mitigate
  metrics::AlignmentMetrics metrics;                                ///< estimate
  double score =
      std::numeric_limits<double>::quiet_NaN();  ///< estimate, mitigate: the overlap score
  int evaluations = 0, views = 0;                ///< mitigate
  /// mitigate: the error case of the mitigation that ran (none: none was available)
  ErrorCase mitigated = ErrorCase::none;
  std::vector<mitigation::Step> steps;  ///< mitigate: its own trace
  double ms = 0.0;
};

/// Wall time per stage kind, summed over the rounds.
struct StageTimes {
  /// The target cloud from the frame (crop to the task's region, isolated returns, sampling):
  /// set by the caller that made it (the pipeline starts from the observation).
  double crop = 0.0;
  double estimate = 0.0;  ///< ICP (with its scene preparation)
  double metrics = 0.0;   ///< alignment metrics and the overlap score
  double detect = 0.0;
  double attribute = 0.0;
  double mitigate = 0.0;
  double registration = 0.0;  ///< the global-registration baseline's features and RANSAC
  /// Of `mitigate`: the robot's share, moving the camera and capturing (set by the caller whose
  /// view source measures it; in simulation: physics and rendering).
  double robot = 0.0;
  double total = 0.0;  ///< the whole run
};

enum class Decision { grasp, give_up };
std::string_view to_string(Decision decision);

struct TriageResult {
  Decision decision = Decision::give_up;
  std::string reason;                                               ///< why this decision
  Eigen::Isometry3d T_scene_model = Eigen::Isometry3d::Identity();  ///< the estimate to grasp with
  geometry::PointCloud scene;                                       ///< the cloud it was fitted to
  metrics::AlignmentMetrics metrics;
  double score = 0.0;      ///< its overlap score
  double p_success = 0.0;  ///< the detector's last verdict
  bool accepted = false;   ///< the detector accepted the final estimate
  // The plain-ICP stage, for comparisons (the benchmark's "ICP alone" and the detector's
  // confusion).
  Eigen::Isometry3d T_icp = Eigen::Isometry3d::Identity();
  double first_p_success = 0.0;
  bool first_accepted = false;
  std::vector<ErrorCase> attributed;  ///< the source mitigated in each round
  int rounds = 0;                     ///< mitigation rounds run
  int evaluations = 0, views = 0;     ///< summed over the mitigations
  StageTimes ms;
  std::vector<StageRecord> trace;
};

class TriagePipeline {
 public:
  /// The stages are borrowed and must outlive the pipeline. Throws core::InputError for a bad
  /// config.
  TriagePipeline(const FailureDetector& detector, const ErrorAttributor& attributor,
                 Mitigations mitigations, PipelineConfig config);
  /// One triage of one observation. Throws core::InputError only for an observation without a
  /// model; a stage that cannot run says so in the trace.
  TriageResult run(const Observation& observation) const;

  const PipelineConfig& config() const { return config_; }

 private:
  const FailureDetector& detector_;
  const ErrorAttributor& attributor_;
  Mitigations mitigations_;
  PipelineConfig config_;
};

/// The benchmark's "always mitigate": plain ICP, then every available mitigation from that
/// estimate (each re-estimated by ICP), keeping the candidate with the highest overlap score on
/// its own cloud. No detector or attributor runs; the decision is always grasp.
TriageResult mitigate_all(const Observation& observation, const Mitigations& mitigations,
                          const PipelineConfig& config);

}  // namespace posetriage::core::pipeline
