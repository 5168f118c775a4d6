#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "core/geometry/point_cloud.hpp"
#include "core/geometry/sampling.hpp"
#include "robot/grasp.hpp"

namespace posetriage::robot {

namespace {

// Closing directions of antipodal contact pairs: a sample and the nearest sample across the
// object whose normals both lie within the friction cone of the line joining them, at most
// max_width apart. A pair's direction is the bisector of its two normals (a box's face normal,
// not the slant of two random points); directions closer than `merge` are one.
std::vector<Eigen::Vector3d> closing_directions(const ContactSurface& s,
                                                const AntipodalConfig& config) {
  const double cone = std::cos(config.cone), merge = std::cos(config.axis_merge);
  const std::size_t n = s.normals.size();
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::mt19937_64 rng(11);
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<Eigen::Vector3d> axes;
  std::size_t pairs = 0;
  for (const std::size_t i : order) {
    if (pairs >= config.pairs) break;
    const Eigen::Vector3d& p = s.points[i];
    std::size_t best = n;
    double best_distance = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      const Eigen::Vector3d d = s.points[j] - p;
      const double length = d.norm();
      if (length < 0.01 || length > config.max_width) continue;
      const Eigen::Vector3d u = d / length;
      if (-s.normals[i].dot(u) < cone || s.normals[j].dot(u) < cone) continue;
      if (best == n || length < best_distance) best = j, best_distance = length;
    }
    if (best == n) continue;
    ++pairs;
    // The same line either way round: the sign that makes the largest component positive.
    Eigen::Vector3d axis = (s.normals[best] - s.normals[i]).normalized();
    Eigen::Index largest = 0;
    axis.cwiseAbs().maxCoeff(&largest);
    if (axis[largest] < 0.0) axis = -axis;
    const bool known = std::any_of(axes.begin(), axes.end(), [&](const Eigen::Vector3d& a) {
      return std::abs(a.dot(axis)) > merge;
    });
    if (!known) axes.push_back(axis);
  }
  return axes;
}

}  // namespace

ContactSurface contact_surface(const core::geometry::TriangleMesh& mesh, std::size_t samples) {
  ContactSurface s;
  // Centre of mass of the solid at uniform density: tetrahedra from a reference point, signed
  // by the winding (a cone sum that holds for any closed mesh).
  Eigen::Vector3d reference = Eigen::Vector3d::Zero();
  for (const auto& v : mesh.vertices) reference += v;
  reference /= static_cast<double>(mesh.vertices.size());
  double volume = 0.0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    const double v = (a - reference).dot((b - reference).cross(c - reference)) / 6.0;
    volume += v;
    moment += v * (reference + a + b + c) / 4.0;
  }
  s.centre_of_mass = std::abs(volume) > 1e-12 ? Eigen::Vector3d(moment / volume) : reference;
  // Outward normals: a mesh wound clockwise has a negative volume.
  const core::geometry::PointCloud cloud = core::geometry::sample_surface(mesh, samples, 7);
  s.points = cloud.points;
  s.normals = cloud.normals;
  if (volume < 0.0) {
    for (auto& n : s.normals) n = -n;
  }
  s.points.insert(s.points.end(), mesh.vertices.begin(), mesh.vertices.end());
  return s;
}

ContactSurface contact_surface(const scenes::CollisionGeometry& geometry, std::size_t samples) {
  ContactSurface s;
  s.centre_of_mass = geometry.mass.centre;
  // Samples spread over the parts by area; those inside another part are not on the union's
  // outer surface (a jaw cannot touch them) and are dropped.
  constexpr double kInside = 5e-4;  // m a sample must lie inside another part to be dropped
  double total = 0.0;
  for (const scenes::ConvexPart& part : geometry.parts) total += part.mesh.area();
  std::vector<Eigen::Vector3d> extremes;
  for (std::size_t k = 0; k < geometry.parts.size(); ++k) {
    const scenes::ConvexPart& part = geometry.parts[k];
    const auto count = static_cast<std::size_t>(
        std::ceil(static_cast<double>(samples) * part.mesh.area() / total));
    const core::geometry::PointCloud cloud =
        core::geometry::sample_surface(part.mesh, count, 7 + k);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      if (geometry.inside(cloud.points[i], kInside)) continue;
      s.points.push_back(cloud.points[i]);
      s.normals.push_back(cloud.normals[i]);
    }
    for (const auto& v : part.mesh.vertices) {
      if (!geometry.inside(v, kInside)) extremes.push_back(v);
    }
  }
  s.points.insert(s.points.end(), extremes.begin(), extremes.end());
  return s;
}

