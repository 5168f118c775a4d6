#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry/mesh.hpp"
#include "robot/interfaces.hpp"
#include "scenes/collision_parts.hpp"
#include "scenes/object_spec.hpp"

namespace posetriage::robot {

/// A parallel-jaw grasp in the object's frame: the TCP pose (z along the approach, y the
/// closing direction) and the width it closes across.
struct Grasp {
  Eigen::Isometry3d T_object_tcp = Eigen::Isometry3d::Identity();
  double width = 0.0;    ///< m across the jaws
  double quality = 0.0;  ///< higher is better (antipodal: minus gravity's lever arm, m)
  /// m the TCP may retreat along the approach (to clear the table) with the pads still
  /// kMinPadOverlap over both contact faces.
  double backoff = 0.0;
  /// Fraction of the physics trials (true pose and offset poses) it held the object in; 0 for a
  /// grasp not validated, kAnnotatedRobustness for a grasp file's. The planner puts robust
  /// grasps first.
  double robustness = 0.0;
};

/// The robustness an annotated grasp (a grasp file's) ranks with: ahead of every validated one.
inline constexpr double kAnnotatedRobustness = 2.0;

/// m of the pads' length that must stay over a contact face.
inline constexpr double kMinPadOverlap = 0.01;

/// Grasps of a catalog object from every side (an estimate may show it any way up; the table is
/// checked when a grasp is planned in the world). Primitives: analytic, across the narrow width
/// of a box from each face whose other sides fit, around a can from its top and its bottom,
/// `depth` past the face the approach meets; an opened can also by its rim (a jaw inside, one
/// outside, pinching the wall), which fits however wide the can is. Meshes: antipodal_grasps
/// of the collision mesh (the surface the simulation's contacts see), computed once per file
/// and `max_width` and then served from memory. Empty if none fits `max_width` (e.g. the
/// master chef can's 10.2 cm in a 0.08 m hand). An object with annotated grasps (a grasp file)
/// gets those alone, or ahead of the others (ObjectSpec::grasps_replace). Throws
/// core::InputError naming the object if its collision mesh cannot be read, or naming the grasp
/// file if one of its grasps is wider than `max_width`.
std::vector<Grasp> object_grasps(const scenes::ObjectSpec& object, double max_width = 0.07,
                                 double depth = 0.03);

/// Makes `grasps` the set object_grasps serves for `object` and this `max_width` from now on
/// in this process (a validated set, or a grasp file's), in place of the sampled one.
void use_grasps(const scenes::ObjectSpec& object, double max_width, std::vector<Grasp> grasps);

/// The parallel-jaw hand as the grasp sampler sees it, in the TCP frame (z along the approach,
/// y the closing direction). The defaults are the simulated hand of robot/mujoco/panda_mjcf.cpp.
struct HandGeometry {
  double max_opening = 0.08;       ///< m between the pads' inner faces, fully open
  double pad_half_width = 0.01;    ///< m, pad half extent along x
  double pad_thickness = 0.012;    ///< m, along y
  double pad_length = 0.05;        ///< m, along z, from the palm face to the fingertips
  double pad_tip = 0.01;           ///< m the fingertips reach past the TCP
  double palm_half_width = 0.025;  ///< m, along x
  double palm_half_length = 0.1;   ///< m, along y
  double palm_depth = 0.0634;      ///< m from the palm face back to the flange
  double wrist_radius = 0.045;     ///< m, the last link's capsule behind the palm...
  double wrist_offset = 0.0584;    ///< m, ...whose end cap reaches this far behind the TCP
};

/// How antipodal grasps of a mesh are sampled.
struct AntipodalConfig {
  double max_width = 0.07;            ///< m, widest grasp (the hand opens 0.08)
  double cone = 15.0 * M_PI / 180.0;  ///< rad, contact normals within this of the closing line
  double axis_merge = 10.0 * M_PI / 180.0;  ///< rad, closing directions closer than this are one
  std::size_t samples = 4000;               ///< surface samples
  std::size_t pairs = 200;      ///< antipodal contact pairs drawn for closing directions
  int approaches = 24;          ///< approach directions around each closing direction
  double lateral_step = 0.004;  ///< m between closing lines beside the centre of mass...
  int lateral_steps = 8;        ///< ...on either side
  double clearance = 0.004;     ///< m kept between the open hand and the surface
  HandGeometry hand;
};

/// A surface the jaws can touch (object frame): area-uniform samples with outward normals, then
/// points where the surface attains its extremes (vertices), and the centre of mass.
struct ContactSurface {
  std::vector<Eigen::Vector3d> points;   ///< samples first, then the extreme points
  std::vector<Eigen::Vector3d> normals;  ///< of the samples only
  Eigen::Vector3d centre_of_mass = Eigen::Vector3d::Zero();
};

/// A closed mesh's surface, with the centre of mass of the solid it bounds.
ContactSurface contact_surface(const core::geometry::TriangleMesh& mesh, std::size_t samples);

/// The outer surface of the union of an object's convex collision parts (what the simulation's
/// contacts see): samples on every part's faces except those inside another part, the parts'
/// vertices likewise, and the union's centre of mass.
ContactSurface contact_surface(const scenes::CollisionGeometry& geometry, std::size_t samples);

/// The open hand's corners in the TCP frame: pads and palm.
std::vector<Eigen::Vector3d> hand_corners(const HandGeometry& hand);

/// Antipodal grasps of a mesh. Closing directions come from sampled contact pairs whose normals
/// lie within the friction cone of the line joining them; for each, approaches perpendicular to
/// it all round, the closing line through the centre of mass (the solid's, uniform density) or
/// as near it as works, the TCP as deep as the palm and the wrist allow, centred between the
/// surfaces the pads meet, and how far it may retreat (Grasp::backoff). A grasp is kept only if
/// both pads meet a flat patch facing them within the cone, at most max_width apart, and the
/// open hand swept along the approach does not touch the surface. Quality: minus gravity's lever
/// arm about the closing line with the mesh's z up, m. Deterministic; best first.
std::vector<Grasp> antipodal_grasps(const core::geometry::TriangleMesh& mesh,
                                    const AntipodalConfig& config = {});
/// The same on a contact surface.
std::vector<Grasp> antipodal_grasps(const ContactSurface& surface,
                                    const AntipodalConfig& config = {});

/// Why a grasp failed, or success.
/// Codes are stored in datasets: do not renumber.
enum class GraspOutcome {
  success = 0,
  no_grasp = 1,  ///< no grasp of the object fits the gripper (e.g. too wide)
  unreachable = 2,
  collision_on_approach = 3,
  empty_gripper = 4,
  dropped = 5,
  no_approach = 6,  ///< under the estimated pose, no grasp approaches from above
};
std::string to_string(GraspOutcome outcome);

struct GraspResult {
  GraspOutcome outcome = GraspOutcome::no_grasp;
  std::string message;
  Grasp grasp;         ///< the grasp chosen (object frame)
  double lift = 0.0;   ///< m the object rose
  double width = 0.0;  ///< m between the fingers at the end
  int recentred = 0;   ///< approaches repeated after a jaw touched the object
};

struct GraspConfig {
  double pre_grasp = 0.10;       ///< m back along the approach
  double lift = 0.10;            ///< m up after closing
  double hold = 1.0;             ///< s held in the air
  double force = 40.0;           ///< N grip force
  double min_lift = 0.05;        ///< m the object must rise for success
  double min_verticality = 0.7;  ///< cos of the largest tilt of the approach from straight down
  double min_width = 0.002;      ///< m, jaws closer than this hold nothing
  double max_opening = 0.08;     ///< m, the hand's jaws fully open; the widest grasp is 1 cm less
  double table_z = 0.0;          ///< m, world z of the surface the objects stand on
  /// m kept between the open hand and that surface (1 cm left a flat object's top-down grasp
  /// too shallow: the pads met the rounded upper edge of a 2.9 cm clamp and it slid out)
  double table_clearance = 0.004;
  /// A jaw that touches the object on the approach (the robot says where): back out and move the
  /// grasp this far towards that jaw along the closing direction, at most this many times.
  int recentre_attempts = 2;
  double recentre_step = 0.008;  ///< m
  /// m, after the hold the hand moves this far across the jaws and back, then along them and
  /// back (0: no shake)
  double shake = 0.0;
  MotionLimits limits;
};

/// A grasp mapped into the world, ready to execute.
struct GraspCandidate {
  Grasp grasp;                    ///< in the object frame, after any backoff
  Eigen::Isometry3d T_world_tcp;  ///< where the TCP closes
  Eigen::Isometry3d T_world_pre;  ///< pre_grasp back along the approach
  double score = 0.0;             ///< higher first
};

/// The grasps of `object` under its estimated pose T_world_object that approach from above
/// (min_verticality) and whose open hand stays table_clearance above the table, backed off
/// along the approach where that is needed and allowed; best first: most nearly top-down, the
/// hand's x pointing away from the arm's base, then quality; a validated grasp (robustness)
/// before every grasp less robust. A grasp and its twin turned half
/// about the approach are both offered (the jaws are the same; the wrist turn is not).
/// `outcome` is no_grasp if no grasp fits the hand, no_approach if none is left, else success.
struct GraspPlan {
  std::vector<GraspCandidate> candidates;
  GraspOutcome outcome = GraspOutcome::success;
  std::string message;
};
GraspPlan plan_grasps(const scenes::ObjectSpec& object, const Eigen::Isometry3d& T_world_object,
                      const Eigen::Vector3d& base, const GraspConfig& config = {});
/// The same over a given set of grasps of `object` (object frame) instead of object_grasps.
GraspPlan plan_grasps(const scenes::ObjectSpec& object, const std::vector<Grasp>& grasps,
                      const Eigen::Isometry3d& T_world_object, const Eigen::Vector3d& base,
                      const GraspConfig& config = {});

/// Picks object `object_id` with the grasp chosen for its *estimated* pose T_world_object (the
/// first candidate of plan_grasps whose pre-grasp the arm reaches): open, pre-grasp, approach
/// (re-centred towards a jaw that touches the object on the way in, recentre_attempts times),
/// close, lift, hold; success = the object rose at least min_lift and
/// is still between the fingers (VGN's protocol with a hold). Uses the robot's Truth where it has
/// one (simulation); otherwise the hand's rise and the jaws' contact and width.
GraspResult execute_grasp(Robot& robot, const scenes::ObjectSpec& object, int object_id,
                          const Eigen::Isometry3d& T_world_object, const GraspConfig& config = {});
/// One candidate of a plan, executed as execute_grasp does (the gripper already open); nothing
/// if its pre-grasp is unreachable or refused (the arm has not moved).
std::optional<GraspResult> try_grasp(Robot& robot, int object_id, const GraspCandidate& candidate,
                                     const Eigen::Isometry3d& T_world_object,
                                     const GraspConfig& config = {});
/// A pick planned and not executed: the plan execute_grasp would follow, and the first candidate
/// whose pre-grasp the arm itself reaches on a straight line from where it stands, checked with
/// plan-only motions (nothing moves). `chosen` is empty if no candidate is reachable; `refusal`
/// is then why the first one was not ("" if the plan has no candidate).
struct PickPlan {
  GraspPlan plan;
  std::optional<std::size_t> chosen;
  std::string refusal;
};
PickPlan plan_pick(Robot& robot, const scenes::ObjectSpec& object,
                   const Eigen::Isometry3d& T_world_object, const GraspConfig& config = {});

}  // namespace posetriage::robot
