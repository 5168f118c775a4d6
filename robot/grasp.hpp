#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "core/geometry/mesh.hpp"
#include "robot/interfaces.hpp"
#include "scenes/object_spec.hpp"

namespace posetriage::robot {

class SimRobot;

/// A parallel-jaw grasp in the object's frame: the TCP pose (z along the approach, y the
/// closing direction) and the width it closes across.
struct Grasp {
  Eigen::Isometry3d T_object_tcp = Eigen::Isometry3d::Identity();
  double width = 0.0;  ///< m across the jaws
  double quality = 0.0;  ///< higher is better (antipodal: minus gravity's lever arm, m)
};

/// Grasps of a catalog object. Primitives: analytic, across the narrow width of a box from each
/// face whose other sides fit the gripper, around a can from its top, `depth` past the face the
/// approach meets. Meshes: antipodal_grasps of the collision mesh (the surface the simulation's
/// contacts see), computed once per file and `max_width` and then served from memory. Empty if
/// none fits `max_width` (e.g. the master chef can's 10.2 cm). Throws core::InputError naming
/// the object if its collision mesh cannot be read.
std::vector<Grasp> object_grasps(const scenes::ObjectSpec& object, double max_width = 0.07, double depth = 0.03);

/// The turns about the object's centroid that map its axes onto themselves and lay its surface
/// onto itself within `tolerance` (m, mean distance), identity first. Only meshes are tested (the primitives'
/// grasp sets already cover every face); an estimate is as likely any of these ways up, so
/// execute_grasp takes the grasps under each. Computed once per mesh file.
std::vector<Eigen::Isometry3d> object_symmetries(const scenes::ObjectSpec& object, double tolerance = 0.003);

/// The parallel-jaw hand as the grasp sampler sees it, in the TCP frame (z along the approach,
/// y the closing direction). The defaults are the simulated hand of robot/sim/panda_mjcf.cpp.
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
  double max_width = 0.07;                 ///< m, widest grasp (the hand opens 0.08)
  double cone = 15.0 * M_PI / 180.0;       ///< rad, contact normals within this of the closing line
  double axis_merge = 10.0 * M_PI / 180.0; ///< rad, closing directions closer than this are one
  std::size_t samples = 4000;              ///< surface samples
  std::size_t pairs = 200;                 ///< antipodal contact pairs drawn for closing directions
  int approaches = 24;                     ///< approach directions around each closing direction
  double lateral_step = 0.004;             ///< m between closing lines beside the centre of mass...
  int lateral_steps = 8;                   ///< ...on either side
  double clearance = 0.004;                ///< m kept between the open hand and the surface
  double table_clearance = 0.01;           ///< m kept between the hand and the base plane
  HandGeometry hand;
};

/// Antipodal grasps of a mesh standing on its lowest point along z (as the catalog places
/// objects). Closing directions come from sampled contact pairs whose normals lie within the
/// friction cone of the line joining them; for each, approaches perpendicular to it (none from
/// below the horizontal), the closing line through the centre of mass (the solid's, uniform
/// density) or as near it as works, the TCP as deep as the palm, the wrist and the base plane
/// allow, centred between the surfaces the pads meet. A grasp is kept only if both pads meet
/// a flat patch facing them within the cone, at most max_width apart, and the open hand swept
/// along the approach touches neither the surface nor the base plane. Quality: minus gravity's
/// lever arm about the closing line, m. Deterministic; best first.
std::vector<Grasp> antipodal_grasps(const core::TriangleMesh& mesh,
                                    const AntipodalConfig& config = {});

/// Why a grasp failed, or success.
/// Codes are stored in datasets: do not renumber.
enum class GraspOutcome {
  success = 0,
  no_grasp = 1,               ///< no grasp of the object fits the gripper (e.g. too wide)
  unreachable = 2,
  collision_on_approach = 3,
  empty_gripper = 4,
  dropped = 5,
  no_approach = 6,            ///< under the estimated pose, no grasp approaches from above
};
std::string to_string(GraspOutcome outcome);

struct GraspResult {
  GraspOutcome outcome = GraspOutcome::no_grasp;
  std::string message;
  Grasp grasp;                    ///< the grasp chosen (object frame)
  double lift = 0.0;              ///< m the object rose
  double width = 0.0;             ///< m between the fingers at the end
};

struct GraspConfig {
  double pre_grasp = 0.10;   ///< m back along the approach
  double lift = 0.10;        ///< m up after closing
  double hold = 1.0;         ///< s held in the air
  double force = 40.0;       ///< N grip force
  double min_lift = 0.05;    ///< m the object must rise for success
  double min_verticality = 0.7;  ///< cos of the largest tilt of the approach from straight down
  double min_width = 0.002;  ///< m, jaws closer than this hold nothing
  MotionLimits limits;
};

/// Picks object `object_id` with the grasp chosen for its *estimated* pose T_world_object:
/// open, pre-grasp, approach, close, lift, hold; success = the object rose at least min_lift and
/// is still between the fingers (VGN's protocol with a hold). Uses the robot's Truth where it has
/// one (simulation); otherwise the hand's rise and the jaws' contact and width.
GraspResult execute_grasp(Robot& robot, const scenes::ObjectSpec& object, int object_id,
                          const Eigen::Isometry3d& T_world_object, const GraspConfig& config = {});
/// The same on a simulated arm built for a given scene (defined with the sim backend).
GraspResult execute_grasp(SimRobot& robot, const scenes::ObjectSpec& object, int object_id,
                          const Eigen::Isometry3d& T_world_object, const GraspConfig& config = {});

}  // namespace posetriage::robot
