#pragma once

// The one interface every mitigation implements (BO-ICP for bad initialisation, learned
// reconstruction for structural noise, next-best-view for occlusion), so the triage pipeline and
// the tests call them uniformly: a cloud, the current estimate and the attribution in; a new
// estimate, the cloud it was fitted to, why it stopped and a trace out.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <chrono>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/error_case.hpp"
#include "core/geometry/camera.hpp"
#include "core/geometry/point_cloud.hpp"
#include "core/metrics/alignment.hpp"
#include "core/registration/icp.hpp"
#include "core/registration/model_index.hpp"

namespace posetriage::core::mitigation {

/// What a mitigation may spend; it stops at the first limit reached and returns its best result.
/// A limit <= 0 is no limit, but every mitigation also has its own configured budget.
struct Budget {
  int max_evaluations = 0;   ///< ICP runs (BO-ICP), forward passes (reconstruction)
  double max_seconds = 0.0;  ///< s of wall time
  int max_views = 0;         ///< captures from new viewpoints (next-best-view)
};

/// Why a mitigation stopped.
enum class StopReason {
  finished,        ///< its own schedule ran out (all iterations, the field stagnated, ...)
  evaluations,     ///< Budget::max_evaluations reached
  time,            ///< Budget::max_seconds reached
  views,           ///< Budget::max_views reached
  not_applicable,  ///< it cannot run on this input (says why in `message`); the estimate is
                   ///< unchanged
  failed,          ///< it ran but produced nothing usable (says why); the estimate is unchanged
};

std::string_view to_string(StopReason reason);

/// The limit of `budget` that `evaluations` used since `start` have reached, if any
/// (evaluations before time; zero limits never stop).
std::optional<StopReason> budget_spent(const Budget& budget, int evaluations,
                                       std::chrono::steady_clock::time_point start);

/// The plane a target rests on, in the scene frame: the points p with normal . p + offset = 0,
/// `normal` a unit vector pointing away from the support (up).
struct SupportPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;  ///< m
};

/// Everything a mitigation sees. The scene frame is the frame of `scene` (the capturing
/// camera's, OpenCV convention); estimates map model points into it.
struct Input {
  const registration::ModelIndex* model =
      nullptr;                 ///< the target's model cloud, object frame (required)
  geometry::PointCloud scene;  ///< P: the target's cropped cloud, scene frame, m
  /// Optional: the whole captured cloud (scene frame, m) the crop was cut from; next-best-view
  /// looks for occluders in it (and in `scene` when it is empty).
  geometry::PointCloud full_scene;
  Eigen::Isometry3d T_world_scene = Eigen::Isometry3d::Identity();  ///< where the scene frame is
  Eigen::Isometry3d T_scene_model_init =
      Eigen::Isometry3d::Identity();                                ///< hypothesis of the first ICP
  Eigen::Isometry3d T_scene_model = Eigen::Isometry3d::Identity();  ///< the current estimate
  Eigen::Vector3d up_scene = Eigen::Vector3d::UnitZ();  ///< the table normal in the scene frame
  /// The intrinsics of the camera whose frame the scene frame is, when every point of `scene`
  /// was seen by that camera (absent after another view's points joined the cloud).
  std::optional<geometry::PinholeCamera> camera;
  /// The table the target stands on, when known (the simulator's, world z = 0; a plane fitted to
  /// recorded depth).
  std::optional<SupportPlane> support;
  ErrorCase attribution = ErrorCase::none;  ///< what the attributor said
  std::array<double, 4> probabilities{};    ///< its class probabilities (none..occlusion)
  registration::IcpConfig icp;  ///< how every ICP run inside the mitigation is configured
  metrics::AlignmentMetricsConfig metrics;  ///< thresholds of the scores it reports
};

/// One step of a mitigation, for the trace (printed by `run`, saved by the benchmark).
struct Step {
  std::string what;    ///< e.g. "bo iteration 12", "view 2", "reconstruct"
  double score = 0.0;  ///< the mitigation's own objective after the step (higher is better)
  double ms = 0.0;     ///< wall time of the step
  Eigen::Isometry3d T_scene_model = Eigen::Isometry3d::Identity();  ///< estimate after it
};

/// What a mitigation returns: always a usable estimate (the input's when it could not improve).
struct Result {
  Eigen::Isometry3d T_scene_model = Eigen::Isometry3d::Identity();  ///< the new estimate
  /// The cloud the new estimate was fitted to, scene frame: the input's (BO-ICP), the
  /// reconstruction, or the fused/replaced observation after a camera move.
  geometry::PointCloud scene;
  registration::IcpResult icp;        ///< the final ICP run
  metrics::AlignmentMetrics metrics;  ///< of the new estimate against `scene`
  double score = 0.0;                 ///< the mitigation's objective of the new estimate
  StopReason stop = StopReason::finished;
  std::string message;  ///< why it stopped, for people
  /// Whether the triage runs ICP on `scene` from the new estimate once more (the default; a no-op
  /// for an estimate that is already ICP's answer on that cloud). False for an estimate that
  /// ICP on the captured cloud would pull back to where the noise puts it.
  bool refit = true;
  int evaluations = 0;  ///< ICP runs / forward passes used
  int views = 0;        ///< new viewpoints captured
  /// `scene` is still the input camera's view, though views were taken (they only informed the
  /// pose): later estimates may use that camera's image (Input::camera) as before.
  bool scene_is_input_view = false;
  double ms = 0.0;  ///< wall time of run()
  std::vector<Step> trace;
};

/// A mitigation for one error source.
class Mitigation {
 public:
  virtual ~Mitigation() = default;
  /// A short name for traces and reports ("bo_icp", "reconstruction", "next_best_view").
  virtual std::string_view name() const = 0;
  /// The error source it is made for.
  virtual ErrorCase source() const = 0;
  /// Runs within `budget` (and its own configured limits). Throws core::InputError only for an
  /// input that breaks the contract above (no model); everything else is reported in Result.
  virtual Result run(const Input& input, const Budget& budget) = 0;
};

/// The paper's overlap objective of BO-ICP (Sec. III-C-2) for model points placed by
/// T_scene_model: Omega = F - RMSE_inlier when F > 0, else Omega_D- = -||centroid(P_M,T) -
/// centroid(P)||. F is F_tau1 and RMSE_inlier uses tau_3 of `config`; distances in metres.
double overlap_score(const metrics::AlignmentMetrics& metrics,
                     const std::vector<Eigen::Vector3d>& model,
                     const std::vector<Eigen::Vector3d>& scene,
                     const Eigen::Isometry3d& T_scene_model);

/// ICP starts seeded from the data instead of a prior: the model's centroid (object frame) moved
/// onto the centroid of `cloud` (scene frame) under rotation R, then turned about `up` (the
/// table normal, through that centroid) by every 360/turns degrees; `turns` starts (none for an
/// empty cloud or turns < 1).
std::vector<Eigen::Isometry3d> centroid_starts(const Eigen::Vector3d& model_centroid,
                                               const std::vector<Eigen::Vector3d>& cloud,
                                               const Eigen::Matrix3d& R, const Eigen::Vector3d& up,
                                               int turns);

}  // namespace posetriage::core::mitigation
