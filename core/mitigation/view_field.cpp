#include "core/mitigation/view_field.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <optional>
#include <unordered_map>

#include "core/geometry/kdtree.hpp"
#include "core/geometry/point_cloud.hpp"
#include "core/geometry/sampling.hpp"

namespace posetriage::core::mitigation {

namespace {

// The unit vector of v, or zero for a (near) zero vector.
Eigen::Vector3d unit_or_zero(const Eigen::Vector3d& v) {
  const double n = v.norm();
  return n > 1e-12 ? Eigen::Vector3d(v / n) : Eigen::Vector3d::Zero();
}

// Angle between two vectors, rad in [0, pi]; zero if either vanishes.
double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double n = a.norm() * b.norm();
  if (n < 1e-12) return 0.0;
  return std::acos(std::clamp(a.dot(b) / n, -1.0, 1.0));
}

// The oriented bounding box of a cluster from the principal axes of its points.
Occluder box_of(const std::vector<Eigen::Vector3d>& points) {
  Occluder o;
  o.points = points.size();
  const Eigen::Vector3d mean = geometry::centroid(points);
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) covariance += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  o.axes = solver.eigenvectors();
  if (o.axes.determinant() < 0.0) o.axes.col(0) = -o.axes.col(0);
  // Extents along the axes; the centre is the middle of the extents, not the mean.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d q = o.axes.transpose() * (p - mean);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  o.centre = mean + o.axes * (0.5 * (lo + hi));
  o.half_extents = 0.5 * (hi - lo);
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d s((c & 1) ? 1.0 : -1.0, (c & 2) ? 1.0 : -1.0, (c & 4) ? 1.0 : -1.0);
    o.corners[c] = o.centre + o.axes * s.cwiseProduct(o.half_extents);
  }
  return o;
}

// Horizontal unit vector perpendicular to `up` (any one, stable).
Eigen::Vector3d horizontal_axis(const Eigen::Vector3d& up) {
  const Eigen::Vector3d ref =
      std::abs(up.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return unit_or_zero(ref - ref.dot(up) * up);
}

}  // namespace

bool Occluder::contains(const Eigen::Vector3d& p, double margin) const {
  const Eigen::Vector3d q = axes.transpose() * (p - centre);
  return (q.cwiseAbs().array() <= (half_extents.array() + margin)).all();
}

namespace {

// Euclidean clusters of `points` (region growing over neighbours within `distance`).
std::vector<std::vector<Eigen::Vector3d>> euclidean_clusters(
    const std::vector<Eigen::Vector3d>& points, double distance) {
  std::vector<std::vector<Eigen::Vector3d>> clusters;
  if (points.empty()) return clusters;
  const geometry::KdTree tree(points);
  const double max_sq = distance * distance;
  std::vector<int> label(points.size(), -1);
  for (std::size_t seed = 0; seed < points.size(); ++seed) {
    if (label[seed] >= 0) continue;
    const int id = static_cast<int>(clusters.size());
    clusters.emplace_back();
    std::vector<std::size_t> frontier{seed};
    label[seed] = id;
    while (!frontier.empty()) {
      const std::size_t i = frontier.back();
      frontier.pop_back();
      clusters[id].push_back(points[i]);
      for (const geometry::KdTree::Neighbor& n : tree.knn(points[i], 16)) {
        if (n.squared_distance > max_sq || label[n.index] >= 0) continue;
        label[n.index] = id;
        frontier.push_back(n.index);
      }
    }
  }
  return clusters;
}

// The model's nearest depth along rays from a camera, in angular bins of its view.
class RayDepth {
 public:
  RayDepth(const std::vector<Eigen::Vector3d>& surface, const Eigen::Vector3d& camera,
           const Eigen::Vector3d& axis, double bin)
      : camera_(camera), bin_(bin) {
    frame_ = look_at(camera, camera + axis).linear().transpose();
    for (const Eigen::Vector3d& p : surface) {
      const auto key = key_of(p);
      if (!key) continue;
      const double d = (p - camera_).norm();
      auto [it, fresh] = depth_.emplace(*key, d);
      if (!fresh) it->second = std::min(it->second, d);
    }
  }
  // The nearest model depth around the ray through p (3 x 3 bins), if the ray meets the model.
  std::optional<double> depth(const Eigen::Vector3d& p) const {
    const auto key = key_of(p);
    if (!key) return std::nullopt;
    std::optional<double> best;
    for (long long du = -1; du <= 1; ++du) {
      for (long long dv = -1; dv <= 1; ++dv) {
        const auto it = depth_.find(*key + du * kStride + dv);
        if (it != depth_.end() && (!best || it->second < *best)) best = it->second;
      }
    }
    return best;
  }

