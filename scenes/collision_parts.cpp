#include "scenes/collision_parts.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cassert>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>

#include "core/error.hpp"
#include "core/io/mesh_io.hpp"
#include "core/io/obj_format.hpp"
#include "scenes/object_spec.hpp"

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace posetriage::scenes {

double ConvexPart::outside(const Eigen::Vector3d& p) const {
  double worst = -std::numeric_limits<double>::infinity();
  for (const Eigen::Vector4d& plane : planes) {
    worst = std::max(worst, plane.head<3>().dot(p) - plane[3]);
  }
  return worst;
}

bool CollisionGeometry::inside(const Eigen::Vector3d& p, double margin) const {
  for (const ConvexPart& part : parts) {
    if ((p.array() < part.box_min.array()).any() || (p.array() > part.box_max.array()).any())
      continue;
    // Inside where deeper than `margin` behind every face (the first face it is not: outside).
    bool inside = true;
    for (const Eigen::Vector4d& plane : part.planes) {
      if (!(plane.head<3>().dot(p) - plane[3] < -margin)) {
        inside = false;
        break;
      }
    }
    if (inside) return true;
  }
  return false;
}

namespace {

// Index of the root of `i` in a union-find forest (with path halving).
std::size_t find_root(std::vector<std::size_t>& parent, std::size_t i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

// The convex hull of `points` (what MuJoCo collides for a mesh geom) through Qhull: its
// triangles wound outward and its facets' planes. False if the points span no volume.
bool convex_hull(const std::vector<Eigen::Vector3d>& points, ConvexPart& part) {
  std::vector<coordT> coords;
  for (const auto& p : points) coords.insert(coords.end(), {p.x(), p.y(), p.z()});
  qhT qh_storage;
  qhT* qh = &qh_storage;
  std::FILE* errors = std::tmpfile();  // Qhull's messages; an unusable part is dropped
  qh_zero(qh, errors);
  char options[] = "qhull Qt";
  const int status = qh_new_qhull(qh, 3, static_cast<int>(points.size()), coords.data(), False,
                                  options, nullptr, errors);
  bool ok = status == 0;
  if (ok) {
    facetT* facet;
    FORALLfacets {
      const Eigen::Vector3d n(facet->normal[0], facet->normal[1], facet->normal[2]);
      Eigen::Vector3i f;
      int k = 0;
      vertexT *vertex, **vertexp;
      FOREACHvertex_(facet->vertices) {
        if (k < 3) f[k] = qh_pointid(qh, vertex->point);
        ++k;
      }
      if (k != 3) continue;
      const Eigen::Vector3d &a = points[f[0]], &b = points[f[1]], &c = points[f[2]];
      if ((b - a).cross(c - a).dot(n) < 0.0) std::swap(f[1], f[2]);
      part.mesh.triangles.push_back(f);
      part.planes.emplace_back(n.x(), n.y(), n.z(), -facet->offset);
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int long_left = 0, total_left = 0;
  qh_memfreeshort(qh, &long_left, &total_left);
  if (errors) std::fclose(errors);
  return ok && part.planes.size() >= 4;
}

// One part from the triangles `triangles` of `mesh`: the convex hull of their vertices. Returns
// false if it has no volume.
bool make_part(const core::geometry::TriangleMesh& mesh, const std::vector<std::size_t>& triangles,
               ConvexPart& part) {
  std::map<int, int> index;
  std::vector<Eigen::Vector3d> points;
  for (const std::size_t t : triangles) {
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.triangles[t][k];
      if (index.emplace(v, static_cast<int>(points.size())).second)
        points.push_back(mesh.vertices[static_cast<std::size_t>(v)]);
    }
  }
  if (points.size() < 4) return false;
  // Volume: the thinnest direction of the vertex spread must be more than a hair thick.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : points) centre += p;
  centre /= static_cast<double>(points.size());
  Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();
  for (const auto& p : points) spread += (p - centre) * (p - centre).transpose();
  spread /= static_cast<double>(points.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(spread);
  if (!(std::sqrt(std::max(0.0, eig.eigenvalues()[0])) > 1e-5)) return false;
  part.mesh.vertices = points;
  if (!convex_hull(points, part)) return false;
  part.box_min = part.box_max = points.front();
  for (const auto& p : points) {
    part.box_min = part.box_min.cwiseMin(p);
    part.box_max = part.box_max.cwiseMax(p);
  }
  return true;
}

}  // namespace

core::geometry::TriangleMesh hull_mesh(const std::vector<Eigen::Vector3d>& points) {
  ConvexPart part;
  if (points.size() < 4 || !convex_hull(points, part)) return {};
  // Only the vertices the hull's triangles use, in the order of their first use.
  core::geometry::TriangleMesh mesh;
  std::map<int, int> index;
  for (const Eigen::Vector3i& t : part.mesh.triangles) {
    Eigen::Vector3i f;
    for (int k = 0; k < 3; ++k) {
      const auto [at, added] = index.emplace(t[k], static_cast<int>(mesh.vertices.size()));
      if (added) mesh.vertices.push_back(points[static_cast<std::size_t>(t[k])]);
      f[k] = at->second;
    }
    mesh.triangles.push_back(f);
  }
  return mesh;
}

namespace {

using Polygon = std::vector<Eigen::Vector3d>;

// Splits the convex polygon `poly` by h(p) = n.p - d: the piece where h > 0 into `out`, the rest
// into `in` (Sutherland-Hodgman for one plane).
void split(const Polygon& poly, const Eigen::Vector3d& n, double d, Polygon& in, Polygon& out) {
  in.clear();
  out.clear();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector3d &a = poly[i], &b = poly[(i + 1) % poly.size()];
    const double ha = n.dot(a) - d, hb = n.dot(b) - d;
    (ha > 0.0 ? out : in).push_back(a);
    if ((ha > 0.0) != (hb > 0.0)) {
      const Eigen::Vector3d p = a + (b - a) * (ha / (ha - hb));
      in.push_back(p);
      out.push_back(p);
    }
  }
  if (in.size() < 3) in.clear();
  if (out.size() < 3) out.clear();
}

// The pieces of `poly` (on a face of a part with unit normal `normal`) outside `part`, appended
// to `pieces`. `part_owns`: a coincident face of `part` facing the same way owns the overlap.
void subtract(const Polygon& poly, const Eigen::Vector3d& normal, const ConvexPart& part,
              bool part_owns, double tolerance, std::vector<Polygon>& pieces) {
  Polygon rest = poly, in, out;
  for (const Eigen::Vector4d& plane : part.planes) {
    const Eigen::Vector3d n = plane.head<3>();
    // A polygon in the plane of this face: outside unless the faces oppose or the part owns it.
    bool coplanar = true;
    for (const auto& p : rest) coplanar = coplanar && std::abs(n.dot(p) - plane[3]) <= tolerance;
    if (coplanar) {
      const double facing = n.dot(normal);
      if (facing < -0.999 || (facing > 0.999 && part_owns)) continue;
      pieces.push_back(rest);
      return;
    }
    split(rest, n, plane[3], in, out);
    if (!out.empty()) pieces.push_back(out);
    if (in.empty()) return;
    rest.swap(in);
  }
  // What is left lies inside the part.
}

}  // namespace

std::optional<core::geometry::TriangleMesh> outer_surface(const core::geometry::TriangleMesh& mesh,
                                                          const std::vector<int>& triangle_part,
                                                          double tolerance) {
  if (triangle_part.size() != mesh.triangles.size()) return std::nullopt;
  std::map<int, std::vector<std::size_t>> groups;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) groups[triangle_part[t]].push_back(t);
  if (groups.size() < 2) return std::nullopt;
  // Every group must be a convex part: its vertices on its hull.
  std::vector<ConvexPart> parts;
  std::vector<int> part_of(mesh.triangles.size(), -1);
  for (const auto& [group, triangles] : groups) {
    ConvexPart part;
    if (!make_part(mesh, triangles, part)) continue;  // no volume: left as it is
    for (const auto& v : part.mesh.vertices)
      if (part.outside(v) < -tolerance) return std::nullopt;
    for (const std::size_t t : triangles) part_of[t] = static_cast<int>(parts.size());
    parts.push_back(std::move(part));
  }
  core::geometry::TriangleMesh surface;
  std::map<std::array<double, 3>, int> index;
  const auto vertex = [&](const Eigen::Vector3d& p) {
    const auto [at, added] =
        index.emplace(std::array<double, 3>{p.x(), p.y(), p.z()}, surface.vertices.size());
    if (added) surface.vertices.push_back(p);
    return at->second;
  };
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Eigen::Vector3i& f = mesh.triangles[t];
    std::vector<Polygon> pieces{{mesh.vertices[f[0]], mesh.vertices[f[1]], mesh.vertices[f[2]]}};
    const Eigen::Vector3d cross = (pieces[0][1] - pieces[0][0]).cross(pieces[0][2] - pieces[0][0]);
    if (!(cross.norm() > 0.0)) continue;
    const Eigen::Vector3d normal = cross.normalized();
    Eigen::AlignedBox3d box;
    for (const auto& p : pieces[0]) box.extend(p);
    const int own = part_of[t];
    for (std::size_t j = 0; j < parts.size() && !pieces.empty(); ++j) {
      if (static_cast<int>(j) == own) continue;
      const ConvexPart& other = parts[j];
      if ((box.min().array() > other.box_max.array() + tolerance).any() ||
          (box.max().array() < other.box_min.array() - tolerance).any())
        continue;
      std::vector<Polygon> kept;
      for (const Polygon& piece : pieces)
        subtract(piece, normal, other, own < 0 || static_cast<int>(j) < own, tolerance, kept);
      pieces.swap(kept);
    }
    // Fan triangles of the pieces, wound as the original triangle.
    for (const Polygon& piece : pieces) {
      const int a = vertex(piece[0]);
      for (std::size_t k = 1; k + 1 < piece.size(); ++k) {
        if (!((piece[k] - piece[0]).cross(piece[k + 1] - piece[0]).norm() > 1e-14)) continue;
        surface.triangles.emplace_back(a, vertex(piece[k]), vertex(piece[k + 1]));
      }
    }
  }
  return surface;
}

std::vector<ConvexPart> split_convex_parts(const core::geometry::TriangleMesh& mesh,
                                           const std::vector<int>& triangle_part,
                                           const std::string& where) {
  const std::size_t n = mesh.triangles.size();
  // Group label of every triangle: its o / g group if there are several, else its component.
  std::vector<std::size_t> label(n, 0);
  std::vector<int> groups(triangle_part.begin(), triangle_part.end());
  std::sort(groups.begin(), groups.end());
  groups.erase(std::unique(groups.begin(), groups.end()), groups.end());
  if (triangle_part.size() == n && groups.size() > 1) {
    for (std::size_t t = 0; t < n; ++t) label[t] = static_cast<std::size_t>(triangle_part[t]);
  } else {
    // Components over vertex positions (exporters duplicate vertices along seams).
    std::map<std::array<long long, 3>, std::size_t> position;
    std::vector<std::size_t> vertex_key(mesh.vertices.size());
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      const Eigen::Vector3d q = mesh.vertices[i] * 1e7;
      const std::array<long long, 3> key{std::llround(q.x()), std::llround(q.y()),
                                         std::llround(q.z())};
      vertex_key[i] = position.emplace(key, position.size()).first->second;
    }
    std::vector<std::size_t> parent(position.size());
    std::iota(parent.begin(), parent.end(), 0);
    for (const Eigen::Vector3i& t : mesh.triangles) {
      const std::size_t a = find_root(parent, vertex_key[static_cast<std::size_t>(t[0])]);
      for (int k = 1; k < 3; ++k)
        parent[find_root(parent, vertex_key[static_cast<std::size_t>(t[k])])] = a;
    }
    for (std::size_t t = 0; t < n; ++t)
      label[t] = find_root(parent, vertex_key[static_cast<std::size_t>(mesh.triangles[t][0])]);
  }
  std::map<std::size_t, std::vector<std::size_t>> by_label;
  for (std::size_t t = 0; t < n; ++t) by_label[label[t]].push_back(t);
  std::vector<ConvexPart> parts;
  for (const auto& [unused, triangles] : by_label) {
    ConvexPart part;
    if (make_part(mesh, triangles, part)) parts.push_back(std::move(part));
  }
  if (parts.empty()) throw core::InputError(where, "no convex part with a volume");
  return parts;
}

