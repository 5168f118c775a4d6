#pragma once

// The view planners of next-best-view: occluders found in a scene cloud, the TGV-Planner's
// velocity field on a hemisphere around the target (Viso-Grasp, Shi et al. 2025) and the discrete
// baseline that ray-casts candidate views against the current observation. World frame throughout.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <unordered_set>
#include <vector>

namespace posetriage::core::mitigation {

/// Where the target is believed to be (the current estimate), world frame.
struct TargetRegion {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< m, centre of the model at the estimate
  double radius = 0.1;  ///< m, the model's bounding sphere about `centre`
  /// Model points at the estimate (world, m): the target's surface for ray depths and
  /// distances. May be empty (then only `radius` tells the target apart).
  std::vector<Eigen::Vector3d> surface;
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  ///< table normal (unit)
  double table_height = 0.0;  ///< m, the table plane is {p : up . p = table_height}
};

/// What counts as an occluder and how its points are grouped.
struct OccluderConfig {
  double cone_margin =
      0.03;  ///< m, the line-of-sight cone reaches this far beyond the target's sphere
  /// m, a point hides the target if it is this much nearer to the camera than the model surface
  /// (at the estimate) on its ray; this also absorbs the estimate's error.
  double depth_margin = 0.015;
  double ray_bin = 0.012;           ///< rad, angular bins of the model's depth seen from the camera
  double table_clearance = 0.01;    ///< m, points lower above the table are the table's
  double voxel_size = 0.005;        ///< m, points are downsampled to this before clustering
  double cluster_distance = 0.015;  ///< m, neighbours nearer than this join one cluster
  int min_cluster_points = 40;  ///< smaller clusters (after downsampling) are dropped as clutter
  /// m, growing an occluder to its whole (whole_occluder) stops at points this near the model
  double grow_margin = 0.012;
  double grow_reach = 0.3;   ///< m, and this far beyond its occluding part
  double grow_depth = 0.01;  ///< m, and this far off its slab along its thinnest axis
};

/// One occluding cluster: its oriented bounding box (principal axes of its points).
struct Occluder {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();        ///< m, box centre, world
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();      ///< columns: the box's unit axes, world
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();  ///< m, along `axes`
  std::array<Eigen::Vector3d, 8> corners{};                ///< m, world
  std::size_t points = 0;                                  ///< downsampled points in the cluster
  std::vector<Eigen::Vector3d> members;                    ///< those points (m, world)

  /// True if `p` (world, m) lies inside the box grown by `margin` m on every side.
  bool contains(const Eigen::Vector3d& p, double margin = 0.0) const;
};

/// Clusters of `scene_world` points (m, world) that hide the target from the camera at
/// `camera_world`: inside the cone from the camera to the target's sphere (plus cone_margin),
/// above the table, and depth_margin nearer than the model surface (target.surface, at the
/// estimate) on their ray — or, without a surface, nearer than the target's centre and outside
/// its sphere. Largest cluster first; each box spans only the part that hides the target.
std::vector<Occluder> extract_occluders(const std::vector<Eigen::Vector3d>& scene_world,
                                        const Eigen::Vector3d& camera_world,
                                        const TargetRegion& target,
                                        const OccluderConfig& config = {});

/// The whole occluder of which `occluding` is the part that hides the target: its members grown
/// through neighbouring `scene_world` points (cluster_distance) that are above the table, at
/// least grow_margin from the model surface, up to grow_reach beyond the occluding part and
/// within grow_depth of its slab along its thinnest axis (sideways, not into what is behind).
Occluder whole_occluder(const Occluder& occluding, const std::vector<Eigen::Vector3d>& scene_world,
                        const TargetRegion& target, const OccluderConfig& config = {});

/// The occluder as a solid: its box swept `depth` m along `direction` (unit, world; the
/// direction it was seen in), since a camera only sees an occluder's near surface.
Occluder extruded(const Occluder& occluder, const Eigen::Vector3d& direction, double depth);

/// The field's source points P1: every occluder's centre and its eight box corners.
std::vector<Eigen::Vector3d> occluder_points(const std::vector<Occluder>& occluders);

/// The TGV velocity field and how the camera is integrated along it.
struct ViewFieldConfig {
  double radius = 0.4;         ///< m, hemisphere radius about the target centre
  double min_elevation = 0.5;  ///< rad above the table plane the camera never goes below
  double equator_band = 0.25;  ///< rad above min_elevation where downward motion is removed
  double gain = 0.2;           ///< m of motion per step and unit field
  double max_step = 0.02;      ///< m, longest step along the sphere
  double stagnation = 0.01;    ///< the view is reached when |v| falls below this
  int max_steps = 150;         ///< integration steps at most
};

/// The TGV field v at the camera position `camera` (world, m) for the target centre P2 =
/// `target` and occluder points P1 (from occluder_points, nine per occluder): for each P1,
/// N = (P2 - P1) / |P2 - P1| projected onto the tangent plane of the sphere about P2 at the
/// camera, weighted by angle(P2 - P1, camera - P1) / pi, averaged over an occluder's nine points
/// and summed over occluders. Sign: N points from the occluder to the target, so its tangent
/// points away from where the occluder's shadow falls on the sphere — the camera moves around
/// the target until the occluder is behind it; occluders already off the line of sight (smaller
/// angle) pull less. Zero without occluders. Unitless, |v| <= number of occluders.
Eigen::Vector3d view_field(const Eigen::Vector3d& camera, const Eigen::Vector3d& target,
                           const std::vector<Eigen::Vector3d>& occluder_points);

/// The camera position after one step on the sphere from `camera`: v with its downward
/// component removed near the equator (`up` the table normal), a step of gain * v (at most
/// max_step), back onto the sphere of config.radius about `target`, not below min_elevation.
Eigen::Vector3d field_step(const Eigen::Vector3d& camera, const Eigen::Vector3d& target,
                           const Eigen::Vector3d& v, const Eigen::Vector3d& up,
                           const ViewFieldConfig& config);

/// The integration of the field from a start position.
struct FieldPath {
  std::vector<Eigen::Vector3d> positions;  ///< m, world: start (on the sphere) first, view last
  double final_speed = 0.0;                ///< |v| at the last position
  bool stagnated = false;                  ///< |v| < stagnation (else the step budget ran out)
};

/// Integrates the field from `start` (projected onto the sphere and above min_elevation first).
/// With occluders, a field below the threshold at the start is the unstable balance of an
/// occluder centred on the line of sight: the first step then goes up (towards the pole).
FieldPath integrate_field(const Eigen::Vector3d& start, const Eigen::Vector3d& target,
                          const std::vector<Eigen::Vector3d>& occluder_points,
                          const Eigen::Vector3d& up, const ViewFieldConfig& config = {});

/// A camera pose (OpenCV convention: z forward, y down) at `eye` looking at `target`; image x is
/// horizontal (z x up) and y points away from `up`. Looking straight along -up, x is taken
/// along `fallback_x` (projected) instead.
Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                          const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ(),
                          const Eigen::Vector3d& fallback_x = Eigen::Vector3d::UnitX());

