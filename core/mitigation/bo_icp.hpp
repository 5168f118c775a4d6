#pragma once

// BO-ICP (Biggie et al. 2023; paper Sec. III-C-2): the mitigation for a bad initial hypothesis.
// Bayesian optimisation searches the initial transformation of ICP; each candidate start is
// scored by running ICP from it and measuring the overlap of the result with the scene
// (overlap_score: Omega = F - RMSE_inlier, else minus the centroid distance).

#include <cmath>
#include <cstdint>
#include <string_view>

#include "core/mitigation/mitigation.hpp"

namespace posetriage::core::mitigation {

/// BO-ICP settings. The search runs in stages, as the public BO-ICP code does: first the
/// rotation of the start (its translation puts the model's centroid on the scene cloud's
/// centroid), then the translation about the best rotation found. Each stage draws random
/// (Latin hypercube) samples, then runs BO iterations that start ICP where the Expected
/// Improvement of a Matérn 5/2 GP over the scores is highest. The first stop reached (target
/// score, patience, a budget) ends the whole search; a final full ICP then polishes the best run.
///
/// Rotation parametrisation: a start's rotation is R = R_up * Rz(yaw) * Ry(pitch) * Rx(roll) *
/// R_up^T * R_estimate, an offset from the incoming estimate's rotation about axes where z is the
/// table normal (Input::up_scene), applied about the model's centroid. So (0, 0, 0) is the
/// estimate's rotation, yaw turns the object on the table, and roll / pitch tip it. With yaw and
/// roll in +-pi and pitch in +-pi/2 (the defaults) the Z-Y-X angles cover every rotation once.
struct BoIcpConfig {
  // Search stages.
  int rotation_samples = 20;     ///< random starts of the rotation stage
  int rotation_iterations = 35;  ///< BO iterations of the rotation stage
  int translation_samples =
      20;  ///< random starts of the translation stage (0 with 0 iterations skips it)
  int translation_iterations = 35;  ///< BO iterations of the translation stage
  // Search bounds.
  double roll_range = M_PI;         ///< rad, roll offsets searched in [-range, range], <= pi
  double pitch_range = M_PI / 2.0;  ///< rad, pitch offsets searched in [-range, range], <= pi
  double yaw_range = M_PI;          ///< rad, yaw offsets searched in [-range, range], <= pi
  /// m, least half-extent of the translation box about the scene cloud's centroid; per axis the
  /// half-extent is max(this, translation_extent_scale x the cloud's half-size on that axis).
  double translation_min_half_extent = 0.05;
  double translation_extent_scale = 1.0;  ///< of the scene cloud's half-size per axis, >= 0
  // Stopping.
  /// Stops the search once a candidate's overlap score reaches this (F_tau1 - RMSE_inlier, so at
  /// most the share of model points the view shows); > 1 never stops early.
  double target_score = 0.6;
  /// Stops the search after this many ICP runs in a row that raise the best score by less than
  /// min_improvement (the right basin, once found, is refined, not left); 0 = never.
  int patience = 20;
  double min_improvement = 0.01;  ///< score units (F_tau1 - RMSE_inlier in m), >= 0
  int max_evaluations = 0;   ///< ICP runs in all (final run included); 0 = only the stages limit
  double max_seconds = 0.0;  ///< s of wall time; 0 = no own limit
  // Gaussian process and acquisition.
  double xi = 0.01;             ///< EI exploration margin, standardised score units, >= 0
  int refit_every = 5;          ///< BO iterations between hyperparameter refits (>= 1)
  int gp_restarts = 1;          ///< random restarts of each refit
  int gp_fit_evaluations = 40;  ///< likelihood evaluations per refit start
  int acquisition_global_evaluations = 200;  ///< EI evaluations of the global search (DIRECT-L)
  int acquisition_local_evaluations = 40;    ///< EI evaluations of the local polish (BOBYQA)
  // ICP and scoring.
  int inner_icp_iterations =
      30;  ///< max ICP iterations of each candidate (the final run uses Input::icp)
  int score_model_points = 512;  ///< model points (an even stride) the search score uses; 0 = all
  std::uint64_t seed = 1;        ///< seed of the random samples and GP restarts
};

/// Throws core::InputError("bo_icp.<key>", ...) for the first value out of range.
void validate(const BoIcpConfig& config);

/// BO-ICP on the once-prepared scene. Deterministic for a config (its seed) and input.
class BoIcp : public Mitigation {
 public:
  /// Validates `config` (throws core::InputError).
  explicit BoIcp(const BoIcpConfig& config = {});

  std::string_view name() const override { return "bo_icp"; }
  ErrorCase source() const override { return ErrorCase::bad_init; }

  /// Searches from Input::T_scene_model (evaluation 0, scored as it is, no ICP run). Result:
  /// the best estimate over every evaluation (never scoring below the incoming one), `icp` the
  /// run that produced it, `evaluations` the ICP runs, `trace` the incoming estimate, then one
  /// step per ICP run. Budget::max_evaluations counts ICP runs including the final full one.
  Result run(const Input& input, const Budget& budget) override;

  const BoIcpConfig& config() const { return config_; }

 private:
  BoIcpConfig config_;
};

}  // namespace posetriage::core::mitigation
