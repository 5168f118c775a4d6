#include "scenes/object_spec.hpp"

#include <cctype>
#include <cmath>
#include <map>
#include <mutex>

#include "core/error.hpp"
#include "core/geometry/point_cloud.hpp"
#include "core/io/mesh_io.hpp"
#include "core/io/obj_format.hpp"
#include "scenes/collision_parts.hpp"
#include "scenes/procedural.hpp"

namespace posetriage::scenes {

namespace {

// A visual file's surface: an OBJ of several convex groups that overlap (the coarse YCB meshes,
// procedural objects) loses the faces inside other groups, so that samples of it lie on the
// object's outside; any other file as it is.
core::geometry::TriangleMesh load_surface(const std::string& file) {
  std::string extension = file.size() >= 4 ? file.substr(file.size() - 4) : "";
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (extension == ".obj") {
    try {
      const core::io::ObjContents obj = core::io::read_obj(file);
      if (auto outer = outer_surface(obj.mesh, obj.triangle_part)) return std::move(*outer);
    } catch (const core::InputError&) {
      // Beyond the strict reader (assimp reads more of the format): as a single surface.
    }
  }
  return core::io::load_mesh(file);
}

}  // namespace

core::geometry::TriangleMesh surface_mesh(const ObjectSpec& object) {
  switch (object.shape) {
    case ShapeKind::box:
      return core::geometry::make_box(object.size);
    case ShapeKind::cylinder:
      return core::geometry::make_cylinder(object.size.x() / 2.0, object.size.z(), 64);
    case ShapeKind::open_cylinder:
      return core::geometry::make_open_cylinder(object.size.x() / 2.0, object.size.z(), object.wall,
                                                64);
    case ShapeKind::mesh: {
      // Loaded once per file and process: scenes ask for the same meshes again and again.
      static std::mutex mutex;
      static std::map<std::string, core::geometry::TriangleMesh> cache;
      const std::lock_guard<std::mutex> lock(mutex);
      const auto found = cache.find(object.visual_mesh);
      if (found != cache.end()) return found->second;
      try {
        return cache.emplace(object.visual_mesh, load_surface(object.visual_mesh)).first->second;
      } catch (const core::InputError& e) {
        throw core::InputError("object '" + object.name + "'", e.what());
      }
    }
  }
  return {};
}

bool is_interior(const ObjectSpec& object, const Eigen::Vector3d& p) {
  if (object.shape != ShapeKind::open_cylinder) return false;
  // Inner wall and floor: within the inner radius, strictly between the bottom and the rim.
  const double inner = object.size.x() / 2.0 - object.wall, h = object.size.z() / 2.0;
  return std::hypot(p.x(), p.y()) < inner + 1e-3 && p.z() < h - 1e-3 && p.z() > -h + 1e-3;
}

OpenCanCollision open_can_collision(const ObjectSpec& object, int segments) {
  OpenCanCollision c;
  const double radius = object.size.x() / 2.0, h = object.size.z() / 2.0;
  c.floor_radius = radius;
  c.floor_z = -h + object.wall / 2.0;
  // The walls stand on the floor: only the floor touches the table (a few contacts, not 24 x 4).
  c.half_size =
      Eigen::Vector3d(object.wall / 2.0, radius * std::tan(M_PI / segments), h - object.wall / 2.0);
  const double r = radius - object.wall / 2.0;
  for (int k = 0; k < segments; ++k) {
    const double angle = 2.0 * M_PI * k / segments;
    c.centres.emplace_back(r * std::cos(angle), r * std::sin(angle), object.wall / 2.0);
  }
  return c;
}

double resting_half_height(const ObjectSpec& object) {
  if (object.shape != ShapeKind::mesh) return object.size.z() / 2.0;
  // Meshes: the lowest vertex below the frame origin.
  return -core::geometry::bounds(surface_mesh(object).vertices).min().z();
}

const ObjectSpec& ObjectCatalog::find(const std::string& name) const {
  for (const ObjectSpec& o : objects)
    if (o.name == name) return o;
  if (const auto seed = parse_procedural_name(name))
    return procedural_object(*seed, procedural_cache);
  // Unknown: the listed names, procedural ones (thousands of them) as one pattern.
  std::string known;
  for (const ObjectSpec& o : objects) {
    if (!parse_procedural_name(o.name)) known += (known.empty() ? "" : ", ") + o.name;
  }
  known += (known.empty() ? "" : ", ") + std::string("procedural/<seed>");
  throw core::InputError("object", "unknown object '" + name + "' (known: " + known + ")");
}

}  // namespace posetriage::scenes
