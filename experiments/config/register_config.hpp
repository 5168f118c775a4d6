#pragma once

#include <cstdint>
#include <string>

#include "core/metrics/alignment.hpp"
#include "core/registration/icp.hpp"
#include "core/registration/model_index.hpp"

namespace posetriage::experiments::config {

/// How a mesh model becomes the model cloud P_M.
struct ModelSamplingConfig {
  int points = 2048;       ///< surface samples drawn from a mesh model (clouds are used as is)
  std::uint64_t seed = 1;  ///< seed of the surface sampling
};

/// Everything `posetriage register` is configured with (configs/icp.yaml).
struct RegisterConfig {
  core::registration::IcpConfig icp;
  core::registration::ModelIndexConfig index;
  core::metrics::AlignmentMetricsConfig metrics;
  ModelSamplingConfig model;
};

/// Reads and validates a register config; keys absent from the file keep their defaults.
/// Throws core::InputError naming the file and key.
RegisterConfig load_register_config(const std::string& file);

class YamlReader;
/// Reads the sections icp, model_index, metrics and model of an open config (for configs that
/// hold more sections); the caller finishes `root`.
void read_register_sections(YamlReader& root, RegisterConfig& config);

/// The effective config as YAML text, in the file's layout.
std::string to_yaml(const RegisterConfig& config);

}  // namespace posetriage::experiments::config
