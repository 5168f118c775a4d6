#pragma once

// The next_best_view section: the mitigation's settings (core) and how the robot moves its wrist
// camera for it (robot layer).

#include <string>

#include "core/mitigation/next_best_view.hpp"
#include "robot/view_source.hpp"

namespace posetriage::experiments::config {

/// Everything the next_best_view section sets.
struct NbvSettings {
  core::mitigation::NextBestViewConfig mitigation;
  robot::RobotViewSourceConfig camera;
};

class YamlReader;
/// Reads the next_best_view section of an open config (absent keys keep their defaults); the
/// caller finishes `root`. Unknown keys and bad values are core::InputError naming the key.
void read_nbv_section(YamlReader& root, NbvSettings& settings);

/// The next_best_view section of a config file (configs/mitigation.yaml); the file's other
/// sections are left unread (only a misspelling inside next_best_view is an error here).
NbvSettings load_nbv_config(const std::string& file);

}  // namespace posetriage::experiments::config
