#include "sim/world.hpp"

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "sim/mujoco_error.hpp"

namespace posetriage::sim {

std::size_t LabeledView::pixels_of(int id) const {
  return static_cast<std::size_t>(std::count(object_id.begin(), object_id.end(), id));
}

SimWorld::SimWorld(const scenes::SceneSpec& spec) : spec_(spec) {
  const scenes::SceneMjcf mjcf = scenes::build_mjcf(spec);
  std::string objects;
  for (const scenes::PlacedObject& o : spec.objects) {
    objects +=
        (objects.empty() ? "" : ", ") + scenes::body_name(o.id) + " = '" + o.object.name + "'";
  }
  model_ = load_model(mjcf.xml, mjcf.files, "scene '" + spec.name + "' (" + objects + ")");
  data_ = make_data(model_.get());
  mj_forward(model_.get(), data_.get());

  // Geom -> object id, through the object bodies and the occluder geoms' names.
  geom_object_.assign(model_->ngeom, 0);
  for (const scenes::PlacedObject& o : spec.objects) {
    const int body = mj_name2id(model_.get(), mjOBJ_BODY, scenes::body_name(o.id).c_str());
    for (int g = 0; g < model_->ngeom; ++g) {
      if (model_->geom_bodyid[g] == body) geom_object_[g] = o.id;
    }
  }
  for (const scenes::Occluder& o : spec.occluders) {
    geom_object_[mj_name2id(model_.get(), mjOBJ_GEOM, scenes::occluder_name(o.id).c_str())] = o.id;
  }
}

SimWorld::~SimWorld() = default;

void SimWorld::settle(double seconds) {
  // A scene that does not come to rest (MuJoCo's solver diverges on it) is a property of its
  // seed, not a fault of the program: it is reported as "scene.settle", which callers that draw
  // scenes (the benchmark) replace by the next seed.
  try {
    MujocoScope scope("settling scene '" + spec_.name + "'");
    const int steps = static_cast<int>(seconds / model_->opt.timestep);
    for (int i = 0; i < steps; ++i) mj_step(model_.get(), data_.get());
    // Then on until the objects rest (a long or round one may still tip or roll), at most
    // kExtraSettle more.
    const int chunk = std::max(1, static_cast<int>(0.1 / model_->opt.timestep));
    for (double extra = 0.0; seconds > 0.0 && extra < kExtraSettle && moving(); extra += 0.1) {
      for (int i = 0; i < chunk; ++i) mj_step(model_.get(), data_.get());
    }
    mj_forward(model_.get(), data_.get());
  } catch (const MujocoError& e) {
    throw core::InputError(kSettleWhere, e.what());
  }
  for (int i = 0; i < model_->nq; ++i) {
    if (!std::isfinite(data_->qpos[i])) {
      throw core::InputError(kSettleWhere,
                             "scene '" + spec_.name + "' did not settle: its state is not finite");
    }
  }
}

bool SimWorld::moving() const {
  // Free joints: 3 linear then 3 angular velocities.
  for (int j = 0; j < model_->njnt; ++j) {
    if (model_->jnt_type[j] != mjJNT_FREE) continue;
    const Eigen::Map<const Eigen::Matrix<double, 6, 1>> v(data_->qvel + model_->jnt_dofadr[j]);
    if (v.head<3>().norm() > kRestSpeed || v.tail<3>().norm() > kRestTurn) return true;
  }
  return false;
}

void SimWorld::step(int steps) {
  MujocoScope scope("stepping scene '" + spec_.name + "'");
  for (int i = 0; i < steps; ++i) mj_step(model_.get(), data_.get());
}

void SimWorld::place_occluder(int id, const Eigen::Isometry3d& T_world_occluder,
                              const Eigen::Vector3d& size) {
  const int geom = mj_name2id(model_.get(), mjOBJ_GEOM, scenes::occluder_name(id).c_str());
  Eigen::Map<Eigen::Vector3d>(model_->geom_size + 3 * geom) = size / 2.0;
  model_->geom_rbound[geom] = size.norm() / 2.0;
  Eigen::Map<Eigen::Vector3d>(model_->geom_pos + 3 * geom) = T_world_occluder.translation();
  const Eigen::Quaterniond q(T_world_occluder.linear());
  model_->geom_quat[4 * geom] = q.w();
  model_->geom_quat[4 * geom + 1] = q.x();
  model_->geom_quat[4 * geom + 2] = q.y();
  model_->geom_quat[4 * geom + 3] = q.z();
  mj_forward(model_.get(), data_.get());
  // The spec says where the board stands now, so a copy of the scene can be rebuilt with it.
  for (scenes::Occluder& o : spec_.occluders) {
    if (o.id != id) continue;
    o.T_world_occluder = T_world_occluder;
    o.size = size;
  }
}

Eigen::Isometry3d SimWorld::T_world_object(int id) const {
  const int body = mj_name2id(model_.get(), mjOBJ_BODY, scenes::body_name(id).c_str());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() =
      Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(data_->xmat + 9 * body);
  T.translation() = Eigen::Map<const Eigen::Vector3d>(data_->xpos + 3 * body);
  return T;
}

LabeledView SimWorld::render(bool with_rgb, bool show_occluders, bool from_projector) {
  return render_camera(from_projector ? scenes::kProjectorName : scenes::kCameraName,
                       spec_.camera.width, spec_.camera.height, with_rgb, show_occluders);
}

LabeledView SimWorld::render_camera(const std::string& camera, int width, int height, bool with_rgb,
                                    bool show_occluders, bool with_labels) {
  std::unique_ptr<Renderer>& renderer = renderers_[{width, height}];
  if (!renderer) renderer = std::make_unique<Renderer>(model_.get(), width, height);
  renderer->set_group_visible(scenes::kOccluderGroup, show_occluders);
  const int id = mj_name2id(model_.get(), mjOBJ_CAMERA, camera.c_str());
  RenderedView view = renderer->render(model_.get(), data_.get(), id, with_rgb, with_labels);
  LabeledView labeled;
  labeled.camera = view.camera;
  labeled.T_world_cam = view.T_world_cam;
  labeled.rgb = std::move(view.rgb);
  labeled.depth = std::move(view.depth);
  labeled.object_id.resize(view.geom.size());
  for (std::size_t i = 0; i < view.geom.size(); ++i) {
    labeled.object_id[i] = view.geom[i] < 0 ? 0 : geom_object_[view.geom[i]];
  }
  return labeled;
}

}  // namespace posetriage::sim
