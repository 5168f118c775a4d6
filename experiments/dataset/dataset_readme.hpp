#pragma once

#include <string>

#include "experiments/dataset/dataset_config.hpp"

namespace posetriage::experiments {

/// The README.md `posetriage generate` writes into a dataset folder: its layout and every field.
std::string dataset_readme(const DatasetConfig& config);

}  // namespace posetriage::experiments
