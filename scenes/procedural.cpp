#include "scenes/procedural.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <sstream>

#include "core/error.hpp"
#include "scenes/collision_parts.hpp"

namespace posetriage::scenes {

namespace {

namespace fs = std::filesystem;
using Points = std::vector<Eigen::Vector3d>;

// The generator's own uniform draws (std distributions differ between standard libraries).
class Random {
 public:
  explicit Random(std::uint64_t seed) : rng_(mix(seed)) {}
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(rng_() >> 11) * 0x1.0p-53;
  }
  // An integer in [lo, hi].
  int integer(int lo, int hi) {
    return lo + static_cast<int>(rng_() % static_cast<std::uint64_t>(hi - lo + 1));
  }
  double log_uniform(double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }
  // A uniformly distributed unit vector.
  Eigen::Vector3d direction() {
    const double z = uniform(-1.0, 1.0), a = uniform(0.0, 2.0 * M_PI);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    return {r * std::cos(a), r * std::sin(a), z};
  }
  // A uniformly distributed rotation.
  Eigen::Matrix3d rotation() {
    const Eigen::Vector4d q(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
    Eigen::Quaterniond quaternion(q[0], q[1], q[2], q[3]);
    if (quaternion.norm() < 1e-6) return Eigen::Matrix3d::Identity();
    return quaternion.normalized().toRotationMatrix();
  }

 private:
  // SplitMix64 finaliser: nearby seeds give unrelated streams.
  static std::uint64_t mix(std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
  }
  std::mt19937_64 rng_;
};

// ---- convex primitives as point sets (their hulls are the parts) -------------------------------

Points box_points(const Eigen::Vector3d& half) {
  Points p;
  for (int i = 0; i < 8; ++i) {
    p.emplace_back((i & 1 ? 1 : -1) * half.x(), (i & 2 ? 1 : -1) * half.y(),
                   (i & 4 ? 1 : -1) * half.z());
  }
  return p;
}

// A cylinder of `radius` and `length` along local z, centred on the origin.
Points cylinder_points(double radius, double length, int segments = 24) {
  Points p;
  for (int k = 0; k < segments; ++k) {
    const double a = 2.0 * M_PI * k / segments;
    for (const double z : {-length / 2.0, length / 2.0})
      p.emplace_back(radius * std::cos(a), radius * std::sin(a), z);
  }
  return p;
}

// sign(c) |c|^e, the superquadric's signed power.
double signed_power(double c, double e) { return std::copysign(std::pow(std::abs(c), e), c); }

// A superellipsoid with semi-axes `a` and exponents e1 (latitude), e2 (longitude); convex for
// exponents in (0, 2].
Points superquadric_points(const Eigen::Vector3d& a, double e1, double e2, int rings = 12,
                           int segments = 24) {
  Points p{{0.0, 0.0, a.z()}, {0.0, 0.0, -a.z()}};
  for (int i = 1; i < rings; ++i) {
    const double eta = -M_PI / 2.0 + M_PI * i / rings;
    for (int k = 0; k < segments; ++k) {
      const double omega = 2.0 * M_PI * k / segments;
      const double c = signed_power(std::cos(eta), e1);
      p.emplace_back(a.x() * c * signed_power(std::cos(omega), e2),
                     a.y() * c * signed_power(std::sin(omega), e2),
                     a.z() * signed_power(std::sin(eta), e1));
    }
  }
  return p;
}

// `points` rotated by R and moved to `centre`.
Points placed(Points points, const Eigen::Matrix3d& R, const Eigen::Vector3d& centre) {
  for (auto& p : points) p = R * p + centre;
  return points;
}

Eigen::Vector3d mean(const Points& points) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : points) c += p;
  return c / static_cast<double>(points.size());
}

// A point strictly inside the hull of `points` (between their centre and one of them), where
// the next part of a chain is centred so that the two overlap.
Eigen::Vector3d point_inside(const Points& points, Random& rng) {
  const Eigen::Vector3d c = mean(points);
  const Eigen::Vector3d& v =
      points[static_cast<std::size_t>(rng.integer(0, static_cast<int>(points.size()) - 1))];
  return c + rng.uniform(0.2, 0.7) * (v - c);
}