 private:
  static constexpr long long kStride = 1LL << 32;
  std::optional<long long> key_of(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d q = frame_ * (p - camera_);
    if (q.z() <= 1e-6) return std::nullopt;
    const long long u = static_cast<long long>(std::floor(std::atan2(q.x(), q.z()) / bin_));
    const long long v = static_cast<long long>(std::floor(std::atan2(q.y(), q.z()) / bin_));
    return u * kStride + v;
  }
  Eigen::Vector3d camera_;
  Eigen::Matrix3d frame_;  // world -> a camera frame looking along the axis
  double bin_;
  std::unordered_map<long long, double> depth_;
};

}  // namespace

std::vector<Occluder> extract_occluders(const std::vector<Eigen::Vector3d>& scene_world,
                                        const Eigen::Vector3d& camera_world,
                                        const TargetRegion& target, const OccluderConfig& config) {
  // The line of sight: from the camera to the target centre.
  const Eigen::Vector3d sight = target.centre - camera_world;
  const double length = sight.norm();
  if (length < 1e-9) return {};
  const Eigen::Vector3d axis = sight / length;
  const double reach = target.radius + config.cone_margin;  // cone half-width at the target
  std::optional<RayDepth> model_depth;
  if (!target.surface.empty())
    model_depth.emplace(target.surface, camera_world, axis, config.ray_bin);

  // Points inside the cone and above the table that are nearer than the target on their ray.
  geometry::PointCloud hiding;
  for (const Eigen::Vector3d& p : scene_world) {
    if (!p.allFinite()) continue;
    const Eigen::Vector3d v = p - camera_world;
    const double along = v.dot(axis);
    if (along <= 0.0 || along >= length) continue;
    if ((v - along * axis).norm() > reach * along / length) continue;
    if (target.up.dot(p) - target.table_height < config.table_clearance) continue;
    if (model_depth) {
      const std::optional<double> d = model_depth->depth(p);
      if (!d || v.norm() > *d - config.depth_margin) continue;
    } else if ((p - target.centre).norm() < target.radius) {
      continue;
    }
    hiding.points.push_back(p);
  }
  const geometry::PointCloud sparse = geometry::voxel_downsample(hiding, config.voxel_size);

  // One box per cluster large enough to matter, largest first.
  std::vector<Occluder> occluders;
  for (auto& cluster : euclidean_clusters(sparse.points, config.cluster_distance)) {
    if (cluster.size() < static_cast<std::size_t>(std::max(1, config.min_cluster_points))) continue;
    occluders.push_back(box_of(cluster));
    occluders.back().members = std::move(cluster);
  }
  std::sort(occluders.begin(), occluders.end(),
            [](const Occluder& a, const Occluder& b) { return a.points > b.points; });
  return occluders;
}

