#include "experiments/dataset/dataset_folder.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>

#include "core/error.hpp"
#include "experiments/dataset/bop_writer.hpp"

namespace posetriage::experiments::dataset {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// What a folder being claimed by another shard right now may already hold.
bool written_by_a_shard(const std::string& name) {
  return name.rfind("dataset.json", 0) == 0 || name.rfind("config.yaml", 0) == 0 ||
         name.rfind("README.md", 0) == 0 || name.rfind("manifest.json", 0) == 0 || name == "bop" ||
         name == "samples" || name == "shards" || name == ".chunks" || name == ".manifest.lock";
}

}  // namespace

ShardClaim::ShardClaim(const DatasetLayout& layout, const json& identity, int shard, int shards) {
  const fs::path root = layout.root;
  std::error_code ec;
  if (!fs::exists(layout.identity()) && fs::is_directory(root)) {
    // Without an identity the folder may only hold what another shard starting right now writes.
    for (const auto& entry : fs::directory_iterator(root)) {
      if (!written_by_a_shard(entry.path().filename().string()))
        throw core::InputError(root.string(),
                               "is not empty and holds no posetriage dataset (no dataset.json)");
    }
  }
  fs::create_directories(root, ec);
  if (ec) throw core::InputError(root.string(), "cannot create the folder: " + ec.message());
  if (::access(root.c_str(), W_OK) != 0) throw core::InputError(root.string(), "is not writable");
  // The identity comes first and is created only if absent (link() fails if it exists), so
  // shards starting together into one folder agree on it or refuse.
  if (!fs::exists(layout.identity())) {
    const std::string tmp = layout.identity().string() + ".tmp-" + std::to_string(::getpid());
    write_file_atomic(tmp, identity.dump(2) + "\n");
    const int linked = ::link(tmp.c_str(), layout.identity().c_str());
    const int error = errno;
    fs::remove(tmp, ec);
    if (linked != 0 && error != EEXIST) {
      throw core::InputError(layout.identity().string(),
                             std::string("cannot create: ") + std::strerror(error));
    }
  }
  const json theirs = read_json(layout.identity());
  for (const auto& [key, value] : identity.items()) {
    if (!theirs.contains(key) || theirs[key] != value) {
      throw core::InputError(root.string(),
                             "holds a different dataset (" + key + " " +
                                 (theirs.contains(key) ? theirs[key].dump() : "missing") +
                                 ", this run " + value.dump() +
                                 "): use another --out folder; datasets are never mixed");
    }
  }
  for (const fs::path& sub :
       {layout.scenes(), root / "samples", root / "shards", layout.chunk_dir(shard, shards)}) {
    fs::create_directories(sub, ec);
    if (ec) throw core::InputError(sub.string(), "cannot create: " + ec.message());
  }
  // One run per shard at a time: a second one (e.g. a requeued job) would delete the first's
  // chunk in progress. The lock goes with the process.
  const std::string lock = (layout.chunk_dir(shard, shards) / ".lock").string();
  lock_ = ::open(lock.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  if (lock_ < 0 || ::flock(lock_, LOCK_EX | LOCK_NB) != 0) {
    if (lock_ >= 0) ::close(lock_);
    throw core::InputError(root.string(), "another run of " + shard_name(shard, shards) +
                                              " is writing into this folder");
  }
}

ShardClaim::~ShardClaim() {
  if (lock_ >= 0) ::close(lock_);
}

}  // namespace posetriage::experiments::dataset
