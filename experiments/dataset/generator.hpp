#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>

#include "experiments/dataset/dataset_config.hpp"

namespace posetriage::experiments {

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
void generate_dataset(DatasetConfig config, const GenerateOptions& options, std::ostream& report);

/// `posetriage dataset check`: validates schema, shapes, finite values, labels, checksums and BOP
/// cross-references of a dataset folder; prints a summary to `report` and returns the number of
/// problems found (each printed).
int check_dataset(const std::string& dir, std::ostream& report);

/// `posetriage dataset merge`: joins the shards found in `inputs` (folders of one dataset: same
/// config, seed and split) into a new folder `out` holding one shard of every sample.
void merge_datasets(const std::vector<std::string>& inputs, const std::string& out,
                    std::ostream& report);

}  // namespace posetriage::experiments