Occluder whole_occluder(const Occluder& occluding, const std::vector<Eigen::Vector3d>& scene_world,
                        const TargetRegion& target, const OccluderConfig& config) {
  // Candidates: near the occluding part, above the table, off the model surface.
  std::optional<geometry::KdTree> surface;
  if (!target.surface.empty()) surface.emplace(target.surface);
  geometry::PointCloud near;
  for (const Eigen::Vector3d& p : scene_world) {
    if (!p.allFinite() || !occluding.contains(p, config.grow_reach)) continue;
    // Sideways only: within grow_depth of the part's slab along its thinnest axis (what lies
    // behind it, the target among it, is not the occluder's).
    const double depth = std::abs(occluding.axes.col(0).dot(p - occluding.centre));
    if (depth > occluding.half_extents.x() + config.grow_depth) continue;
    if (target.up.dot(p) - target.table_height < config.table_clearance) continue;
    if (surface && surface->nearest(p).squared_distance < config.grow_margin * config.grow_margin)
      continue;
    near.points.push_back(p);
  }
  near.points.insert(near.points.end(), occluding.members.begin(), occluding.members.end());
  const geometry::PointCloud sparse = geometry::voxel_downsample(near, config.voxel_size);
  // The clusters that hold a member of the occluding part make up the whole.
  std::vector<Eigen::Vector3d> whole;
  for (auto& cluster : euclidean_clusters(sparse.points, config.cluster_distance)) {
    const bool touches = std::any_of(cluster.begin(), cluster.end(), [&](const Eigen::Vector3d& p) {
      return occluding.contains(p, config.voxel_size);
    });
    if (touches) whole.insert(whole.end(), cluster.begin(), cluster.end());
  }
  if (whole.size() < 3) return occluding;
  Occluder o = box_of(whole);
  o.members = std::move(whole);
  return o;
}

Occluder extruded(const Occluder& occluder, const Eigen::Vector3d& direction, double depth) {
  std::vector<Eigen::Vector3d> corners(occluder.corners.begin(), occluder.corners.end());
  for (const Eigen::Vector3d& c : occluder.corners) corners.push_back(c + depth * direction);
  Occluder solid = box_of(corners);
  solid.points = occluder.points;
  return solid;
}

std::vector<Eigen::Vector3d> occluder_points(const std::vector<Occluder>& occluders) {
  std::vector<Eigen::Vector3d> points;
  for (const Occluder& o : occluders) {
    points.push_back(o.centre);
    points.insert(points.end(), o.corners.begin(), o.corners.end());
  }
  return points;
}

Eigen::Vector3d view_field(const Eigen::Vector3d& camera, const Eigen::Vector3d& target,
                           const std::vector<Eigen::Vector3d>& occluder_points) {
  const Eigen::Vector3d radial = unit_or_zero(camera - target);
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p1 : occluder_points) {
    // N = (P2 - P1) / |P2 - P1|, projected onto the sphere's tangent plane at the camera.
    const Eigen::Vector3d n = unit_or_zero(target - p1);
    const Eigen::Vector3d tangent = n - n.dot(radial) * radial;
    // Weight: angle between (P2 - P1) and (camera - P1) over pi; pi when P1 is on the sight line.
    const double weight = angle_between(target - p1, camera - p1) / M_PI;
    v += weight * tangent;
  }
  // Nine points per occluder: an average per occluder, summed over occluders.
  return v / 9.0;
}

Eigen::Vector3d field_step(const Eigen::Vector3d& camera, const Eigen::Vector3d& target,
                           const Eigen::Vector3d& v, const Eigen::Vector3d& up,
                           const ViewFieldConfig& config) {
  const Eigen::Vector3d radial = unit_or_zero(camera - target);
  Eigen::Vector3d tangent = v - v.dot(radial) * radial;
  // Near the equator the camera may not move further down.
  const double elevation = std::asin(std::clamp(up.dot(radial), -1.0, 1.0));
  const Eigen::Vector3d climb = unit_or_zero(up - up.dot(radial) * radial);
  if (elevation < config.min_elevation + config.equator_band && tangent.dot(climb) < 0.0) {
    tangent -= tangent.dot(climb) * climb;
  }
  // One Euler step of at most max_step, back onto the sphere.
  Eigen::Vector3d step = config.gain * tangent;
  if (step.norm() > config.max_step) step *= config.max_step / step.norm();
  Eigen::Vector3d direction = unit_or_zero(camera + step - target);
  if (direction.isZero()) direction = up;
  // Never below the minimum elevation.
  if (std::asin(std::clamp(up.dot(direction), -1.0, 1.0)) < config.min_elevation) {
    Eigen::Vector3d horizontal = unit_or_zero(direction - up.dot(direction) * up);
    if (horizontal.isZero()) horizontal = horizontal_axis(up);
    direction = std::cos(config.min_elevation) * horizontal + std::sin(config.min_elevation) * up;
  }
  return target + config.radius * direction;
}

