#pragma once

// Claiming a dataset folder for one shard of a `generate` run: the folder's identity (a dataset
// is never mixed with another) and the lock that keeps a second run of the same shard out.

#include <nlohmann/json.hpp>

#include "experiments/dataset/dataset_layout.hpp"

namespace posetriage::experiments::dataset {

/// The claim on one shard of a dataset folder, held while the object lives (an flock that goes
/// with the process, so a killed run leaves nothing to clean up).
class ShardClaim {
 public:
  /// Creates the folder (or checks that it is empty or holds this dataset), writes `identity`
  /// as dataset.json if absent (shards starting together agree on it or refuse), checks that an
  /// existing one matches key by key, creates the shard's subfolders and takes the shard's lock.
  /// Throws core::InputError naming the folder for a foreign or different dataset, a folder
  /// that cannot be written, or another run of the same shard.
  ShardClaim(const DatasetLayout& layout, const nlohmann::json& identity, int shard, int shards);
  ~ShardClaim();
  ShardClaim(const ShardClaim&) = delete;
  ShardClaim& operator=(const ShardClaim&) = delete;

 private:
  int lock_ = -1;
};

}  // namespace posetriage::experiments::dataset