// A random box, cylinder or superquadric with half-extents in [lo, hi], centred on the origin.
Points random_primitive(Random& rng, double lo, double hi) {
  const Eigen::Vector3d half(rng.uniform(lo, hi), rng.uniform(lo, hi), rng.uniform(lo, hi));
  switch (rng.integer(0, 2)) {
    case 0:
      return box_points(half);
    case 1:
      return cylinder_points(half.x(), 2.0 * half.z());
    default:
      return superquadric_points(half, rng.uniform(0.3, 1.8), rng.uniform(0.3, 1.8));
  }
}

// ---- the families (point sets per part, before scaling) ---------------------------------------

std::vector<Points> superquadric_family(Random& rng) {
  const Eigen::Vector3d a(rng.uniform(0.012, 0.03), rng.uniform(0.015, 0.11),
                          rng.uniform(0.015, 0.11));
  return {superquadric_points(a, rng.uniform(0.25, 1.9), rng.uniform(0.25, 1.9))};
}

std::vector<Points> polytope_family(Random& rng) {
  const Eigen::Vector3d a(rng.uniform(0.012, 0.03), rng.uniform(0.015, 0.11),
                          rng.uniform(0.015, 0.11));
  const int n = rng.integer(8, 24);
  Points p;
  for (int i = 0; i < n; ++i) p.push_back(rng.uniform(0.55, 1.0) * rng.direction().cwiseProduct(a));
  return {p};
}

std::vector<Points> composite_family(Random& rng) {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  // Rotations taking local z to y (handles, bars along y).
  const Eigen::Matrix3d z_to_y = Eigen::AngleAxisd(-M_PI / 2.0, Eigen::Vector3d::UnitX()).matrix();
  switch (rng.integer(0, 5)) {
    case 0: {  // mug: a can with a loop handle of three bars on its side (4 parts)
      const double r = rng.uniform(0.022, 0.03), h = rng.uniform(0.06, 0.12);
      const double tx = rng.uniform(0.006, 0.01), t = rng.uniform(0.005, 0.008);
      const double reach = rng.uniform(0.018, 0.03), zs = h / 2.0 - rng.uniform(0.012, 0.02);
      // Stubs from 6 mm inside the wall to the bar's outer face; the bar spans both stubs.
      const double inner = r - 0.006, outer = r + reach + t;
      const Eigen::Vector3d stub(tx, (outer - inner) / 2.0, t);
      const double y = (outer + inner) / 2.0;
      return {cylinder_points(r, h), placed(box_points(stub), I, {0.0, y, zs}),
              placed(box_points(stub), I, {0.0, y, -zs}),
              placed(box_points({tx, t, zs + t}), I, {0.0, r + reach, 0.0})};
    }
    case 1: {  // hammer: a handle along y, a head across its end, maybe a grip (2-3 parts)
      const double L = rng.uniform(0.12, 0.2), rh = rng.uniform(0.008, 0.014);
      const Eigen::Vector3d head(rng.uniform(0.012, 0.025), rng.uniform(0.012, 0.022),
                                 rng.uniform(0.03, 0.06));
      std::vector<Points> parts{
          placed(cylinder_points(rh, L), z_to_y, Eigen::Vector3d::Zero()),
          placed(rng.integer(0, 1)
                     ? box_points(head)
                     : superquadric_points(head, rng.uniform(0.3, 1.0), rng.uniform(0.3, 1.0)),
                 I, {0.0, L / 2.0 - 0.7 * head.y(), 0.0})};
      if (rng.integer(0, 1)) {
        const Eigen::Vector3d grip(rh * 1.4, rng.uniform(0.03, 0.05), rh * 1.4);
        parts.push_back(
            placed(superquadric_points(grip, 0.5, 1.0), I, {0.0, -L / 2.0 + 0.8 * grip.y(), 0.0}));
      }
      return parts;
    }
    case 2: {  // L (2 parts) or C (3 parts): bars along y and z joined at their ends
      const double x = rng.uniform(0.01, 0.025), t = rng.uniform(0.008, 0.02);
      const double la = rng.uniform(0.04, 0.09), lb = rng.uniform(0.025, 0.07);
      std::vector<Points> parts{box_points({x, la, t}),
                                placed(box_points({x, t, lb}), I, {0.0, -la + t, lb - t})};
      if (rng.integer(0, 1))
        parts.push_back(
            placed(box_points({x, t, lb * rng.uniform(0.5, 1.0)}), I, {0.0, la - t, lb * 0.5}));
      return parts;
    }
    case 3: {  // T: a bar on a stem (box or cylinder), maybe on a foot (2-3 parts)
      const double x = rng.uniform(0.01, 0.025), t = rng.uniform(0.008, 0.02);
      const double la = rng.uniform(0.03, 0.08), lb = rng.uniform(0.03, 0.07);
      const double stem = rng.uniform(0.006, 0.015);
      std::vector<Points> parts{
          placed(box_points({x, la, t}), I, {0.0, 0.0, lb}),
          rng.integer(0, 1) ? cylinder_points(stem, 2.0 * lb) : box_points({stem, stem, lb})};
      if (rng.integer(0, 1))
        parts.push_back(placed(cylinder_points(rng.uniform(0.015, 0.028), 2.0 * t), I,
                               {0.0, 0.0, -lb + 0.5 * t}));
      return parts;
    }
    case 4: {  // lidded box or jar with a knob (3 parts)
      const double r = rng.uniform(0.016, 0.026), h = rng.uniform(0.03, 0.1);
      const double lid = rng.uniform(0.004, 0.01), over = rng.uniform(0.001, 0.004);
      const double depth = rng.uniform(0.015, 0.04);
      const bool round = rng.integer(0, 1);
      const Eigen::Vector3d knob(rng.uniform(0.006, 0.012), rng.uniform(0.006, 0.012),
                                 rng.uniform(0.005, 0.01));
      return {round ? cylinder_points(r, h) : box_points({r, r + depth, h / 2.0}),
              placed(round ? cylinder_points(r + over, 2.0 * lid)
                           : box_points({r + over, r + depth + over, lid}),
                     I, {0.0, 0.0, h / 2.0 + 0.5 * lid}),
              placed(superquadric_points(knob, rng.uniform(0.4, 1.5), rng.uniform(0.4, 1.5)), I,
                     {0.0, 0.0, h / 2.0 + 1.5 * lid + 0.2 * knob.z()})};
    }
    default: {  // a chain of 2-5 random primitives, each centred inside the one before
      const int n = rng.integer(2, 5);
      std::vector<Points> parts{random_primitive(rng, 0.008, 0.04)};
      for (int k = 1; k < n; ++k) {
        const Eigen::Vector3d centre = point_inside(parts.back(), rng);
        parts.push_back(placed(random_primitive(rng, 0.008, 0.04), rng.rotation(), centre));
      }
      return parts;
    }
  }
}

