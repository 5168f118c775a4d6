#pragma once

// The folder layout of a dataset, shared by generate, check and merge.

#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

namespace posetriage::experiments::dataset {

class SampleTable;

constexpr const char* kDatasetFormat = "posetriage-dataset";
constexpr int kDatasetVersion = 3;  // 2: grasp_outcome and grasp_lift; 3: adds_hypothesis

/// Where each part of a dataset lives under its folder.
struct DatasetLayout {
  std::filesystem::path root;

  std::filesystem::path identity() const { return root / "dataset.json"; }
  std::filesystem::path manifest() const { return root / "manifest.json"; }
  std::filesystem::path config() const { return root / "config.yaml"; }
  std::filesystem::path readme() const { return root / "README.md"; }
  std::filesystem::path bop() const { return root / "bop"; }
  std::filesystem::path scenes() const { return root / "bop" / "train"; }
  std::filesystem::path scene(int scene_id) const;
  std::filesystem::path shard_file(int shard, int shards) const;    ///< samples/shard-K-of-M.h5
  std::filesystem::path shard_record(int shard, int shards) const;  ///< shards/shard-K-of-M.json
  std::filesystem::path chunk_dir(int shard, int shards) const;     ///< .chunks/shard-K-of-M
  std::filesystem::path chunk_file(int shard, int shards, int chunk) const;
};

/// "000042": BOP's six-digit ids of scenes, images and objects.
std::string number6(int id);

/// "shard-0002-of-0004".
std::string shard_name(int shard, int shards);

/// Sample indices of shard K/M among num: K, K + M, ...; their count.
inline int shard_size(int num, int shard, int shards) {
  return shard < num ? (num - shard + shards - 1) / shards : 0;
}

/// Counts of a table: samples, rejected, per_case, per_object (names by obj_id),
/// rejected_by_reason.
nlohmann::json summarise_samples(const SampleTable& table,
                                 const std::map<int, std::string>& object_names);

/// Writes shards/shard-K-of-M.json for the finished shard file (counts, sha256, revision).
void write_shard_record(const DatasetLayout& layout, int shard, int shards,
                        const SampleTable& table, const std::map<int, std::string>& object_names);

/// Rewrites manifest.json from the identity, the config text and every shard record present.
void write_manifest(const DatasetLayout& layout, const nlohmann::json& identity,
                    const std::string& config_yaml);

/// A JSON file; throws core::InputError naming it if it cannot be read or parsed.
nlohmann::json read_json(const std::filesystem::path& path);

}  // namespace posetriage::experiments::dataset
