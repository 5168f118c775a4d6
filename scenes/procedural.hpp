#pragma once

// Procedural objects: random rigid objects for the hand and the table, each a union of convex
// parts (so its convex decomposition for collision is exact), named `procedural/<seed>`. The
// seed alone fixes the object, its family included, so a name means the same object in every
// config and process.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry/mesh.hpp"
#include "scenes/object_spec.hpp"

namespace posetriage::scenes {

/// The shape families (a seed draws one of them first).
enum class ProceduralFamily {
  superquadric,  ///< one superellipsoid with random exponents in the convex range
  polytope,      ///< the convex hull of random points
  composite,     ///< 2-5 overlapping boxes, cylinders and superquadrics (mug, hammer, L, T, lid)
  extrusion      ///< a non-convex outline made of convex polygons, each extruded to one part
};

/// Family names as configs spell them; nullopt for any other name.
std::string to_string(ProceduralFamily family);
std::optional<ProceduralFamily> procedural_family_from_string(const std::string& name);

/// The objects a catalog lists (objects.procedural in a config).
struct ProceduralConfig {
  int count = 0;           ///< objects listed: the first `count` seeds from `seed` of the families
  std::uint64_t seed = 0;  ///< first seed of the range
  std::vector<ProceduralFamily> families{ProceduralFamily::superquadric, ProceduralFamily::polytope,
                                         ProceduralFamily::composite, ProceduralFamily::extrusion};
  std::string cache_dir;  ///< folder of the generated files; "": <temp>/posetriage_procedural
};

/// A generated object in its frame (bounding box centred on the origin, z up).
struct ProceduralShape {
  std::uint64_t seed = 0;
  ProceduralFamily family = ProceduralFamily::superquadric;
  std::vector<core::geometry::TriangleMesh>
      parts;              ///< closed convex meshes wound outward (their hulls)
  double density = 0.0;   ///< kg/m^3, drawn from [kDensityMin, kDensityMax]
  double friction = 0.5;  ///< sliding friction coefficient
  Eigen::Vector4d rgba = Eigen::Vector4d(0.7, 0.7, 0.7, 1.0);
};

constexpr double kProceduralDensityMin = 200.0;   ///< kg/m^3 (light wood, foam-filled plastic)
constexpr double kProceduralDensityMax = 1000.0;  ///< kg/m^3 (solid plastic)
constexpr double kProceduralSizeMin = 0.03;       ///< m, least largest extent
constexpr double kProceduralSizeMax = 0.25;       ///< m, largest extent at most
constexpr double kProceduralGraspWidth = 0.06;    ///< m, the object's x extent at most (the hand)

/// The family seed `seed` draws.
ProceduralFamily procedural_family(std::uint64_t seed);

/// The object of `seed` (deterministic: the same seed gives the same parts, bit for bit).
ProceduralShape generate_procedural(std::uint64_t seed);

/// The parts as an OBJ file's text, one `o part<k>` group per part (fixed precision: the same
/// shape gives the same bytes).
std::string procedural_obj(const ProceduralShape& shape);

/// "procedural/<seed>"; and the seed of such a name (nullopt for any other name).
std::string procedural_name(std::uint64_t seed);
std::optional<std::uint64_t> parse_procedural_name(const std::string& name);

/// The seeds `config` lists, in order.
std::vector<std::uint64_t> procedural_seeds(const ProceduralConfig& config);

/// The catalog entry of `seed`: a mesh object whose visual.obj and collision.obj (the same convex
/// parts) are written to `<cache_dir>/v1/<seed>/` unless there already, and whose mass is its
/// density times the volume of the union of its parts (union_mass). Generated once per process;
/// the reference stays valid for the process's life. Throws core::InputError naming the folder
/// if it cannot be written.
const ObjectSpec& procedural_object(std::uint64_t seed, const std::string& cache_dir);

}  // namespace posetriage::scenes
