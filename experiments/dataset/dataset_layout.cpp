// The dataset folder layout and the records shared by generate, check and merge.

#include "experiments/dataset/dataset_layout.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "core/error.hpp"
#include "experiments/dataset/bop_writer.hpp"
#include "experiments/dataset/sample_table.hpp"
#include "experiments/io/sha256.hpp"
#include "experiments/revision.hpp"

namespace posetriage::experiments::dataset {

namespace fs = std::filesystem;
using nlohmann::json;

std::string shard_name(int shard, int shards) {
  char buffer[48];
  std::snprintf(buffer, sizeof(buffer), "shard-%04d-of-%04d", shard, shards);
  return buffer;
}

std::string number6(int id) {
  char buffer[16];
  std::snprintf(buffer, sizeof(buffer), "%06d", id);
  return buffer;
}

fs::path DatasetLayout::scene(int scene_id) const { return scenes() / number6(scene_id); }
fs::path DatasetLayout::shard_file(int k, int m) const {
  return root / "samples" / (shard_name(k, m) + ".h5");
}
fs::path DatasetLayout::shard_record(int k, int m) const {
  return root / "shards" / (shard_name(k, m) + ".json");
}
fs::path DatasetLayout::chunk_dir(int k, int m) const {
  return root / ".chunks" / shard_name(k, m);
}
fs::path DatasetLayout::chunk_file(int k, int m, int chunk) const {
  return chunk_dir(k, m) / ("chunk-" + number6(chunk) + ".h5");
}

namespace {
constexpr const char* kCaseNames[] = {"none", "noise", "bad_init", "occlusion"};
}  // namespace

json summarise_samples(const SampleTable& t, const std::map<int, std::string>& object_names) {
  json cases = json::object(), objects = json::object(), reasons = json::object();
  for (const char* name : kCaseNames) cases[name] = 0;
  for (std::size_t n = 0; n < t.size(); ++n) {
    const char* c = kCaseNames[std::clamp<int>(t.error_case[n], 0, 3)];
    cases[c] = cases[c].get<int>() + 1;
    const auto name = object_names.find(t.object_id[n]);
    const std::string object =
        name != object_names.end() ? name->second : "obj_" + number6(t.object_id[n]);
    objects[object] = objects.value(object, 0) + 1;
  }
  for (std::int8_t r : t.rejected_reason) {
    const std::string reason = to_string(static_cast<RejectReason>(r));
    reasons[reason] = reasons.value(reason, 0) + 1;
  }
  return {{"samples", t.size()},
          {"rejected", t.rejected_index.size()},
          {"per_case", cases},
          {"per_object", objects},
          {"rejected_by_reason", reasons}};
}

void write_shard_record(const DatasetLayout& layout, int k, int m, const SampleTable& table,
                        const std::map<int, std::string>& object_names) {
  const fs::path file = layout.shard_file(k, m);
  json record = summarise_samples(table, object_names);
  record["shard"] = k;
  record["shards"] = m;
  record["file"] = fs::relative(file, layout.root).string();
  record["sha256"] = io::sha256_file(file.string());
  record["revision"] = kGitRevision;
  fs::create_directories(layout.shard_record(k, m).parent_path());
  write_file_atomic(layout.shard_record(k, m).string(), record.dump(2) + "\n");
}

void write_manifest(const DatasetLayout& layout, const json& identity,
                    const std::string& config_yaml) {
  // Shards finishing together take turns: each reads every record and writes the manifest.
  const std::string lock_path = (layout.root / ".manifest.lock").string();
  const int lock = ::open(lock_path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  if (lock >= 0) ::flock(lock, LOCK_EX);
  struct Unlock {
    int fd;
    ~Unlock() {
      if (fd >= 0) ::close(fd);
    }
  } unlock{lock};
  json manifest = identity;
  const int shard_count = identity.at("shards").get<int>();
  manifest["revision"] = kGitRevision;
  manifest["config"] = config_yaml;
  json shards = json::array();
  json totals = {{"samples", 0},
                 {"rejected", 0},
                 {"per_case", json::object()},
                 {"per_object", json::object()},
                 {"rejected_by_reason", json::object()}};
  for (int k = 0; k < shard_count; ++k) {
    const fs::path record = layout.shard_record(k, shard_count);
    if (!fs::exists(record)) continue;
    const json r = read_json(record);
    shards.push_back(r);
    totals["samples"] = totals["samples"].get<int>() + r["samples"].get<int>();
    totals["rejected"] = totals["rejected"].get<int>() + r["rejected"].get<int>();
    for (const char* group : {"per_case", "per_object", "rejected_by_reason"}) {
      for (const auto& [key, value] : r[group].items()) {
        totals[group][key] = totals[group].value(key, 0) + value.get<int>();
      }
    }
  }
  manifest["complete"] = static_cast<int>(shards.size()) == shard_count;
  manifest["counts"] = totals;
  manifest["shard_files"] = shards;
  write_file_atomic(layout.manifest().string(), manifest.dump(2) + "\n");
}

json read_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw core::InputError(path.string(), "cannot read");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw core::InputError(path.string(), std::string("is not valid JSON: ") + e.what());
  }
}

}  // namespace posetriage::experiments::dataset
