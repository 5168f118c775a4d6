#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/geometry/camera.hpp"
#include "core/geometry/mesh.hpp"
#include "scenes/object_spec.hpp"
#include "sim/sample.hpp"

namespace posetriage::experiments::dataset {

/// One object of a BOP dataset: its id (obj_id, 1-based) and surface in its own frame (m).
struct BopModel {
  int obj_id = 0;
  const scenes::ObjectSpec* spec = nullptr;
  core::geometry::TriangleMesh mesh;
};

/// Writes `models/obj_XXXXXX.ply` (millimetres) and `models/models_info.json` (diameter, min and
/// size per axis, symmetries where the shape has them) under `bop_dir`, each file atomically.
void write_bop_models(const std::string& bop_dir, const std::vector<BopModel>& models);

/// Writes `camera.json` (intrinsics, depth_scale) under `bop_dir` atomically.
void write_bop_camera(const std::string& bop_dir, const core::geometry::PinholeCamera& camera,
                      double depth_scale);

/// One BOP scene folder being filled: rgb/, depth/ (uint16, value x depth_scale = mm), mask/,
/// mask_visib/ and, on finish(), scene_camera.json, scene_gt.json and scene_gt_info.json.
/// Visibility counts come from the ideal depth's labels, not from the sensor's depth.
class BopSceneWriter {
 public:
  /// `folder` is created; `models` maps catalog object names to their models.
  BopSceneWriter(std::string folder, double depth_scale,
                 const std::map<std::string, const BopModel*>& models);

  /// Adds image `im_id` of a sample (every placed object is annotated, target first).
  void add(int im_id, const sim::Sample& sample);
  /// Writes the scene JSON files.
  void finish();

 private:
  std::string folder_;
  double depth_scale_;
  const std::map<std::string, const BopModel*>& models_;
  struct Json;
  std::shared_ptr<Json> json_;  // nlohmann::json kept out of the header
};

/// Writes `text` to `path` through a temporary file in the same folder and a rename; throws
/// core::InputError naming the file if it cannot be written completely.
void write_file_atomic(const std::string& path, const std::string& text);

/// fsync()s a written file so that a rename after it cannot expose missing bytes after a crash.
void sync_file(const std::string& path);

}  // namespace posetriage::experiments::dataset
