#include "robot/grasp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <optional>

#include "core/error.hpp"

namespace posetriage::robot {

std::string to_string(GraspOutcome outcome) {
  switch (outcome) {
    case GraspOutcome::success:
      return "success";
    case GraspOutcome::no_grasp:
      return "no grasp fits";
    case GraspOutcome::unreachable:
      return "unreachable";
    case GraspOutcome::collision_on_approach:
      return "collision on approach";
    case GraspOutcome::empty_gripper:
      return "empty gripper";
    case GraspOutcome::dropped:
      return "dropped";
    case GraspOutcome::no_approach:
      return "no approach from above";
  }
  return "unknown";
}

namespace {

// TCP frame with z along `approach` and y along `closing` (object frame), placed so that the
// fingers reach `depth` past the surface the approach meets, `half_extent` from the centre.
Grasp make_grasp(const Eigen::Vector3d& approach, const Eigen::Vector3d& closing,
                 double half_extent, double depth, double width) {
  Grasp g;
  const Eigen::Vector3d z = approach.normalized(), y = closing.normalized();
  g.T_object_tcp.linear().col(0) = y.cross(z);
  g.T_object_tcp.linear().col(1) = y;
  g.T_object_tcp.linear().col(2) = z;
  g.T_object_tcp.translation() = -z * std::max(0.0, half_extent - depth);
  g.width = width;
  // The contact faces start at the surface the approach meets, `depth` before the TCP.
  g.backoff = std::max(0.0, std::min(depth, half_extent) + HandGeometry{}.pad_tip - kMinPadOverlap);
  return g;
}

// Antipodal grasps of a mesh object on the surface the simulation collides (the outer surface
// of its convex collision parts; the visual scan can lie a centimetre off it), computed once per
// mesh file and width and process: dataset generation asks for them at every sample.
std::mutex grasp_cache_mutex;
std::map<std::pair<std::string, double>, std::vector<Grasp>> grasp_cache;

std::pair<std::string, double> grasp_key(const scenes::ObjectSpec& object, double max_width) {
  if (object.shape != scenes::ShapeKind::mesh) return {"builtin:" + object.name, max_width};
  return {object.collision_mesh.empty() ? object.visual_mesh : object.collision_mesh, max_width};
}

std::vector<Grasp> mesh_grasps(const scenes::ObjectSpec& object, double max_width) {
  auto& mutex = grasp_cache_mutex;
  auto& cache = grasp_cache;
  const std::lock_guard<std::mutex> lock(mutex);
  const auto key = grasp_key(object, max_width);
  const auto found = cache.find(key);
  if (found != cache.end()) return found->second;
  const scenes::CollisionGeometry& geometry = scenes::collision_geometry(object);
  AntipodalConfig config;
  config.max_width = max_width;
  config.hand.max_opening = max_width + 0.01;
  return cache.emplace(key, antipodal_grasps(contact_surface(geometry, config.samples), config))
      .first->second;
}

}  // namespace

void use_grasps(const scenes::ObjectSpec& object, double max_width, std::vector<Grasp> grasps) {
  const std::lock_guard<std::mutex> lock(grasp_cache_mutex);
  grasp_cache[grasp_key(object, max_width)] = std::move(grasps);
}

// The annotated grasps of a grasp file; one wider than the hand is an error naming the file.
std::vector<Grasp> annotated_grasps(const scenes::ObjectSpec& object, double max_width) {
  std::vector<Grasp> grasps;
  for (std::size_t k = 0; k < object.grasps.size(); ++k) {
    const scenes::AnnotatedGrasp& a = object.grasps[k];
    if (a.width > max_width + 1e-9) {
      throw core::InputError(object.grasp_file, "grasps[" + std::to_string(k) +
                                                    "].width: " + std::to_string(a.width) +
                                                    " m is beyond the hand's widest grasp of " +
                                                    std::to_string(max_width) + " m");
    }
    Grasp g;
    g.T_object_tcp = a.T_object_tcp;
    g.width = a.width;
    g.robustness = kAnnotatedRobustness;  // ahead of every sampled or validated grasp
    grasps.push_back(g);
  }
  return grasps;
}

std::vector<Grasp> object_grasps(const scenes::ObjectSpec& object, double max_width, double depth) {
  if (!object.grasps.empty()) {
    // A grasp file: its grasps alone, or ahead of the others.
    std::vector<Grasp> grasps = annotated_grasps(object, max_width);
    if (object.grasps_replace) return grasps;
    scenes::ObjectSpec plain = object;
    plain.grasps.clear();
    for (const Grasp& g : object_grasps(plain, max_width, depth)) grasps.push_back(g);
    return grasps;
  }
  if (object.shape != scenes::ShapeKind::mesh) {
    // A set installed with use_grasps replaces the analytic one.
    const std::lock_guard<std::mutex> lock(grasp_cache_mutex);
    const auto found = grasp_cache.find(grasp_key(object, max_width));
    if (found != grasp_cache.end()) return found->second;
  }
  std::vector<Grasp> grasps;
  const Eigen::Vector3d size = object.size;
  if (object.shape == scenes::ShapeKind::box) {
    for (int a = 0; a < 3; ++a) {
      for (const double sign : {1.0, -1.0}) {
        // Approach along axis a (towards -sign), close across the narrower of the other two.
        const int b = (a + 1) % 3, c = (a + 2) % 3;
        for (const int across : {b, c}) {
          if (size[across] > max_width) continue;
          grasps.push_back(make_grasp(-sign * Eigen::Vector3d::Unit(a),
                                      Eigen::Vector3d::Unit(across), size[a] / 2.0,
                                      std::min(depth, size[a] / 2.0), size[across]));
        }
      }
    }
  } else if (object.shape == scenes::ShapeKind::cylinder ||
             object.shape == scenes::ShapeKind::open_cylinder) {
    if (size.x() <= max_width) {
      // From the top (and, for closed cans, the bottom), closing across the diameter at 12 turns.
      for (const double sign : {1.0, -1.0}) {
        if (sign < 0 && object.shape == scenes::ShapeKind::open_cylinder) continue;
        for (int k = 0; k < 12; ++k) {
          const double yaw = k * M_PI / 12;
          grasps.push_back(make_grasp(-sign * Eigen::Vector3d::UnitZ(),
                                      Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0),
                                      size.z() / 2.0, std::min(depth, size.z() / 2.0), size.x()));
        }
      }
    }
  }
  if (object.shape == scenes::ShapeKind::open_cylinder) {
    // Rim grasps: from the top, one jaw inside and one outside, pinching a wall box of the
    // contact geometry at its centre (a can too wide for the hand is still taken by its rim).
    // Gravity's lever arm about the jaws is the rim's radius: body grasps come first.
    const scenes::OpenCanCollision walls = scenes::open_can_collision(object);
    const double rim_depth = std::min(depth, object.size.z() - 2.0 * object.wall - 0.02);
    // The open inner jaw must fit inside: its pad's far corners within the inner wall.
    const HandGeometry hand;
    const double inner = object.size.x() / 2.0 - object.wall, rim = inner + object.wall / 2.0;
    const double far = rim - (max_width + 0.01) / 2.0 - hand.pad_thickness;
    const bool fits =
        std::hypot(far, hand.pad_half_width) < inner - 0.004 &&
        std::hypot(rim - (max_width + 0.01) / 2.0, hand.pad_half_width) < inner - 0.004;
    for (std::size_t k = 0; fits && k < walls.centres.size(); ++k) {
      const Eigen::Vector3d& c = walls.centres[k];
      const Eigen::Vector3d radial(c.x(), c.y(), 0.0);
      Grasp g = make_grasp(-Eigen::Vector3d::UnitZ(), radial, object.size.z() / 2.0, rim_depth,
                           object.wall);
      g.T_object_tcp.translation() += radial;
      g.quality = -c.head<2>().norm();
      grasps.push_back(g);
    }
  }
  if (object.shape == scenes::ShapeKind::mesh) return mesh_grasps(object, max_width);
  return grasps;
}