std::vector<Points> extrusion_family(Random& rng) {
  // Convex polygons in the x-y plane, each centred inside the one before, extruded along z.
  const double thickness = rng.uniform(0.012, 0.05);
  const int n = rng.integer(2, 4);
  std::vector<Points> parts;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (int k = 0; k < n; ++k) {
    const double a = rng.uniform(0.02, 0.07), b = rng.uniform(0.006, 0.02);
    const double angle = rng.uniform(0.0, M_PI);
    const Eigen::Rotation2Dd R(angle);
    const int corners = rng.integer(3, 7);
    std::vector<Eigen::Vector2d> outline;
    for (int i = 0; i < corners; ++i) {
      const double t = 2.0 * M_PI * (i + rng.uniform(-0.3, 0.3)) / corners;
      outline.push_back(centre + R * Eigen::Vector2d(a * std::cos(t), b * std::sin(t)) *
                                     rng.uniform(0.7, 1));
    }
    Points prism;
    for (const auto& q : outline) {
      prism.emplace_back(q.x(), q.y(), -thickness / 2.0);
      prism.emplace_back(q.x(), q.y(), thickness / 2.0);
    }
    parts.push_back(prism);
    // The next piece starts inside this one: its centre moved part-way to one of its corners.
    const Eigen::Vector2d& corner = outline[static_cast<std::size_t>(rng.integer(0, corners - 1))];
    centre += rng.uniform(0.3, 0.6) * (corner - centre);
  }
  return parts;
}