MassDistribution union_mass(const std::vector<ConvexPart>& parts, int cells) {
  assert(!parts.empty() && "union_mass needs at least one part");
  CollisionGeometry geometry;
  geometry.parts = parts;
  Eigen::Vector3d lo = parts.front().box_min, hi = parts.front().box_max;
  for (const ConvexPart& p : parts) {
    lo = lo.cwiseMin(p.box_min);
    hi = hi.cwiseMax(p.box_max);
  }
  const Eigen::Vector3d size = hi - lo;
  // Cubic cells of edge h, about `cells` of them over the box; the centre of every cell counts.
  const double h = std::cbrt(size.prod() / cells);
  const Eigen::Vector3i count = (size / h).array().ceil().cast<int>().max(1).matrix();
  // The grid centred on the box, so that a symmetric solid keeps its centre.
  lo -= 0.5 * (h * count.cast<double>() - size);
  double n = 0.0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (int i = 0; i < count.x(); ++i) {
    for (int j = 0; j < count.y(); ++j) {
      for (int k = 0; k < count.z(); ++k) {
        const Eigen::Vector3d p = lo + h * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5);
        if (!geometry.inside(p)) continue;
        n += 1.0;
        sum += p;
        second += p * p.transpose();
      }
    }
  }
  MassDistribution mass;
  if (n == 0.0) {
    // Thinner than a cell everywhere: the vertices' spread stands in for the solid's.
    for (const ConvexPart& part : parts) {
      for (const auto& p : part.mesh.vertices) {
        n += 1.0;
        sum += p;
        second += p * p.transpose();
      }
    }
  }
  mass.centre = sum / n;
  // Eq.: I = tr(C) 1 - C for the covariance C of the mass, plus each cell's own h^2/6.
  const Eigen::Matrix3d covariance = second / n - mass.centre * mass.centre.transpose();
  mass.inertia = covariance.trace() * Eigen::Matrix3d::Identity() - covariance +
                 h * h / 6.0 * Eigen::Matrix3d::Identity();
  mass.volume = n * h * h * h;
  return mass;
}