GraspPlan plan_grasps(const scenes::ObjectSpec& object, const Eigen::Isometry3d& T_world_object,
                      const Eigen::Vector3d& base, const GraspConfig& config) {
  return plan_grasps(object, object_grasps(object, config.max_opening - 0.01), T_world_object, base,
                     config);
}

GraspPlan plan_grasps(const scenes::ObjectSpec& object, const std::vector<Grasp>& grasps,
                      const Eigen::Isometry3d& T_world_object, const Eigen::Vector3d& base,
                      const GraspConfig& config) {
  GraspPlan plan;
  if (grasps.empty()) {
    plan.outcome = GraspOutcome::no_grasp;
    plan.message = "no grasp of '" + object.name + "' fits the gripper";
    return plan;
  }
  HandGeometry hand;
  hand.max_opening = config.max_opening;
  const std::vector<Eigen::Vector3d> corners = hand_corners(hand);
  const Eigen::Isometry3d T_object_world = T_world_object.inverse();
  for (const Grasp& g : grasps) {
    for (const double flip : {0.0, M_PI}) {
      GraspCandidate c;
      c.grasp = g;
      c.grasp.T_object_tcp.rotate(Eigen::AngleAxisd(flip, Eigen::Vector3d::UnitZ()));
      c.T_world_tcp = T_world_object * c.grasp.T_object_tcp;
      const Eigen::Vector3d approach = c.T_world_tcp.linear().col(2);
      const double down = -approach.z();
      if (down < config.min_verticality) continue;
      // The open hand stays clear of the table, retreating along the approach if it may.
      double lowest = std::numeric_limits<double>::infinity();
      for (const Eigen::Vector3d& k : corners) lowest = std::min(lowest, (c.T_world_tcp * k).z());
      const double retreat = std::max(0.0, config.table_z + config.table_clearance - lowest) / down;
      if (retreat > g.backoff) continue;
      c.T_world_tcp.translation() -= retreat * approach;
      c.grasp.T_object_tcp = T_object_world * c.T_world_tcp;
      c.grasp.backoff -= retreat;
      c.T_world_pre = c.T_world_tcp;
      c.T_world_pre.translation() -= config.pre_grasp * approach;
      // Prefer vertical approaches and hand x pointing away from the base (the wrist's comfort).
      const Eigen::Vector3d outward = (c.T_world_tcp.translation() - base).normalized();
      c.score = 10.0 * g.robustness + down + 0.3 * c.T_world_tcp.linear().col(0).dot(outward) +
                2.0 * g.quality;
      plan.candidates.push_back(c);
    }
  }
  if (plan.candidates.empty()) {
    plan.outcome = GraspOutcome::no_approach;
    plan.message = "under the estimated pose no grasp of '" + object.name +
                   "' approaches from above clear of the table";
    return plan;
  }
  std::stable_sort(
      plan.candidates.begin(), plan.candidates.end(),
      [](const GraspCandidate& a, const GraspCandidate& b) { return a.score > b.score; });
  return plan;
}