std::vector<Eigen::Vector3d> hand_corners(const HandGeometry& h) {
  std::vector<Eigen::Vector3d> corners;
  const double palm_face = -(h.pad_length - h.pad_tip);
  for (const double sx : {-1.0, 1.0}) {
    for (const double sy : {-1.0, 1.0}) {
      for (const double y : {h.max_opening / 2.0, h.max_opening / 2.0 + h.pad_thickness}) {
        for (const double z : {palm_face, h.pad_tip})
          corners.emplace_back(sx * h.pad_half_width, sy * y, z);
      }
      for (const double z : {palm_face, palm_face - h.palm_depth}) {
        corners.emplace_back(sx * h.palm_half_width, sy * h.palm_half_length, z);
      }
    }
  }
  return corners;
}

namespace {

// One grasp with closing direction y and approach z (object frame): the TCP on the line
// through the lateral offset `lateral` along x = y x z, pushed along the approach as deep as the
// palm and the wrist allow, then centred between the surfaces the pads meet. The table is not
// known here (the object may lie any way up); its backoff says how far the grasp may retreat.
// Returns false if the pads would find no flat, opposed contact or the hand would hit the
// surface on its way in.
bool place_grasp(const ContactSurface& s, const AntipodalConfig& config, const Eigen::Vector3d& y,
                 const Eigen::Vector3d& z, double lateral, Grasp& grasp) {
  const HandGeometry& h = config.hand;
  const Eigen::Vector3d x = y.cross(z);
  double clear = config.clearance;
  const double palm_face = -(h.pad_length - h.pad_tip);
  const double inf = std::numeric_limits<double>::infinity();
  // Depth: the palm face and the wrist stay `clear` short of every point in their footprint
  // (the palm's width along y covers any centring of the pads).
  double depth = inf;
  double centre_y = y.dot(s.centre_of_mass);
  for (const auto& r : s.points) {
    const double a = r.dot(x) - lateral, b = r.dot(y) - centre_y, c = r.dot(z);
    if (std::abs(a) <= h.palm_half_width + clear && std::abs(b) <= h.palm_half_length + clear) {
      depth = std::min(depth, c - palm_face - clear);
    }
    if (a * a + b * b <= std::pow(h.wrist_radius + clear, 2))
      depth = std::min(depth, c + h.wrist_offset - clear);
  }
  if (!std::isfinite(depth)) return false;

  // The pads' footprint: where they meet the surface when closing, and how far apart.
  double lo = inf, hi = -inf;
  for (const auto& r : s.points) {
    const double a = r.dot(x) - lateral, c = r.dot(z) - depth;
    if (std::abs(a) > h.pad_half_width || c < palm_face || c > h.pad_tip) continue;
    lo = std::min(lo, r.dot(y));
    hi = std::max(hi, r.dot(y));
  }
  if (!(hi - lo >= 0.005) || hi - lo > config.max_width) return false;
  centre_y = 0.5 * (lo + hi);
  // Flat contacts: the samples within 2 mm of either extreme face the pad within the cone.
  // Where each contact face starts along the approach bounds how far the grasp may retreat.
  Eigen::Vector3d n_lo = Eigen::Vector3d::Zero(), n_hi = Eigen::Vector3d::Zero();
  double start_lo = inf, start_hi = inf;
  for (std::size_t i = 0; i < s.normals.size(); ++i) {
    const Eigen::Vector3d& r = s.points[i];
    const double a = r.dot(x) - lateral, c = r.dot(z) - depth;
    if (std::abs(a) > h.pad_half_width || c < palm_face || c > h.pad_tip) continue;
    if (r.dot(y) < lo + 0.002) n_lo += s.normals[i], start_lo = std::min(start_lo, c);
    if (r.dot(y) > hi - 0.002) n_hi += s.normals[i], start_hi = std::min(start_hi, c);
  }
  const double cone = std::cos(config.cone);
  if (n_lo.norm() == 0.0 || n_hi.norm() == 0.0) return false;
  if (-n_lo.normalized().dot(y) < cone || n_hi.normalized().dot(y) < cone) return false;

  // The open hand swept from the pre-grasp to the grasp touches nothing: pads, palm, wrist
  // (the depth above kept the palm and the wrist exactly `clear` away: a hair less here).
  clear -= 1e-6;
  for (const auto& r : s.points) {
    const double a = r.dot(x) - lateral, b = std::abs(r.dot(y) - centre_y), c = r.dot(z) - depth;
    const bool pad = std::abs(a) <= h.pad_half_width + clear && c <= h.pad_tip + clear &&
                     b >= h.max_opening / 2.0 - clear &&
                     b <= h.max_opening / 2.0 + h.pad_thickness + clear;
    const bool palm = std::abs(a) <= h.palm_half_width + clear && b <= h.palm_half_length + clear &&
                      c <= palm_face + clear;
    const bool wrist =
        a * a + b * b <= std::pow(h.wrist_radius + clear, 2) && c <= -h.wrist_offset + clear;
    if (pad || palm || wrist) return false;
  }

  grasp.T_object_tcp.linear().col(0) = x;
  grasp.T_object_tcp.linear().col(1) = y;
  grasp.T_object_tcp.linear().col(2) = z;
  grasp.T_object_tcp.translation() = lateral * x + centre_y * y + depth * z;
  grasp.width = hi - lo;
  grasp.backoff = std::max(0.0, h.pad_tip - kMinPadOverlap - std::max(start_lo, start_hi));
  // Quality: minus gravity's lever arm about the closing line with the object upright (the
  // pads' friction has to hold that torque); a vertical closing line has no such arm.
  const Eigen::Vector3d across = y.cross(Eigen::Vector3d::UnitZ());
  const double arm =
      across.norm() > 1e-6
          ? std::abs((s.centre_of_mass - grasp.T_object_tcp.translation()).dot(across.normalized()))
          : 0.0;
  grasp.quality = -arm;
  return true;
}

// Squeezing turns an object between parallel jaws towards a local minimum of its width across
// them (Goldberg's squeeze function, "Orienting polygonal parts without sensors", 1993): the
// closing direction y turned about the approach z to that minimum, at most `limit` away, so
// that the pads meet the object as it will sit between them.
Eigen::Vector3d squeezed(const ContactSurface& s, const Eigen::Vector3d& y,
                         const Eigen::Vector3d& z, double limit) {
  const auto width = [&](double angle) {
    const Eigen::Vector3d u = Eigen::AngleAxisd(angle, z) * y;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& r : s.points) {
      lo = std::min(lo, r.dot(u));
      hi = std::max(hi, r.dot(u));
    }
    return hi - lo;
  };
  const double step = M_PI / 180.0;
  double angle = 0.0, best = width(0.0);
  for (const double direction : {1.0, -1.0}) {
    while (std::abs(angle + direction * step) <= limit) {
      const double w = width(angle + direction * step);
      if (w >= best - 1e-7) break;
      best = w;
      angle += direction * step;
    }
  }
  return Eigen::AngleAxisd(angle, z) * y;
}

}  // namespace

