#pragma once

// A mesh object's collision geometry as the simulation sees it: one convex piece per part of its
// collision file (MuJoCo collides the convex hull of every mesh geom, so a decomposition must be
// one geom per part), and the mass distribution of the union of those pieces.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry/mesh.hpp"

namespace posetriage::scenes {

struct ObjectSpec;

/// One convex part (object frame): its vertices, the faces of their convex hull and the faces'
/// outward planes.
struct ConvexPart {
  core::geometry::TriangleMesh
      mesh;  ///< the part's vertices and their hull's triangles, wound outward
  /// Outward face planes (unit normal n, offset d): a point p is inside where n.p <= d for all.
  std::vector<Eigen::Vector4d> planes;
  Eigen::Vector3d box_min = Eigen::Vector3d::Zero(), box_max = Eigen::Vector3d::Zero();

  /// Signed distance of `p` past the part's faces: <= 0 inside (a lower bound of the depth).
  double outside(const Eigen::Vector3d& p) const;
};

/// Mass distribution of a solid of uniform density, per unit mass (multiply by the mass).
struct MassDistribution {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();   ///< m, object frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< m^2, about the centre, object axes
  double volume = 0.0;                                ///< m^3
};

/// A collision file split into convex parts with the union's mass distribution.
struct CollisionGeometry {
  std::vector<ConvexPart> parts;
  MassDistribution mass;

  /// True if `p` lies deeper than `margin` (m) inside some part.
  bool inside(const Eigen::Vector3d& p, double margin = 0.0) const;
};

/// Splits a mesh into parts: by `triangle_part` (the OBJ's o / g groups) where it names more than
/// one group with faces, else by connected components (shared vertices). Degenerate parts (no
/// volume: fewer than four vertices off one plane) are dropped. Throws core::InputError naming
/// `where` if no part is left.
std::vector<ConvexPart> split_convex_parts(const core::geometry::TriangleMesh& mesh,
                                           const std::vector<int>& triangle_part,
                                           const std::string& where);

/// The convex hull of `points` as a closed mesh wound outward that holds only the hull's own
/// vertices (points inside it or on a face between its vertices are left out); empty if the
/// points span no volume.
core::geometry::TriangleMesh hull_mesh(const std::vector<Eigen::Vector3d>& points);

/// The outer surface of a mesh made of overlapping convex parts (`triangle_part`: each triangle's
/// group): every triangle with its pieces inside another part cut away, and of two coincident
/// faces one (facing the same way: the part listed first keeps it; facing each other: neither,
/// they are internal). Nullopt for a mesh whose groups are not all convex (a vertex deeper than
/// `tolerance` inside its group's hull) or that has fewer than two groups.
std::optional<core::geometry::TriangleMesh> outer_surface(const core::geometry::TriangleMesh& mesh,
                                                          const std::vector<int>& triangle_part,
                                                          double tolerance = 1e-5);

/// Uniform-density mass distribution of the union of `parts`, integrated on a grid of about
/// `cells` cells over their bounding box (overlaps count once).
MassDistribution union_mass(const std::vector<ConvexPart>& parts, int cells = 150000);

/// The collision geometry of a mesh object (its collision file, else its visual file), loaded
/// once per file and process. Throws core::InputError naming the object and the file.
const CollisionGeometry& collision_geometry(const ObjectSpec& object);

}  // namespace posetriage::scenes
