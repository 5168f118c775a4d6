#include "experiments/loop/object_models.hpp"

#include "core/geometry/sampling.hpp"

namespace posetriage::experiments::loop {

std::vector<Eigen::Vector3d> model_cloud(const core::geometry::TriangleMesh& mesh,
                                         const config::ModelSamplingConfig& sampling) {
  return core::geometry::sample_surface(mesh, static_cast<std::size_t>(sampling.points),
                                        sampling.seed)
      .points;
}

ObjectModels::ObjectModels(const scenes::ObjectCatalog& catalog,
                           const config::RegisterConfig& registration)
    : catalog_(catalog), sampling_(registration.model), index_(registration.index) {}

const ObjectModel& ObjectModels::get(const std::string& name) {
  ObjectModel& m = models_[name];
  if (!m.index) {
    m.spec = &catalog_.find(name);
    m.points = model_cloud(scenes::surface_mesh(*m.spec), sampling_);
    m.index = std::make_unique<core::registration::ModelIndex>(m.points, index_);
  }
  return m;
}

}  // namespace posetriage::experiments::loop
