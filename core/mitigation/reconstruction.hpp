#pragma once

// The mitigation for structural sensor noise: the learned reconstruction moves the distorted
// scene cloud back towards the surface it measured, then ICP runs again on the result.

#include <memory>

#include "core/learning/reconstructor.hpp"
#include "core/mitigation/mitigation.hpp"

namespace posetriage::core::mitigation {

/// Where the first round's model prior is placed and its ICP starts.
enum class ReconstructionStart {
  hypothesis,  ///< the hypothesis the first ICP started from (the paper: ICP again, as at first)
  estimate,    ///< the current (failed) estimate
};

struct ReconstructionConfig {
  ReconstructionStart start = ReconstructionStart::hypothesis;
  /// Reconstruct -> register rounds. The network is conditioned on model points placed by a
  /// prior; a later round reconstructs the original cloud again with the model placed by the
  /// last round's estimate, so a prior far from the truth is corrected step by step instead of
  /// pulling the cloud towards it (1: the paper's single pass).
  int rounds = 1;
  /// ICP on each reconstruction starts from the round's prior and also from the data: the model
  /// centroid moved onto the reconstruction's centroid (with the prior's rotation, and turned
  /// about the table normal by every 360/yaw_starts degrees) and the input estimate and
  /// hypothesis; the best by the overlap objective on that reconstruction wins.
  bool data_starts = false;
  int yaw_starts = 4;  ///< turns about the table normal of the centroid starts (1: none)
  /// Rounds stop early when the estimate moved less than this between two rounds.
  double converged_translation = 0.001;  ///< m
  double converged_rotation = 0.00873;   ///< rad (0.5 degrees)
  /// Keep the input estimate when the re-estimate scores lower by the overlap objective on the
  /// reconstructed cloud (off: always take the re-estimate, as the paper does).
  bool keep_better = false;
  /// The result is reported failed (estimate unchanged) when the reconstruction's points lie
  /// farther than this on average from the model at the re-estimate (D(P -> P_M), m): the
  /// reconstruction could not be brought into agreement with the model (0: never).
  double max_scene_distance = 0.0;
};

/// Reconstruction + ICP. The network sees a farthest point sample of the scene cloud (N points)
/// and the model cloud placed by a prior (the hypothesis, or the estimate; later rounds the
/// last estimate); every scene point is moved.
class Reconstruction : public Mitigation {
 public:
  Reconstruction(std::shared_ptr<const learning::Reconstructor> network,
                 const ReconstructionConfig& config = {});
  std::string_view name() const override { return "reconstruction"; }
  ErrorCase source() const override { return ErrorCase::noise; }
  /// One forward pass (one evaluation) per round and one ICP run per start; the first round runs
  /// whatever the budget (it cannot do less), later rounds stop at the budget's evaluations or
  /// time. not_applicable for a scene cloud with fewer points than the network takes.
  Result run(const Input& input, const Budget& budget) override;

 private:
  std::shared_ptr<const learning::Reconstructor> network_;
  ReconstructionConfig config_;
};

}  // namespace posetriage::core::mitigation
