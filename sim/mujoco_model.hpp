#pragma once

#include <map>
#include <memory>
#include <string>

struct mjModel_;
struct mjData_;

namespace posetriage::sim {

/// Owning handles of MuJoCo's model and data (freed with mj_deleteModel / mj_deleteData).
struct ModelDeleter {
  void operator()(mjModel_* m) const;
};
struct DataDeleter {
  void operator()(mjData_* d) const;
};
using ModelPtr = std::unique_ptr<mjModel_, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData_, DataDeleter>;

/// Compiles an MJCF document held in memory. `files` maps the names the document refers to
/// (mesh files) to paths on disk; they are read into MuJoCo's virtual file system. Throws
/// MujocoError with MuJoCo's message and `what` (e.g. the scene's name) on failure.
ModelPtr load_model(const std::string& mjcf, const std::map<std::string, std::string>& files,
                    const std::string& what);

/// Fresh simulation state for `model` (one per thread).
DataPtr make_data(const mjModel_* model);

}  // namespace posetriage::sim
