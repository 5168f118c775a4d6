#pragma once

// The mitigation for structural sensor noise: the learned reconstruction moves the distorted
// scene cloud back towards the surface it measured, then ICP runs again on the result.

#include <memory>

#include "core/learning/reconstructor.hpp"
#include "core/mitigation/mitigation.hpp"

namespace posetriage::core::mitigation {

/// Where the ICP on the reconstructed cloud starts.
enum class ReconstructionStart {
  hypothesis,  ///< the hypothesis the first ICP started from (the paper: ICP again, as at first)
  estimate,    ///< the current (failed) estimate
};

struct ReconstructionConfig {
  ReconstructionStart start = ReconstructionStart::hypothesis;
  /// Keep the input estimate when the re-estimate scores lower by the overlap objective on the
  /// reconstructed cloud (off: always take the re-estimate, as the paper does).
  bool keep_better = false;
};

/// Reconstruction + ICP. The network sees a farthest point sample of the scene cloud (N points)
/// and the model cloud placed by the initial hypothesis; every scene point is moved.
class Reconstruction : public Mitigation {
 public:
  Reconstruction(std::shared_ptr<const learning::Reconstructor> network,
                 const ReconstructionConfig& config = {});
  std::string_view name() const override { return "reconstruction"; }
  ErrorCase source() const override { return ErrorCase::noise; }
  /// One forward pass (one evaluation) and one ICP run, whatever the budget (it cannot do less);
  /// not_applicable for a scene cloud with fewer points than the network takes.
  Result run(const Input& input, const Budget& budget) override;

 private:
  std::shared_ptr<const learning::Reconstructor> network_;
  ReconstructionConfig config_;
};

}  // namespace posetriage::core::mitigation