FieldPath integrate_field(const Eigen::Vector3d& start, const Eigen::Vector3d& target,
                          const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& up,
                          const ViewFieldConfig& config) {
  FieldPath path;
  // The start on the sphere (a zero step projects and lifts it).
  Eigen::Vector3d camera = field_step(start, target, Eigen::Vector3d::Zero(), up, config);
  path.positions.push_back(camera);
  for (int k = 0; k <= config.max_steps; ++k) {
    Eigen::Vector3d v = view_field(camera, target, points);
    if (k == 0 && !points.empty() && v.norm() < config.stagnation) {
      // An occluder centred on the line of sight balances the field at the start (an unstable
      // rest): break the tie upwards, over the occluder.
      const Eigen::Vector3d radial = unit_or_zero(camera - target);
      v = 2.0 * config.stagnation * unit_or_zero(up - up.dot(radial) * radial);
    }
    path.final_speed = v.norm();
    if (path.final_speed < config.stagnation) {
      path.stagnated = true;
      break;
    }
    if (k == config.max_steps) break;
    const Eigen::Vector3d next = field_step(camera, target, v, up, config);
    // Held by the elevation limit: the field only pushes into the floor of the band.
    if ((next - camera).norm() < 1e-5) {
      path.stagnated = true;
      break;
    }
    camera = next;
    path.positions.push_back(camera);
  }
  return path;
}

Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                          const Eigen::Vector3d& up, const Eigen::Vector3d& fallback_x) {
  const Eigen::Vector3d z = unit_or_zero(target - eye);
  Eigen::Vector3d x = z.cross(up);
  if (x.norm() < 1e-6) x = fallback_x - fallback_x.dot(z) * z;
  if (x.norm() < 1e-6) x = horizontal_axis(z);
  x.normalize();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = z.cross(x);
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

Occupancy::Occupancy(const std::vector<Eigen::Vector3d>& points_world, double voxel_size,
                     const std::vector<bool>& keep)
    : voxel_size_(voxel_size) {
  for (std::size_t i = 0; i < points_world.size(); ++i) {
    if (!keep.empty() && !keep[i]) continue;
    if (points_world[i].allFinite()) cells_.insert(key(points_world[i]));
  }
}

long long Occupancy::key(const Eigen::Vector3d& p) const {
  // 21 bits per axis around the origin: +-10 km at 1 cm voxels.
  constexpr long long kOffset = 1 << 20;
  const auto index = [&](double c) {
    return (static_cast<long long>(std::floor(c / voxel_size_)) + kOffset) & ((1LL << 21) - 1);
  };
  return (index(p.x()) << 42) | (index(p.y()) << 21) | index(p.z());
}

bool Occupancy::occupied(const Eigen::Vector3d& p) const { return cells_.count(key(p)) > 0; }

bool Occupancy::blocked(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                        double stop_short) const {
  const Eigen::Vector3d d = to - from;
  const double length = d.norm() - stop_short;
  if (length <= 0.0) return false;
  // March at half a voxel: a ray cannot skip a voxel it passes through the middle of.
  const Eigen::Vector3d dir = d.normalized();
  const double step = 0.5 * voxel_size_;
  for (double s = 0.0; s < length; s += step) {
    if (occupied(from + s * dir)) return true;
  }
  return false;
}

std::vector<Eigen::Vector3d> outward_normals(const std::vector<Eigen::Vector3d>& points) {
  std::vector<Eigen::Vector3d> normals(points.size(), Eigen::Vector3d::UnitZ());
  if (points.size() < 3) return normals;
  const geometry::KdTree tree(points);
  const Eigen::Vector3d mean = geometry::centroid(points);
  for (std::size_t i = 0; i < points.size(); ++i) {
    // Smallest principal direction of the neighbourhood, turned away from the centroid.
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    const std::vector<geometry::KdTree::Neighbor> near = tree.knn(points[i], 12);
    Eigen::Vector3d local = Eigen::Vector3d::Zero();
    for (const geometry::KdTree::Neighbor& n : near) local += points[n.index];
    local /= static_cast<double>(near.size());
    for (const geometry::KdTree::Neighbor& n : near)
      covariance += (points[n.index] - local) * (points[n.index] - local).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
    Eigen::Vector3d n = solver.eigenvectors().col(0);
    if (n.dot(points[i] - mean) < 0.0) n = -n;
    normals[i] = n;
  }
  return normals;
}

double expected_visible_fraction(const Occupancy& occupancy,
                                 const std::vector<Eigen::Vector3d>& model,
                                 const std::vector<Eigen::Vector3d>& normals,
                                 const Eigen::Vector3d& eye, double stop_short) {
  if (model.empty()) return 0.0;
  std::size_t visible = 0;
  for (std::size_t i = 0; i < model.size(); ++i) {
    // Facing the camera (the model's own far side is hidden) and no observed point on the ray.
    if (normals[i].dot(eye - model[i]) <= 0.0) continue;
    if (!occupancy.blocked(eye, model[i], stop_short)) ++visible;
  }
  return static_cast<double>(visible) / static_cast<double>(model.size());
}

std::vector<ViewCandidate> rank_views(const std::vector<Eigen::Vector3d>& observed_world,
                                      const TargetRegion& target,
                                      const DiscreteViewConfig& config) {
  // The model points that are ray-cast, evenly subsampled, with their outward normals.
  const std::vector<Eigen::Vector3d> all_normals = outward_normals(target.surface);
  std::vector<Eigen::Vector3d> model, normals;
  const std::size_t stride = std::max<std::size_t>(
      1, target.surface.size() / std::max<std::size_t>(1, config.model_points));
  for (std::size_t i = 0; i < target.surface.size(); i += stride) {
    model.push_back(target.surface[i]);
    normals.push_back(all_normals[i]);
  }

  // Occupancy of what was observed within the hemisphere, except the target's own points and the
  // table.
  std::vector<bool> keep(observed_world.size(), false);
  std::optional<geometry::KdTree> surface;
  if (!target.surface.empty()) surface.emplace(target.surface);
  for (std::size_t i = 0; i < observed_world.size(); ++i) {
    const Eigen::Vector3d& p = observed_world[i];
    if (!p.allFinite() || (p - target.centre).norm() > config.radius) continue;
    if (target.up.dot(p) - target.table_height < config.table_clearance) continue;
    if (surface &&
        surface->nearest(p).squared_distance < config.surface_margin * config.surface_margin)
      continue;
    keep[i] = true;
  }
  const Occupancy occupancy(observed_world, config.voxel_size, keep);

  // Rings of views about the up axis, and the top view.
  const Eigen::Vector3d ex = horizontal_axis(target.up);
  const Eigen::Vector3d ey = target.up.cross(ex);
  std::vector<std::pair<double, double>> angles;
  for (double elevation : config.elevations) {
    for (int a = 0; a < config.azimuths; ++a)
      angles.emplace_back(elevation, 2.0 * M_PI * a / config.azimuths);
  }
  if (config.include_top) angles.emplace_back(M_PI / 2.0, 0.0);
  std::vector<ViewCandidate> views;
  for (const auto& [elevation, azimuth] : angles) {
    ViewCandidate c;
    c.elevation = elevation;
    c.azimuth = azimuth;
    c.eye = target.centre + config.radius * (std::cos(elevation) *
                                                 (std::cos(azimuth) * ex + std::sin(azimuth) * ey) +
                                             std::sin(elevation) * target.up);
    c.visible_fraction =
        expected_visible_fraction(occupancy, model, normals, c.eye, config.surface_margin);
    views.push_back(c);
  }
  std::stable_sort(views.begin(), views.end(), [](const ViewCandidate& a, const ViewCandidate& b) {
    return a.visible_fraction > b.visible_fraction;
  });
  return views;
}

}  // namespace posetriage::core::mitigation
