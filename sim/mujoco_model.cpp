#include "sim/mujoco_model.hpp"

#include <mujoco/mujoco.h>

#include <cstring>
#include <fstream>
#include <sstream>

#include "sim/mujoco_error.hpp"

namespace posetriage::sim {

void ModelDeleter::operator()(mjModel* m) const { mj_deleteModel(m); }
void DataDeleter::operator()(mjData* d) const { mj_deleteData(d); }

namespace {

// A virtual file system that frees itself.
struct Vfs {
  mjVFS vfs;
  Vfs() { mj_defaultVFS(&vfs); }
  ~Vfs() { mj_deleteVFS(&vfs); }
  Vfs(const Vfs&) = delete;
  Vfs& operator=(const Vfs&) = delete;
};

// Adds `bytes` to the file system under `name`.
void add_file(mjVFS& vfs, const std::string& name, const std::string& bytes,
              const std::string& what) {
  const int status = mj_makeEmptyFileVFS(&vfs, name.c_str(), static_cast<int>(bytes.size()));
  if (status == 2) throw MujocoError(what + ": two files named " + name);
  if (status != 0) throw MujocoError(what + ": MuJoCo's virtual file system is full");
  std::memcpy(vfs.filedata[mj_findFileVFS(&vfs, name.c_str())], bytes.data(), bytes.size());
}

}  // namespace

ModelPtr load_model(const std::string& mjcf, const std::map<std::string, std::string>& files,
                    const std::string& what) {
  install_mujoco_hooks();
  MujocoScope scope("loading " + what);
  auto vfs = std::make_unique<Vfs>();
  // The document itself, then every referenced file under the name the document uses.
  const std::string name = "posetriage_scene.xml";
  add_file(vfs->vfs, name, mjcf, what);
  for (const auto& [vfs_name, path] : files) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw MujocoError(what + ": cannot read mesh file " + path);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    add_file(vfs->vfs, vfs_name, bytes.str(), what);
  }
  char error[1024] = "";
  mjModel* model = mj_loadXML(name.c_str(), &vfs->vfs, error, sizeof(error));
  if (model == nullptr) throw MujocoError("MuJoCo rejected " + what + ": " + error);
  return ModelPtr(model);
}

DataPtr make_data(const mjModel* model) {
  install_mujoco_hooks();
  return DataPtr(mj_makeData(model));
}

}  // namespace posetriage::sim
