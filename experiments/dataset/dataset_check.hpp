#pragma once

// `posetriage dataset check` and `dataset merge`: a dataset folder validated whole, and shards
// joined into one dataset (defined in dataset_check.cpp).

#include <iosfwd>
#include <string>
#include <vector>

namespace posetriage::experiments::dataset {

/// `posetriage dataset check`: validates schema, shapes, finite values, labels, checksums and BOP
/// cross-references of a dataset folder; prints a summary to `report` and returns the number of
/// problems found (each printed).
int check_dataset(const std::string& dir, std::ostream& report);

/// `posetriage dataset merge`: joins the shards found in `inputs` (folders of one dataset: same
/// config, seed and split) into a new folder `out` holding one shard of every sample.
void merge_datasets(const std::vector<std::string>& inputs, const std::string& out,
                    std::ostream& report);

}  // namespace posetriage::experiments::dataset
