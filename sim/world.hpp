#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/geometry/camera.hpp"
#include "scenes/scene_spec.hpp"
#include "sim/mujoco_model.hpp"
#include "sim/renderer.hpp"

namespace posetriage::sim {

/// Where a scene that did not settle is reported (core::InputError::where()).
inline constexpr const char* kSettleWhere = "scene.settle";

/// A rendered view labelled with object ids (0 = background, scenes::PlacedObject::id, or the
/// occluders' ids) instead of geom ids.
struct LabeledView {
  core::geometry::PinholeCamera camera;
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
  std::vector<std::uint8_t> rgb;
  core::geometry::DepthImage depth;
  std::vector<std::int32_t> object_id;

  /// Number of pixels showing object `id`.
  std::size_t pixels_of(int id) const;
};

/// One simulated scene: the compiled model, its state, and a renderer for its cameras. The
/// model is shared read-only; the state belongs to this world (one world per thread).
class SimWorld {
 public:
  explicit SimWorld(const scenes::SceneSpec& spec);
  ~SimWorld();

  /// Steps physics for `seconds` so that objects come to rest on the table, and on in steps of
  /// 0.1 s while an object still moves faster than kRestSpeed / kRestTurn (a long object tipping,
  /// a round one rolling), at most kExtraSettle more. Throws
  /// core::InputError(kSettleWhere, ...) if MuJoCo warns (the solver diverged) or the state is
  /// not finite afterwards: the scene's seed gives a scene that cannot be simulated.
  void settle(double seconds);
  /// True while a free body moves faster than kRestSpeed or turns faster than kRestTurn.
  bool moving() const;
  static constexpr double kRestSpeed = 0.005;  ///< m/s
  static constexpr double kRestTurn = 0.05;    ///< rad/s
  static constexpr double kExtraSettle = 2.0;  ///< s
  /// Steps physics `steps` times with the current controls (actuated scenes: the robot).
  void step(int steps);

  /// Moves and resizes occluder `id` (edge lengths `size`, m) and records it in spec(); it is
  /// static, so no physics step is needed.
  void place_occluder(int id, const Eigen::Isometry3d& T_world_occluder,
                      const Eigen::Vector3d& size);

  /// Current pose of object `id`'s frame.
  Eigen::Isometry3d T_world_object(int id) const;

  /// Renders the depth camera (or the projector) with labels; occluders can be hidden.
  LabeledView render(bool with_rgb, bool show_occluders = true, bool from_projector = false);

  /// Renders the named model camera at a resolution of its own (the IR cameras); without
  /// `with_labels` the segmentation pass is skipped and object_id stays empty.
  LabeledView render_camera(const std::string& camera, int width, int height, bool with_rgb,
                            bool show_occluders = true, bool with_labels = true);

  const scenes::SceneSpec& spec() const { return spec_; }
  const mjModel_* model() const { return model_.get(); }
  /// The state, for layers that drive actuators (the robot); one world per thread.
  mjData_* data() { return data_.get(); }
  const mjData_* data() const { return data_.get(); }

 private:
  scenes::SceneSpec spec_;
  ModelPtr model_;
  DataPtr data_;
  std::map<std::pair<int, int>, std::unique_ptr<Renderer>> renderers_;  // one per resolution
  std::vector<int> geom_object_;  // object id of every geom, 0 if none
};

}  // namespace posetriage::sim
