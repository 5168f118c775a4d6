#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "core/geometry/mesh.hpp"

namespace posetriage::scenes {

/// How an object's geometry is given.
enum class ShapeKind { box, cylinder, open_cylinder, mesh };

/// A grasp given by hand for an object (a grasp file's), in the object's frame.
struct AnnotatedGrasp {
  /// The TCP: z along the approach, y the closing direction.
  Eigen::Isometry3d T_object_tcp = Eigen::Isometry3d::Identity();
  double width = 0.0;       ///< m across the jaws where they close on the object
  double robustness = 0.0;  ///< fraction of physics trials it held in (0: not validated)
};

/// One object of the catalog. The object frame is the geometry's own: a box or cylinder is
/// centred on its origin (cylinder axis z); a mesh keeps its file's frame.
struct ObjectSpec {
  std::string name;
  ShapeKind shape = ShapeKind::box;
  Eigen::Vector3d size =
      Eigen::Vector3d::Zero();  ///< m; box: edge lengths; cylinder: diameter, -, height
  double wall = 0.004;          ///< m, open cylinder only: wall and floor thickness
  double mass = 0.1;            ///< kg
  double friction = 0.5;        ///< sliding friction coefficient
  Eigen::Vector4d rgba = Eigen::Vector4d(0.7, 0.7, 0.7, 1.0);
  std::string visual_mesh;             ///< mesh only: surface for rendering and sampling (OBJ)
  std::string collision_mesh;          ///< mesh only: convex parts for contacts (OBJ)
  std::string grasp_file;              ///< the grasp file `grasps` came from ("" if none)
  std::vector<AnnotatedGrasp> grasps;  ///< annotated grasps, best first
  bool grasps_replace = true;  ///< they replace the sampled set (false: they rank ahead of it)
};

/// The object's surface as a triangle mesh in its frame (loads the visual mesh for mesh objects,
/// once per file and process; throws core::InputError naming the object if it cannot).
core::geometry::TriangleMesh surface_mesh(const ObjectSpec& object);

/// True for surface points (object frame) inside an opened can: its inner wall and floor, the
/// metal interior that depth cameras see worst. False for every other shape.
bool is_interior(const ObjectSpec& object, const Eigen::Vector3d& p_object);

/// An opened can as the simulation's contacts see it (object frame): a floor disc of the can's
/// radius and, standing on it, a ring of `segments` wall boxes, each with its x axis radial, its
/// outer face tangent to the can's outer circle at the box's centre angle and its ends meeting
/// the neighbours' there.
struct OpenCanCollision {
  double floor_radius = 0.0;                            ///< m
  double floor_z = 0.0;                                 ///< m, the floor disc's centre
  Eigen::Vector3d half_size = Eigen::Vector3d::Zero();  ///< m: radial, tangential, vertical
  std::vector<Eigen::Vector3d> centres;  ///< one per wall box, at angles 2πk/segments
};
OpenCanCollision open_can_collision(const ObjectSpec& object, int segments = 24);

/// Half the object's height when it stands upright on its base, m.
double resting_half_height(const ObjectSpec& object);

/// A set of objects by name.
struct ObjectCatalog {
  std::vector<ObjectSpec> objects;
  /// Folder that procedural objects not listed in `objects` are generated into on demand
  /// ("": the default of scenes/procedural.hpp).
  std::string procedural_cache;

  /// The object called `name`: a listed one, else a procedural object `procedural/<seed>`
  /// (scenes/procedural.hpp; generated once per process, the reference stays valid). Throws
  /// core::InputError("object", ...) listing the known names for any other.
  const ObjectSpec& find(const std::string& name) const;
};

}  // namespace posetriage::scenes
