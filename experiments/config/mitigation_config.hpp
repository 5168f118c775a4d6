#pragma once

#include <string>

#include "core/mitigation/bo_icp.hpp"
#include "core/mitigation/mitigation.hpp"
#include "core/mitigation/reconstruction.hpp"
#include "core/mitigation/robust_icp.hpp"
#include "experiments/config/nbv_config.hpp"

namespace posetriage::experiments::config {

/// configs/mitigation.yaml: how each mitigation runs and what it may spend. The registrations
/// inside (ICP, model index, metrics) are the scene config's: they have one owner.
/// Which mitigation runs for structural sensor noise.
enum class NoiseMitigation {
  reconstruction,  ///< the learned reconstruction, then ICP (the paper's)
  robust_icp,      ///< annealed ICP from data-seeded starts, best consensus (no learned part)
};

struct MitigationConfig {
  core::mitigation::Budget budget;  ///< the limits every mitigation is run with
  core::mitigation::BoIcpConfig bo_icp;
  std::string reconstruction_model =
      "models/reconstructor.pt";  ///< relative to the working directory
  core::mitigation::ReconstructionConfig reconstruction;
  /// noise.method: robust_icp by default (it needs no prior near the truth); from near
  /// hypotheses the reconstruction does better (configs/mitigation_near.yaml).
  NoiseMitigation noise = NoiseMitigation::robust_icp;
  core::mitigation::RobustIcpConfig robust_icp;
  NbvSettings next_best_view;  ///< the view planner and how the wrist camera moves
};

/// Reads and validates a mitigation config; absent keys keep their defaults. Throws
/// core::InputError naming the file and key.
MitigationConfig load_mitigation_config(const std::string& file);

class YamlReader;
/// The same from the sections of an open config (for configs that hold more sections).
void read_mitigation_sections(YamlReader& root, MitigationConfig& config);

}  // namespace posetriage::experiments::config
