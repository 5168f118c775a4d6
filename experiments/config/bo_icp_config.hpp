#pragma once

#include <string>

#include "core/mitigation/bo_icp.hpp"

namespace posetriage::experiments::config {

class YamlReader;

/// Reads the keys of a `bo_icp:` section (configs/mitigation.yaml) over the built-in defaults,
/// validates them and finishes the section: an unknown key or a value out of range is a
/// core::InputError naming the file and `bo_icp.<key>`.
core::mitigation::BoIcpConfig read_bo_icp_config(YamlReader& section);

/// The `bo_icp` section of a config file (the file may hold other sections, which are left
/// unread: only a misspelling inside `bo_icp` is an error here).
core::mitigation::BoIcpConfig load_bo_icp_config(const std::string& file);

/// The effective config as a YAML `bo_icp:` section, in the file's layout.
std::string to_yaml(const core::mitigation::BoIcpConfig& config);

}  // namespace posetriage::experiments::config
