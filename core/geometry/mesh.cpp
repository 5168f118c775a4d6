#include "core/geometry/mesh.hpp"

#include <Eigen/Geometry>

#include <cassert>
#include <cmath>

namespace posetriage::core::geometry {

double TriangleMesh::area() const {
  double sum = 0.0;
  for (const auto& t : triangles) {
    const Eigen::Vector3d& a = vertices[t[0]];
    sum += 0.5 * (vertices[t[1]] - a).cross(vertices[t[2]] - a).norm();
  }
  return sum;
}

TriangleMesh make_box(const Eigen::Vector3d& extent) {
  assert((extent.array() > 0.0).all() && "box extent must be positive");
  TriangleMesh mesh;
  const Eigen::Vector3d h = extent / 2.0;
  // Vertex i has coordinate signs from its bits: bit 0 -> x, bit 1 -> y, bit 2 -> z.
  for (int i = 0; i < 8; ++i) {
    mesh.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                               (i & 4) ? h.z() : -h.z());
  }
  // Two outward-facing triangles per face.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    mesh.triangles.emplace_back(q[0], q[1], q[2]);
    mesh.triangles.emplace_back(q[0], q[2], q[3]);
  }
  return mesh;
}

TriangleMesh make_cylinder(double radius, double height, int segments) {
  assert(radius > 0.0 && height > 0.0 && segments >= 3 && "invalid cylinder");
  TriangleMesh mesh;
  const double h = height / 2.0;
  // Ring vertices: 2k at the bottom, 2k+1 at the top; the two cap centres come last.
  for (int k = 0; k < segments; ++k) {
    const double a = 2.0 * M_PI * k / segments;
    mesh.vertices.emplace_back(radius * std::cos(a), radius * std::sin(a), -h);
    mesh.vertices.emplace_back(radius * std::cos(a), radius * std::sin(a), h);
  }
  const int bottom = 2 * segments;
  const int top = bottom + 1;
  mesh.vertices.emplace_back(0.0, 0.0, -h);
  mesh.vertices.emplace_back(0.0, 0.0, h);
  for (int k = 0; k < segments; ++k) {
    const int b0 = 2 * k, t0 = 2 * k + 1;
    const int b1 = 2 * ((k + 1) % segments), t1 = b1 + 1;
    mesh.triangles.emplace_back(b0, b1, t1);
    mesh.triangles.emplace_back(b0, t1, t0);
    mesh.triangles.emplace_back(bottom, b1, b0);
    mesh.triangles.emplace_back(top, t0, t1);
  }
  return mesh;
}

TriangleMesh make_open_cylinder(double radius, double height, double wall, int segments) {
  assert(radius > wall && wall > 0.0 && height > wall && segments >= 3 && "invalid open cylinder");
  TriangleMesh mesh;
  const double h = height / 2.0, inner = radius - wall, floor = -h + wall;
  // Four rings per angle: outer bottom, outer top, inner top, inner floor; then two centres.
  for (int k = 0; k < segments; ++k) {
    const double a = 2.0 * M_PI * k / segments, c = std::cos(a), s = std::sin(a);
    mesh.vertices.emplace_back(radius * c, radius * s, -h);
    mesh.vertices.emplace_back(radius * c, radius * s, h);
    mesh.vertices.emplace_back(inner * c, inner * s, h);
    mesh.vertices.emplace_back(inner * c, inner * s, floor);
  }
  const int bottom = 4 * segments, inner_floor = bottom + 1;
  mesh.vertices.emplace_back(0.0, 0.0, -h);
  mesh.vertices.emplace_back(0.0, 0.0, floor);
  for (int k = 0; k < segments; ++k) {
    const int a = 4 * k, b = 4 * ((k + 1) % segments);
    mesh.triangles.emplace_back(a, b, b + 1);  // outer wall, facing out
    mesh.triangles.emplace_back(a, b + 1, a + 1);
    mesh.triangles.emplace_back(a + 1, b + 1, b + 2);  // rim, facing up
    mesh.triangles.emplace_back(a + 1, b + 2, a + 2);
    mesh.triangles.emplace_back(a + 2, b + 2, b + 3);  // inner wall, facing the axis
    mesh.triangles.emplace_back(a + 2, b + 3, a + 3);
    mesh.triangles.emplace_back(bottom, b, a);               // bottom, facing down
    mesh.triangles.emplace_back(inner_floor, a + 3, b + 3);  // inner floor, facing up
  }
  return mesh;
}

}  // namespace posetriage::core::geometry
