#pragma once

#include <string>

#include "experiments/config/scene_config.hpp"

namespace posetriage::experiments::dataset {

/// The README.md `posetriage generate` writes into a dataset folder: its layout and every field.
std::string dataset_readme(const config::SceneConfig& config);

}  // namespace posetriage::experiments::dataset