std::optional<GraspResult> try_grasp(Robot& robot, int object_id, const GraspCandidate& c,
                                     const Eigen::Isometry3d& T_world_object,
                                     const GraspConfig& config) {
  GraspResult result;
  Arm& arm = robot.arm();
  Gripper& gripper = robot.gripper();
  const Truth* truth = robot.truth();
  // Success needs the object raised and still held. A simulation knows where the object is; on
  // hardware the lift is the hand's and "held" means the jaws stopped on something.
  const auto object_z = [&] {
    return truth ? truth->T_world_object(object_id).translation().z()
                 : arm.state().T_world_ee.translation().z();
  };
  const auto holding = [&](const GraspState& g) {
    return truth ? truth->fingers_touch(object_id) : g.in_contact && g.width >= config.min_width;
  };
  const double z0 = object_z();
  const MotionLimits free = config.limits;
  result.grasp = c.grasp;
  MotionResult m = arm.move_to(c.T_world_pre, free);
  // Unreachable or refused (outside the workspace): the caller tries the next grasp.
  if (m.status == MotionStatus::unreachable || m.status == MotionStatus::refused) return {};
  if (m.status != MotionStatus::reached) {
    result.outcome = GraspOutcome::collision_on_approach;
    result.message = "moving to the pre-grasp: " + m.message;
    return result;
  }
  m = arm.move_to(c.T_world_tcp, free);
  // A jaw that lands on the object on the way in: the object lies further towards that jaw than
  // the estimate says. Back out to the pre-grasp, move the grasp that way along the closing
  // direction and approach again.
  Eigen::Isometry3d target = c.T_world_tcp;
  const Eigen::Vector3d approach = target.linear().col(2);
  for (int attempt = 0; attempt < config.recentre_attempts && m.status == MotionStatus::collision &&
                        m.contact_tcp && std::abs(m.contact_tcp->y()) > 0.25 * config.max_opening;
       ++attempt) {
    const double side = m.contact_tcp->y() > 0.0 ? 1.0 : -1.0;
    MotionLimits leaving = free;
    leaving.stop_on_contact = false;  // it starts in contact
    Eigen::Isometry3d pre = target;
    pre.translation() -= config.pre_grasp * approach;
    if (arm.move_to(pre, leaving).status != MotionStatus::reached) break;
    target.translation() += side * config.recentre_step * target.linear().col(1);
    pre.translation() += side * config.recentre_step * target.linear().col(1);
    m = arm.move_to(pre, free);
    if (m.status == MotionStatus::reached) m = arm.move_to(target, free);
    ++result.recentred;
  }
  result.grasp.T_object_tcp = T_world_object.inverse() * target;
  if (m.status == MotionStatus::unreachable || m.status == MotionStatus::refused) {
    result.outcome = GraspOutcome::unreachable;
    result.message = m.message;
    return result;
  }
  if (m.status == MotionStatus::collision) {
    result.outcome = GraspOutcome::collision_on_approach;
    result.message = m.message;
    return result;
  }
  const GraspState closed = gripper.close(config.force);
  if (closed.width < config.min_width || !holding(closed)) {
    result.outcome = GraspOutcome::empty_gripper;
    result.width = closed.width;
    result.message = "the jaws closed on nothing";
    return result;
  }
  MotionLimits carrying = config.limits;
  carrying.stop_on_contact = false;
  Eigen::Isometry3d lifted = arm.state().T_world_ee;
  lifted.translation().z() += config.lift;
  const MotionResult lift = arm.move_to(lifted, carrying);
  if (lift.status != MotionStatus::reached) {
    result.outcome = GraspOutcome::unreachable;
    result.message = "lifting: " + lift.message;
    return result;
  }
  arm.hold(config.hold);
  // The shake: sideways across the jaws and back, then along them and back.
  if (config.shake > 0.0) {
    for (int axis = 0; axis < 2; ++axis) {
      for (const double side : {1.0, -1.0, 0.0}) {
        Eigen::Isometry3d shaken = lifted;
        shaken.translation() += side * config.shake * lifted.linear().col(axis == 0 ? 1 : 0);
        arm.move_to(shaken, carrying);
      }
    }
  }
  result.lift = object_z() - z0;
  const GraspState held = gripper.close(config.force);
  result.width = held.width;
  if (result.lift >= config.min_lift && held.width >= config.min_width && holding(held)) {
    result.outcome = GraspOutcome::success;
  } else {
    result.outcome = GraspOutcome::dropped;
    result.message = "the object rose " + std::to_string(100.0 * result.lift) + " cm";
  }
  return result;
}