// The seed's first draws: family, density, friction and colour (known without the geometry).
ProceduralShape first_draws(std::uint64_t seed, Random& rng) {
  ProceduralShape shape;
  shape.seed = seed;
  shape.family = static_cast<ProceduralFamily>(rng.integer(0, 3));
  shape.density = rng.uniform(kProceduralDensityMin, kProceduralDensityMax);
  shape.friction = rng.uniform(0.5, 1.0);
  shape.rgba =
      Eigen::Vector4d(rng.uniform(0.2, 0.9), rng.uniform(0.2, 0.9), rng.uniform(0.2, 0.9), 1.0);
  return shape;
}

}  // namespace

std::string to_string(ProceduralFamily family) {
  switch (family) {
    case ProceduralFamily::superquadric:
      return "superquadric";
    case ProceduralFamily::polytope:
      return "polytope";
    case ProceduralFamily::composite:
      return "composite";
    case ProceduralFamily::extrusion:
      return "extrusion";
  }
  return "?";
}

std::optional<ProceduralFamily> procedural_family_from_string(const std::string& name) {
  for (const ProceduralFamily f : {ProceduralFamily::superquadric, ProceduralFamily::polytope,
                                   ProceduralFamily::composite, ProceduralFamily::extrusion}) {
    if (to_string(f) == name) return f;
  }
  return std::nullopt;
}

ProceduralFamily procedural_family(std::uint64_t seed) {
  Random rng(seed);
  return first_draws(seed, rng).family;
}

ProceduralShape generate_procedural(std::uint64_t seed) {
  Random rng(seed);
  ProceduralShape shape = first_draws(seed, rng);
  const double largest = rng.log_uniform(0.04, 0.22);
  std::vector<Points> parts;
  switch (shape.family) {
    case ProceduralFamily::superquadric:
      parts = superquadric_family(rng);
      break;
    case ProceduralFamily::polytope:
      parts = polytope_family(rng);
      break;
    case ProceduralFamily::composite:
      parts = composite_family(rng);
      break;
    case ProceduralFamily::extrusion:
      parts = extrusion_family(rng);
      break;
  }
  // Scale to the drawn size, turn the narrower horizontal extent to x, keep x within the hand
  // and every extent above 1.2 cm; then centre the bounding box on the origin.
  Eigen::AlignedBox3d box;
  for (const auto& part : parts)
    for (const auto& p : part) box.extend(p);
  const double s = largest / box.sizes().maxCoeff();
  const bool turn = box.sizes().y() < box.sizes().x();
  Eigen::Vector3d extent = s * box.sizes();
  if (turn) std::swap(extent.x(), extent.y());
  const double wanted_x = std::min(extent.x(), kProceduralGraspWidth);
  Eigen::Vector3d wanted(wanted_x, extent.y(), extent.z());
  wanted = wanted.cwiseMax(0.012);
  const Eigen::Vector3d centre = box.center();
  for (auto& part : parts) {
    for (auto& p : part) {
      Eigen::Vector3d q = s * (p - centre);
      if (turn) q = Eigen::Vector3d(-q.y(), q.x(), q.z());
      for (int k = 0; k < 3; ++k) q[k] *= wanted[k] / extent[k];
      // On the micrometre grid the OBJ file is written in, so that the file is the hull itself.
      p = (q * 1e6).array().round().matrix() * 1e-6;
    }
  }
  for (const auto& part : parts) {
    core::geometry::TriangleMesh hull = hull_mesh(part);
    if (!hull.triangles.empty()) shape.parts.push_back(std::move(hull));
  }
  return shape;
}

std::string procedural_obj(const ProceduralShape& shape) {
  std::string text = "# posetriage " + procedural_name(shape.seed) + " (" +
                     to_string(shape.family) + "), one convex part per group, metres\n";
  char line[128];
  int base = 1;
  for (std::size_t k = 0; k < shape.parts.size(); ++k) {
    const core::geometry::TriangleMesh& m = shape.parts[k];
    text += "o part" + std::to_string(k) + "\n";
    for (const auto& v : m.vertices) {
      std::snprintf(line, sizeof line, "v %.6f %.6f %.6f\n", v.x(), v.y(), v.z());
      text += line;
    }
    for (const auto& t : m.triangles) {
      std::snprintf(line, sizeof line, "f %d %d %d\n", base + t[0], base + t[1], base + t[2]);
      text += line;
    }
    base += static_cast<int>(m.vertices.size());
  }
  return text;
}

std::string procedural_name(std::uint64_t seed) { return "procedural/" + std::to_string(seed); }