std::vector<Grasp> antipodal_grasps(const core::geometry::TriangleMesh& mesh,
                                    const AntipodalConfig& config) {
  return antipodal_grasps(contact_surface(mesh, config.samples), config);
}

std::vector<Grasp> antipodal_grasps(const ContactSurface& s, const AntipodalConfig& config) {
  std::vector<Grasp> grasps;
  for (const Eigen::Vector3d& axis : closing_directions(s, config)) {
    // Approaches perpendicular to the closing line all round it, the first the most nearly
    // top-down: an estimate may show the object any way up.
    Eigen::Vector3d down = -Eigen::Vector3d::UnitZ() + axis.z() * axis;
    if (down.norm() < 1e-6) down = Eigen::Vector3d::UnitX() - axis.x() * axis;
    down.normalize();
    for (int k = 0; k < config.approaches; ++k) {
      const Eigen::Vector3d z = Eigen::AngleAxisd(2.0 * M_PI * k / config.approaches, axis) * down;
      const Eigen::Vector3d y = squeezed(s, axis, z, config.cone), x = y.cross(z);
      // The closing line through the centre of mass, else the nearest offset beside it that works.
      const double through = x.dot(s.centre_of_mass);
      for (int step = 0; step <= 2 * config.lateral_steps; ++step) {
        const double offset = static_cast<double>((step + 1) / 2) * config.lateral_step *
                              (step % 2 == 0 ? 1.0 : -1.0);  // 0, -1, +1, -2, +2, ... steps
        Grasp g;
        if (!place_grasp(s, config, y, z, through + offset, g)) continue;
        // Closing directions squeezed to the same minimum give the same grasp once.
        const bool known = std::any_of(grasps.begin(), grasps.end(), [&](const Grasp& o) {
          return o.T_object_tcp.linear().col(2).dot(z) > 0.999 &&
                 std::abs(o.T_object_tcp.linear().col(1).dot(y)) > 0.999 &&
                 (o.T_object_tcp.translation() - g.T_object_tcp.translation()).norm() < 0.003;
        });
        if (!known) grasps.push_back(g);
        break;
      }
    }
  }
  std::stable_sort(grasps.begin(), grasps.end(),
                   [](const Grasp& a, const Grasp& b) { return a.quality > b.quality; });
  return grasps;
}

}  // namespace posetriage::robot