PickPlan plan_pick(Robot& robot, const scenes::ObjectSpec& object,
                   const Eigen::Isometry3d& T_world_object, const GraspConfig& config) {
  PickPlan pick;
  pick.plan =
      plan_grasps(object, T_world_object, robot.arm().state().T_world_base.translation(), config);
  MotionLimits check = config.limits;
  check.plan_only = true;
  for (std::size_t k = 0; k < pick.plan.candidates.size(); ++k) {
    const MotionResult m = robot.arm().move_to(pick.plan.candidates[k].T_world_pre, check);
    if (m.status == MotionStatus::reached) {
      pick.chosen = k;
      return pick;
    }
    if (pick.refusal.empty()) pick.refusal = to_string(m.status) + ": " + m.message;
  }
  return pick;
}

GraspResult execute_grasp(Robot& robot, const scenes::ObjectSpec& object, int object_id,
                          const Eigen::Isometry3d& T_world_object, const GraspConfig& config) {
  GraspResult result;
  const GraspPlan plan =
      plan_grasps(object, T_world_object, robot.arm().state().T_world_base.translation(), config);
  if (plan.candidates.empty()) {
    result.outcome = plan.outcome;
    result.message = plan.message;
    return result;
  }
  robot.gripper().open();
  for (const GraspCandidate& c : plan.candidates) {
    if (std::optional<GraspResult> tried = try_grasp(robot, object_id, c, T_world_object, config))
      return *tried;
    result.grasp = c.grasp;
  }
  result.outcome = GraspOutcome::unreachable;
  result.message = "no candidate grasp is reachable";
  return result;
}

}  // namespace posetriage::robot