std::optional<std::uint64_t> parse_procedural_name(const std::string& name) {
  const std::string prefix = "procedural/";
  if (name.compare(0, prefix.size(), prefix) != 0) return std::nullopt;
  const std::string digits = name.substr(prefix.size());
  if (digits.empty() || digits.size() > 19 ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return std::nullopt;
  return std::stoull(digits);
}

std::vector<std::uint64_t> procedural_seeds(const ProceduralConfig& config) {
  std::vector<std::uint64_t> seeds;
  for (std::uint64_t seed = config.seed; static_cast<int>(seeds.size()) < config.count; ++seed) {
    const ProceduralFamily f = procedural_family(seed);
    if (std::find(config.families.begin(), config.families.end(), f) != config.families.end())
      seeds.push_back(seed);
  }
  return seeds;
}

namespace {

// Writes `text` to `file` through a temporary file and a rename (parallel writers of the same
// object write the same bytes; a reader never sees half a file).
void write_atomically(const fs::path& file, const std::string& text) {
  const fs::path temporary = file.string() + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(temporary, std::ios::binary);
    out << text;
    if (!out) throw core::InputError(file.parent_path().string(), "cannot write " + file.string());
  }
  std::error_code ec;
  fs::rename(temporary, file, ec);
  if (ec) throw core::InputError(file.parent_path().string(), "cannot write " + file.string());
}

// The volume recorded in a cached object.txt (0 if absent or unreadable).
double cached_volume(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("volume: ", 0) != 0) continue;
    try {
      return std::stod(line.substr(8));
    } catch (const std::exception&) {
      return 0.0;
    }
  }
  return 0.0;
}

}  // namespace

const ObjectSpec& procedural_object(std::uint64_t seed, const std::string& cache_dir) {
  static std::mutex mutex;
  static std::map<std::pair<std::string, std::uint64_t>, std::unique_ptr<ObjectSpec>> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  std::unique_ptr<ObjectSpec>& cached = cache[{cache_dir, seed}];
  if (cached) return *cached;
  const fs::path root =
      cache_dir.empty() ? fs::temp_directory_path() / "posetriage_procedural" : fs::path(cache_dir);
  const fs::path folder = root / "v1" / std::to_string(seed);
  auto spec = std::make_unique<ObjectSpec>();
  spec->name = procedural_name(seed);
  spec->shape = ShapeKind::mesh;
  spec->visual_mesh = (folder / "visual.obj").string();
  spec->collision_mesh = (folder / "collision.obj").string();
  // Material and colour from the seed's first draws; the volume from the cache if it is there.
  Random rng(seed);
  const ProceduralShape material = first_draws(seed, rng);
  const double density = material.density;
  spec->friction = material.friction;
  spec->rgba = material.rgba;
  double volume = cached_volume(folder / "object.txt");
  const ProceduralShape shape = volume > 0.0 ? material : generate_procedural(seed);
  if (!(volume > 0.0)) {
    // Not cached yet: the parts, their union's volume, the files (object.txt last).
    core::geometry::TriangleMesh merged;
    std::vector<int> part_of;
    for (std::size_t k = 0; k < shape.parts.size(); ++k) {
      const int base = static_cast<int>(merged.vertices.size());
      merged.vertices.insert(merged.vertices.end(), shape.parts[k].vertices.begin(),
                             shape.parts[k].vertices.end());
      for (const auto& t : shape.parts[k].triangles) {
        merged.triangles.push_back(t + Eigen::Vector3i::Constant(base));
        part_of.push_back(static_cast<int>(k));
      }
    }
    volume = union_mass(split_convex_parts(merged, part_of, spec->name)).volume;
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec) throw core::InputError(folder.string(), "cannot create the procedural object folder");
    const std::string obj = procedural_obj(shape);
    write_atomically(folder / "visual.obj", obj);
    write_atomically(folder / "collision.obj", obj);
    std::ostringstream meta;
    meta.precision(10);
    meta << "family: " << to_string(shape.family) << "\ndensity: " << density
         << "\nvolume: " << volume << "\nmass: " << density * volume << "\n";
    write_atomically(folder / "object.txt", meta.str());
  }
  spec->mass = density * volume;
  cached = std::move(spec);
  return *cached;
}

}  // namespace posetriage::scenes
