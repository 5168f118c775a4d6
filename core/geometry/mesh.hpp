#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace posetriage::core::geometry {

/// A triangle mesh in its own frame, metres; triangles index `vertices` counter-clockwise
/// seen from outside.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;

  /// Total surface area, m^2.
  double area() const;
};

/// A closed box centred on the origin with the given edge lengths (m).
TriangleMesh make_box(const Eigen::Vector3d& extent);

/// A closed cylinder about z, centred on the origin, with `segments` facets round its side.
TriangleMesh make_cylinder(double radius, double height, int segments = 64);

/// An opened can about z, centred on the origin: outer wall, bottom, a rim of width `wall` at
/// the top and the inner wall and floor (normals point out of the material).
TriangleMesh make_open_cylinder(double radius, double height, double wall, int segments = 64);

}  // namespace posetriage::core::geometry