const CollisionGeometry& collision_geometry(const ObjectSpec& object) {
  assert(object.shape == ShapeKind::mesh && "collision_geometry is for mesh objects");
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<CollisionGeometry>> cache;
  const std::string& file =
      object.collision_mesh.empty() ? object.visual_mesh : object.collision_mesh;
  const std::lock_guard<std::mutex> lock(mutex);
  std::unique_ptr<CollisionGeometry>& cached = cache[file];
  if (cached) return *cached;
  try {
    // OBJ files name their parts; other formats are split into connected components.
    std::string extension = file.size() >= 4 ? file.substr(file.size() - 4) : "";
    for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    core::geometry::TriangleMesh mesh;
    std::vector<int> triangle_part;
    if (extension == ".obj") {
      core::io::ObjContents obj = core::io::read_obj(file);
      mesh = std::move(obj.mesh);
      triangle_part = std::move(obj.triangle_part);
    } else {
      mesh = core::io::load_mesh(file);
    }
    auto geometry = std::make_unique<CollisionGeometry>();
    geometry->parts = split_convex_parts(mesh, triangle_part, file);
    geometry->mass = union_mass(geometry->parts);
    cached = std::move(geometry);
  } catch (const core::InputError& e) {
    cache.erase(file);
    throw core::InputError("object '" + object.name + "'", e.what());
  }
  return *cached;
}

}  // namespace posetriage::scenes