/// Candidate views of the discrete baseline and how they are scored.
struct DiscreteViewConfig {
  double radius = 0.4;  ///< m, hemisphere radius about the target centre
  std::vector<double> elevations{0.6, 0.85, 1.1, 1.35};  ///< rad above the table, one ring each
  int azimuths = 12;                                     ///< views per ring, evenly spaced
  bool include_top = true;                               ///< also the view straight down
  double voxel_size = 0.01;                              ///< m, occupancy voxels of the observation
  double surface_margin = 0.012;  ///< m, observed points this near the model do not block
  double table_clearance = 0.01;  ///< m, observed points lower above the table do not block
  int model_points = 400;         ///< model points ray-cast per view (evenly subsampled)
};

/// One scored view on the hemisphere.
struct ViewCandidate {
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();  ///< m, world
  double elevation = 0.0;  ///< rad above the table plane, seen from the target centre
  double azimuth = 0.0;    ///< rad about `up`
  /// Expected visible fraction: model points facing the camera whose ray is not blocked by an
  /// occupied voxel of the observation, over all model points ray-cast.
  double visible_fraction = 0.0;
};

/// Voxel occupancy of an observation (world points, m), for ray-casting.
class Occupancy {
 public:
  /// Every point of `points_world` that `keep` accepts (all when `keep` is empty) occupies
  /// its voxel of edge `voxel_size` m.
  Occupancy(const std::vector<Eigen::Vector3d>& points_world, double voxel_size,
            const std::vector<bool>& keep = {});
  bool occupied(const Eigen::Vector3d& p) const;
  /// True if the segment from `from` to `to` passes an occupied voxel, not counting the last
  /// `stop_short` m before `to`.
  bool blocked(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double stop_short) const;
  std::size_t size() const { return cells_.size(); }

 private:
  long long key(const Eigen::Vector3d& p) const;
  std::unordered_set<long long> cells_;  // packed voxel indices
  double voxel_size_;
};

/// Outward unit normals of model points (world, m): principal direction of the nearest points,
/// turned away from the points' centroid (right for convex and near-convex objects).
std::vector<Eigen::Vector3d> outward_normals(const std::vector<Eigen::Vector3d>& points);

/// The expected visible fraction from `eye` (ViewCandidate::visible_fraction) of `model` points
/// with `normals` (world) against `occupancy`.
double expected_visible_fraction(const Occupancy& occupancy,
                                 const std::vector<Eigen::Vector3d>& model,
                                 const std::vector<Eigen::Vector3d>& normals,
                                 const Eigen::Vector3d& eye, double stop_short);

/// Every candidate view of `config` scored against the observation `observed_world` (m), best
/// first; observed points on the model (at the estimate, `target.surface`) or on the table do not
/// block.
std::vector<ViewCandidate> rank_views(const std::vector<Eigen::Vector3d>& observed_world,
                                      const TargetRegion& target,
                                      const DiscreteViewConfig& config = {});

}  // namespace posetriage::core::mitigation
