#pragma once
// Moved: the scene config is experiments/config/scene_config.hpp (SceneConfig). This forwarding
// header and the alias below go once the last user has moved.
#include "experiments/config/scene_config.hpp"

namespace posetriage::experiments {
using DatasetConfig = SceneConfig;
inline SceneConfig load_dataset_config(const std::string& file) { return load_scene_config(file); }
}  // namespace posetriage::experiments
