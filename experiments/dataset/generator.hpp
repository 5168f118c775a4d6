#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>

#include "experiments/config/scene_config.hpp"

namespace posetriage::experiments::dataset {

/// How one `posetriage generate` run is split and where it writes.
struct GenerateOptions {
  std::string out;         ///< dataset folder
  int num = 0;             ///< sample indices; 0: the config's dataset.num_samples
  int shard = 0;           ///< K of --shard K/M: this run takes the indices i with i % M == K
  int shards = 1;          ///< M
  std::uint64_t seed = 1;  ///< run seed: sample i of seed S is the same whatever K/M and workers
  int workers = 1;  ///< processes on this machine, each with its own MuJoCo data and GL context
  bool progress = true;  ///< progress bar on stderr
};

/// Generates (or resumes) one shard of a dataset into options.out: BOP images under bop/, the
/// shard's HDF5 training samples under samples/, manifest.json and the dataset README. Samples
/// are committed in chunks (one BOP scene folder and one HDF5 file each, renamed into place), so
/// a killed run continues where it stopped when started again with the same arguments. Prints the
/// summary to `report`. Throws core::InputError for bad options, a folder holding another
/// dataset, or a failed write (the chunk in progress is not committed).
void generate_dataset(config::SceneConfig config, const GenerateOptions& options,
                      std::ostream& report);

}  // namespace posetriage::experiments::dataset
