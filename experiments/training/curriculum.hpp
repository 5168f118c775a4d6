#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "experiments/config/train_config.hpp"

namespace posetriage::experiments::training {

/// The shares of each --data folder at `epoch`: the curriculum's weights, linear between its
/// points, held before the first and after the last; folders without training examples get 0.
std::vector<double> curriculum_weights(int epoch,
                                       const std::vector<config::CurriculumPoint>& curriculum,
                                       const std::vector<std::vector<std::int64_t>>& by_dataset);

/// The training examples of one epoch under a curriculum: `epoch_size` draws (0: `total`), each
/// folder picked with its share, its examples taken in a shuffled order and reshuffled when used
/// up. `by_dataset[d]` lists folder d's training examples. Deterministic for the state of `rng`.
std::vector<std::int64_t> curriculum_rows(int epoch, std::mt19937_64& rng,
                                          const std::vector<config::CurriculumPoint>& curriculum,
                                          int epoch_size,
                                          const std::vector<std::vector<std::int64_t>>& by_dataset,
                                          std::size_t total);

}  // namespace posetriage::experiments::training
