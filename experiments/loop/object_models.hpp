#pragma once

// The model of an object as every registration of a run sees it: the model cloud P_M sampled
// from its surface mesh, and the model index ICP matches against. Built once per object.

#include <Eigen/Core>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/geometry/mesh.hpp"
#include "core/registration/model_index.hpp"
#include "experiments/config/register_config.hpp"
#include "scenes/object_spec.hpp"

namespace posetriage::experiments::loop {

/// The model cloud of a mesh: `sampling.points` area-uniform surface samples drawn with
/// `sampling.seed`, the same points for the training data and for serving.
std::vector<Eigen::Vector3d> model_cloud(const core::geometry::TriangleMesh& mesh,
                                         const config::ModelSamplingConfig& sampling);

/// One object's model cloud and its index.
struct ObjectModel {
  const scenes::ObjectSpec* spec = nullptr;
  std::vector<Eigen::Vector3d> points;
  std::unique_ptr<core::registration::ModelIndex> index;
};

/// The models of a catalog's objects, each built the first time it is asked for.
class ObjectModels {
 public:
  /// `catalog` must outlive this.
  ObjectModels(const scenes::ObjectCatalog& catalog, const config::RegisterConfig& registration);

  /// The model of the catalog's object `name` (core::InputError for an unknown name).
  const ObjectModel& get(const std::string& name);

 private:
  const scenes::ObjectCatalog& catalog_;
  config::ModelSamplingConfig sampling_;
  core::registration::ModelIndexConfig index_;
  std::map<std::string, ObjectModel> models_;
};

}  // namespace posetriage::experiments::loop
