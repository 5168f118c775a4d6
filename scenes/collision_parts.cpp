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
    if (part.outside(p) < -margin) return true;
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
bool make_part(const core::TriangleMesh& mesh, const std::vector<std::size_t>& triangles,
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

std::vector<ConvexPart> split_convex_parts(const core::TriangleMesh& mesh,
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
    core::TriangleMesh mesh;
    std::vector<int> triangle_part;
    if (extension == ".obj") {
      core::ObjContents obj = core::read_obj(file);
      mesh = std::move(obj.mesh);
      triangle_part = std::move(obj.triangle_part);
    } else {
      mesh = core::load_mesh(file);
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
