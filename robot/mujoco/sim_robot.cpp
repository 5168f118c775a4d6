#include "robot/mujoco/sim_robot.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/error.hpp"
#include "robot/mujoco/mujoco_kinematics.hpp"

namespace posetriage::robot::mujoco {

scenes::SceneSpec settled_scene(const sim::Sample& sample) {
  scenes::SceneSpec spec = sample.spec;
  spec.occluders.clear();
  for (std::size_t k = 0; k < spec.objects.size(); ++k) {
    spec.objects[k].T_world_object = sample.T_world_cam * sample.T_cam_objects[k];
  }
  return spec;
}

SimRobot::SimRobot(scenes::SceneSpec spec, const SimRobotConfig& config, double settle)
    : config_(config) {
  const ExternalArm& ext = config_.external;
  const bool external = !ext.mjcf.empty();
  if (external) {
    // The arm's document and the files of its folder (meshes), under their plain names (MuJoCo's
    // virtual file system looks files up without their folders).
    namespace fs = std::filesystem;
    const fs::path file(ext.mjcf);
    if (!fs::is_regular_file(file))
      throw core::InputError("robot.arm.mjcf", "no such file: " + ext.mjcf);
    std::size_t count = 0;
    for (const auto& entry :
         fs::recursive_directory_iterator(file.parent_path().empty() ? "." : file.parent_path())) {
      if (!entry.is_regular_file()) continue;
      if (++count > 500)
        throw core::InputError("robot.arm.mjcf", "its folder holds more than 500 files");
      spec.extra_files.emplace(entry.path().filename().string(), entry.path().string());
    }
    spec.extra_top += "  <include file=\"" + file.filename().string() + "\"/>\n";
  } else {
    const PandaMjcf arm = panda_mjcf(config_.mount, kinematics::PandaKinematics{});
    spec.extra_bodies += arm.bodies;
    spec.extra_actuators += arm.actuators;
  }
  world_ = std::make_unique<sim::SimWorld>(spec);
  const mjModel* m = world_->model();
  const auto id = [&](mjtObj type, const std::string& name, const char* key) {
    const int i = mj_name2id(m, type, name.c_str());
    if (i < 0)
      throw core::InputError(std::string("robot.arm.") + key, "the arm has no '" + name + "'");
    return i;
  };
  std::array<int, 7> joint_ids{};
  for (int i = 0; i < 7; ++i) {
    const int joint = id(mjOBJ_JOINT, ext.joints[static_cast<std::size_t>(i)], "joints");
    joint_ids[static_cast<std::size_t>(i)] = joint;
    qpos_[i] = m->jnt_qposadr[joint];
    dof_[i] = m->jnt_dofadr[joint];
    servo_[i] = id(mjOBJ_ACTUATOR, ext.servos[static_cast<std::size_t>(i)], "servos");
  }
  for (int f = 0; f < 2; ++f) {
    finger_qpos_[f] =
        m->jnt_qposadr[id(mjOBJ_JOINT, ext.fingers[static_cast<std::size_t>(f)], "fingers")];
    finger_motor_[f] =
        id(mjOBJ_ACTUATOR, ext.finger_motors[static_cast<std::size_t>(f)], "finger_motors");
    pad_geom_[f] = id(mjOBJ_GEOM, ext.pads[static_cast<std::size_t>(f)], "pads");
  }
  touch_age_.assign(static_cast<std::size_t>(m->nbody) + 1, kTouchSteps);
  const int base = id(mjOBJ_BODY, ext.base_body, "base_body");
  id(mjOBJ_CAMERA, ext.wrist_camera, "wrist_camera");
  wrist_camera_ = ext.wrist_camera;
  max_opening_ = external ? ext.max_opening : config_.mount.max_opening;
  if (external) {
    auto k = std::make_unique<MujocoKinematics>(
        m, joint_ids, id(mjOBJ_SITE, ext.tcp_site, "tcp_site"), base, ext.max_speed);
    T_world_base_ = k->T_world_base();
    kinematics_ = std::move(k);
  } else {
    T_world_base_ = config_.mount.T_world_base;
    kinematics_ = std::make_unique<kinematics::PandaKinematics>();
  }
  // The arm's geoms: those of the base body and of every body below it.
  arm_geom_.assign(static_cast<std::size_t>(m->ngeom), false);
  for (int g = 0; g < m->ngeom; ++g) {
    for (int b = m->geom_bodyid[g]; b > 0; b = m->body_parentid[b]) {
      if (b == base) {
        arm_geom_[static_cast<std::size_t>(g)] = true;
        break;
      }
    }
  }
  // Start in the ready pose, open, and let the objects settle.
  set_point_ = ext.ready;
  mjData* d = world_->data();
  for (int i = 0; i < 7; ++i) d->qpos[qpos_[i]] = set_point_[i];
  for (int f = 0; f < 2; ++f) d->qpos[finger_qpos_[f]] = max_opening_ / 2;
  mj_forward(m, d);
  step(settle);
  // Objects that still tip or roll get up to 2 s more to come to rest (as SimWorld::settle).
  for (double extra = 0.0; settle > 0.0 && extra < sim::SimWorld::kExtraSettle && world_->moving();
       extra += 0.1) {
    step(0.1);
  }
}

kinematics::JointVector SimRobot::joints() const {
  kinematics::JointVector q;
  for (int i = 0; i < 7; ++i) q[i] = world_->data()->qpos[qpos_[i]];
  return q;
}

ArmState SimRobot::state() const {
  ArmState s;
  s.q = joints();
  s.T_world_ee = T_world_base_ * kinematics_->forward(s.q);
  s.T_world_base = T_world_base_;
  return s;
}

void SimRobot::step(double seconds) {
  const mjModel* m = world_->model();
  mjData* d = world_->data();
  const int steps = std::max(1, static_cast<int>(std::lround(seconds / m->opt.timestep)));
  for (int s = 0; s < steps; ++s) {
    // Servo set-points, finger forces, and gravity compensation of the arm (qfrc_bias of the
    // last step: gravity and Coriolis forces), as the real arm's controller provides.
    for (int i = 0; i < 7; ++i) {
      d->ctrl[servo_[i]] = set_point_[i];
      d->qfrc_applied[dof_[i]] = d->qfrc_bias[dof_[i]];
    }
    for (int f = 0; f < 2; ++f) d->ctrl[finger_motor_[f]] = finger_force_;
    world_->step(1);
    note_pad_contacts();
  }
}

void SimRobot::hold(double seconds) { step(seconds); }

std::string SimRobot::arm_contact(Eigen::Vector3d* where) const {
  const mjModel* m = world_->model();
  const mjData* d = world_->data();
  for (int c = 0; c < d->ncon; ++c) {
    const int g1 = d->contact[c].geom1, g2 = d->contact[c].geom2;
    const bool arm1 = arm_geom_[static_cast<std::size_t>(g1)],
               arm2 = arm_geom_[static_cast<std::size_t>(g2)];
    if (arm1 == arm2) continue;
    const int arm = arm1 ? g1 : g2, other = arm1 ? g2 : g1;
    const char* arm_name = mj_id2name(m, mjOBJ_BODY, m->geom_bodyid[arm]);
    const char* other_name = mj_id2name(m, mjOBJ_BODY, m->geom_bodyid[other]);
    if (where)
      *where = Eigen::Vector3d(d->contact[c].pos[0], d->contact[c].pos[1], d->contact[c].pos[2]);
    return std::string(arm_name ? arm_name : "arm") + " touches " +
           (other_name ? other_name : "the table");
  }
  return "";
}

bool SimRobot::has_object(int object_id) const {
  for (const scenes::PlacedObject& o : world_->spec().objects) {
    if (o.id == object_id) return true;
  }
  return false;
}

Eigen::Isometry3d SimRobot::T_world_object(int object_id) const {
  if (!has_object(object_id)) {
    throw core::InputError("object id", "no object " + std::to_string(object_id) + " in scene '" +
                                            world_->spec().name + "'");
  }
  return world_->T_world_object(object_id);
}

void SimRobot::note_pad_contacts() {
  const mjModel* m = world_->model();
  const mjData* d = world_->data();
  for (int& age : touch_age_) age = std::min(age + 1, kTouchSteps);
  for (int c = 0; c < d->ncon; ++c) {
    const int g1 = d->contact[c].geom1, g2 = d->contact[c].geom2;
    for (int f = 0; f < 2; ++f) {
      const int other = g1 == pad_geom_[f] ? g2 : g2 == pad_geom_[f] ? g1 : -1;
      if (other < 0) continue;
      touch_age_[static_cast<std::size_t>(m->geom_bodyid[other])] = 0;
      touch_age_.back() = 0;
    }
  }
}

bool SimRobot::fingers_touch(int object_id) const {
  // A touch in the last kTouchSteps steps: a held object's contacts flicker. A can held by 20 N per
  // pad lost every pad contact for one 2 ms step in 18, and a grasp read at such a step was an
  // empty gripper.
  if (object_id < 0) return touch_age_.back() < kTouchSteps;
  const int body = mj_name2id(world_->model(), mjOBJ_BODY, scenes::body_name(object_id).c_str());
  return body >= 0 && touch_age_[static_cast<std::size_t>(body)] < kTouchSteps;
}

MotionResult SimRobot::move_to(const Eigen::Isometry3d& T_world_ee, const MotionLimits& limits) {
  MotionResult result;
  result.T_world_ee = state().T_world_ee;
  // Refused outright, with no motion: non-finite values, too fast, outside the workspace.
  result.message = safety_violation(T_world_ee, limits, config_.safety);
  if (!result.message.empty()) return result;
  // Plan first: IK along the straight line, each waypoint seeded by the previous one; nothing
  // moves unless the whole line is reachable.
  const Eigen::Isometry3d T_base_world = T_world_base_.inverse();
  const Eigen::Isometry3d start = state().T_world_ee;
  const double distance = (T_world_ee.translation() - start.translation()).norm();
  const double angle = Eigen::AngleAxisd(T_world_ee.linear() * start.linear().transpose()).angle();
  // The line's duration from the Cartesian limits, stretched if a joint would exceed its speed
  // limit (near singularities a slow TCP can need fast joints).
  double duration =
      std::max({distance / limits.max_linear_speed, angle / limits.max_angular_speed, 0.05});
  const Eigen::Quaterniond q0(start.linear()), q1(T_world_ee.linear());
  std::vector<kinematics::JointVector> plan;
  for (int attempt = 0; attempt < 4; ++attempt) {
    const int waypoints = static_cast<int>(std::ceil(duration / config_.control_period));
    plan.clear();
    kinematics::JointVector seed = set_point_;
    kinematics::IkConfig ik = config_.ik;
    double worst = 0.0;  // largest joint speed over its limit
    const kinematics::JointVector max_speed = kinematics_->max_speed();
    for (int w = 1; w <= waypoints; ++w) {
      const double t = static_cast<double>(w) / waypoints;
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = q0.slerp(t, q1).toRotationMatrix();
      T.translation() = (1.0 - t) * start.translation() + t * T_world_ee.translation();
      ik.restarts = w == waypoints ? config_.ik.restarts : 0;
      const kinematics::IkResult r = kinematics::solve_ik(*kinematics_, T_base_world * T, seed, ik);
      // A continuous line: no waypoint may jump far in joint space from the previous one.
      if (r.status != kinematics::IkStatus::reached || (r.q - seed).cwiseAbs().maxCoeff() > 0.5) {
        result.status = MotionStatus::unreachable;
        result.message = "no joint path along the straight line (waypoint " + std::to_string(w) +
                         " of " + std::to_string(waypoints) + ", " +
                         std::to_string(1000.0 * r.position_error) + " mm off)";
        return result;
      }
      for (int i = 0; i < 7; ++i) {
        worst =
            std::max(worst, std::abs(r.q[i] - seed[i]) / (config_.control_period * max_speed[i]));
      }
      plan.push_back(r.q);
      seed = r.q;
    }
    if (worst <= 1.0) break;
    if (attempt == 3) {
      result.status = MotionStatus::unreachable;
      result.message = "the straight line needs joint speeds beyond the limits";
      return result;
    }
    duration *= 1.1 * worst;
  }
  if (limits.plan_only) {
    result.status = MotionStatus::reached;
    result.duration = static_cast<double>(plan.size()) * config_.control_period;
    return result;
  }
  // Execute: one set-point per control period; a contact of the arm with the world stops it.
  for (const kinematics::JointVector& q : plan) {
    set_point_ = q;
    step(config_.control_period);
    result.duration += config_.control_period;
    if (limits.stop_on_contact) {
      Eigen::Vector3d where;
      const std::string contact = arm_contact(&where);
      if (!contact.empty()) {
        set_point_ = joints();
        result.status = MotionStatus::collision;
        result.message = contact;
        result.T_world_ee = state().T_world_ee;
        result.contact_tcp = result.T_world_ee.inverse() * where;
        return result;
      }
    }
  }
  step(config_.settle_after_motion);
  result.duration += config_.settle_after_motion;
  result.T_world_ee = state().T_world_ee;
  result.status = MotionStatus::reached;
  return result;
}

GraspState SimRobot::open() {
  finger_force_ = -10.0;
  step(config_.gripper_time);
  return {jaw_width(), fingers_touch(-1)};
}

GraspState SimRobot::close(double force) {
  finger_force_ = std::clamp(force, 0.0, kPandaMaxGripForce) / 2.0;
  step(config_.gripper_time);
  return {jaw_width(), fingers_touch(-1)};
}

double SimRobot::jaw_width() const {
  // What the hand's encoder reads: the joint stops are soft in MuJoCo, the reading is not.
  const mjData* d = world_->data();
  return std::clamp(d->qpos[finger_qpos_[0]] + d->qpos[finger_qpos_[1]], 0.0, max_opening_);
}

Frame SimRobot::capture_wrist(int width, int height) {
  const sim::LabeledView view = world_->render_camera(wrist_camera_, width, height, true);
  Frame f;
  f.depth = view.depth;
  f.rgb = view.rgb;
  f.segmentation = view.object_id;
  f.K = view.camera;
  f.T_world_cam = view.T_world_cam;
  f.stamp = world_->data()->time;
  const std::uint64_t capture = wrist_captures_++;
  if (!reflective_.empty()) {
    const Eigen::Isometry3d T_cam_object =
        view.T_world_cam.inverse() * T_world_object(reflective_id_);
    reflective_.apply(f.depth, view.depth, view.object_id, reflective_id_, view.camera,
                      T_cam_object, capture);
  }
  return f;
}

void SimRobot::set_reflective(int object_id, sim::ReflectiveSurface surface) {
  if (!surface.empty()) T_world_object(object_id);  // throws InputError for an unknown id
  reflective_ = std::move(surface);
  reflective_id_ = object_id;
}

}  // namespace posetriage::robot::mujoco
