#include "robot/mujoco/grasp_validation.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>

#include "core/error.hpp"
#include "robot/mujoco/sim_backend.hpp"
#include "scenes/collision_parts.hpp"
#include "sim/scene_generator.hpp"

namespace posetriage::robot::mujoco {

namespace {

// Version 2: resting poses from several drops, the untested grasps kept, pad contacts that take
// the pads' stiffness. Version 3: the no-slip pass (a held object no longer creeps out of the
// jaws), each grasp listed once. Sets of older versions are recomputed.
constexpr const char* kHeader = "posetriage validated grasps 3";

// FNV-1a, 64 bits: a stable hash of the bytes that decide a set.
std::uint64_t fnv1a(const std::string& bytes, std::uint64_t h = 0xcbf29ce484222325ULL) {
  for (const unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// The cache key: the collision file's contents and everything the trials depend on.
std::string set_key(const scenes::ObjectSpec& object, const GraspConfig& g,
                    const SimRobotConfig& robot, const GraspValidationConfig& c) {
  std::ostringstream os;
  os.precision(17);
  os << kHeader << " " << object.mass << " " << object.friction << " " << g.max_opening << " "
     << g.force << " " << g.lift << " " << g.hold << " " << g.min_lift << " " << g.pre_grasp << " "
     << g.table_clearance << " " << g.min_verticality << " " << c.candidates << " " << c.enough
     << " " << c.rest_drops << " " << c.distinct_rest << " " << c.offset_trials << " "
     << c.offset_translation << " " << c.offset_rotation << " " << c.shake << " " << c.settle << " "
     << robot.mount.T_world_base.translation().transpose() << " " << robot.external.mjcf;
  const std::string& file =
      object.collision_mesh.empty() ? object.visual_mesh : object.collision_mesh;
  std::ostringstream hex;
  hex << std::hex << std::setw(16) << std::setfill('0') << fnv1a(file_bytes(file), fnv1a(os.str()));
  return hex.str();
}

void write_set(const std::string& path, const GraspSet& set, const std::string& name) {
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial);
    out.precision(17);
    out << kHeader << "\n"
        << name << "\n"
        << set.grasps.size() << " " << set.untested.size() << " " << set.candidates << "\n";
    for (const std::vector<Grasp>* list : {&set.grasps, &set.untested}) {
      for (const Grasp& g : *list) {
        out << g.robustness << " " << g.quality << " " << g.width << " " << g.backoff;
        for (int r = 0; r < 3; ++r) {
          for (int k = 0; k < 4; ++k) out << " " << g.T_object_tcp.matrix()(r, k);
        }
        out << "\n";
      }
    }
    if (!out) throw core::InputError(path, "cannot write the validated grasp set");
  }
  std::filesystem::rename(partial, path);
}

// A set written by write_set, or false if `path` holds none (or a broken one: it is recomputed).
bool read_set(const std::string& path, GraspSet& set) {
  std::ifstream in(path);
  std::string header, name;
  if (!std::getline(in, header) || header != kHeader || !std::getline(in, name)) return false;
  std::size_t count = 0, untested = 0;
  if (!(in >> count >> untested >> set.candidates) || count > 100000 || untested > 100000)
    return false;
  set.grasps.assign(count, Grasp{});
  set.untested.assign(untested, Grasp{});
  for (std::vector<Grasp>* list : {&set.grasps, &set.untested}) {
    for (Grasp& g : *list) {
      if (!(in >> g.robustness >> g.quality >> g.width >> g.backoff)) return false;
      for (int r = 0; r < 3; ++r) {
        for (int k = 0; k < 4; ++k) {
          if (!(in >> g.T_object_tcp.matrix()(r, k))) return false;
        }
      }
      if (!g.T_object_tcp.matrix().allFinite()) return false;
    }
  }
  return true;
}

// One trial: a fresh arm beside the object at rest, the candidate executed with the shake. Its
// outcome is counted in `outcomes` (an unreachable pre-grasp as "unreachable").
bool trial(const scenes::SceneSpec& rest, const SimRobotConfig& robot, const GraspCandidate& c,
           const Eigen::Isometry3d& T_world_estimate, const GraspConfig& grasping,
           std::map<std::string, int>& outcomes) {
  SimRobot arm(rest, robot, 0.2);
  SimRobotView view(arm);
  view.gripper().open();
  const std::optional<GraspResult> r = try_grasp(view, 1, c, T_world_estimate, grasping);
  ++outcomes[to_string(r ? r->outcome : GraspOutcome::unreachable)];
  return r && r->outcome == GraspOutcome::success;
}

}  // namespace

std::vector<Grasp> planner_grasps(const GraspSet& set) {
  std::vector<Grasp> grasps = set.grasps;
  grasps.insert(grasps.end(), set.untested.begin(), set.untested.end());
  return grasps;
}

Eigen::Isometry3d validation_offset(const GraspValidationConfig& config, int k,
                                    const Eigen::Vector3d& centre) {
  const double angle = 2.0 * M_PI * (k + 0.5) / std::max(1, config.offset_trials);
  const Eigen::Vector3d direction(std::cos(angle), std::sin(angle), 0.0);
  const Eigen::Vector3d axis = Eigen::Vector3d::UnitZ().cross(direction);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(centre + config.offset_translation * direction);
  T.rotate(Eigen::AngleAxisd(config.offset_rotation, axis));
  T.translate(-centre);
  return T;
}

GraspSet validated_grasps(const scenes::ObjectSpec& object, const GraspConfig& grasping,
                          const SimRobotConfig& robot, const GraspValidationConfig& config) {
  GraspSet set;
  const auto start = std::chrono::steady_clock::now();
  const scenes::CollisionGeometry& geometry = scenes::collision_geometry(object);
  if (!config.cache_dir.empty()) {
    // One file per object in the folder: a name's '/' (procedural/<seed>) becomes '_'.
    std::string stem = object.name;
    std::replace(stem.begin(), stem.end(), '/', '_');
    const std::string file = (std::filesystem::path(config.cache_dir) /
                              (stem + "_" + set_key(object, grasping, robot, config) + ".grasps"))
                                 .string();
    GraspSet cached;
    if (read_set(file, cached)) {
      cached.loaded = true;
      cached.file = file;
      return cached;
    }
    set.file = file;
  }

  // The sampled candidates on the surface the simulation collides.
  AntipodalConfig sampling;
  sampling.max_width = grasping.max_opening - 0.01;
  sampling.hand.max_opening = grasping.max_opening;
  const std::vector<Grasp> sampled =
      antipodal_grasps(contact_surface(geometry, sampling.samples), sampling);
  set.candidates = static_cast<int>(sampled.size());

  // The object dropped at the table centre in each drop orientation; where it comes to rest is
  // a true pose. Drops that end on the same side up are one resting pose.
  const std::vector<Eigen::Matrix3d> drops{
      Eigen::Matrix3d::Identity(),
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix(),
      Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix(),
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix(),
      Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix(),
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix()};
  std::vector<Eigen::Vector3d> ups;  // the table normal in the object frame, per resting pose
  GraspConfig trial_config = grasping;
  trial_config.shake = config.shake;
  std::vector<std::pair<Grasp, std::size_t>> kept;  // with the sampled grasp it came from
  std::vector<char> tried_grasp(sampled.size(), 0);
  const Eigen::Vector3d centre = geometry.mass.centre;
  for (int d = 0; d < std::min<int>(config.rest_drops, static_cast<int>(drops.size())); ++d) {
    scenes::SceneSpec rest;
    rest.name = "validation_" + object.name;
    scenes::PlacedObject placed;
    placed.object = object;
    placed.T_world_object = sim::nominal_target_pose(object);
    if (d > 0) {
      // Turned about the centre of mass, then raised so its lowest point is 5 mm above the table.
      Eigen::Isometry3d turned = Eigen::Isometry3d::Identity();
      turned.linear() = drops[static_cast<std::size_t>(d)];
      double lowest = std::numeric_limits<double>::infinity();
      for (const scenes::ConvexPart& part : geometry.parts) {
        for (const Eigen::Vector3d& v : part.mesh.vertices)
          lowest = std::min(lowest, (turned * (v - centre)).z());
      }
      turned.translation() = Eigen::Vector3d(0.0, 0.0, -lowest) - turned.linear() * centre;
      placed.T_world_object = turned;
    }
    placed.T_world_object.translation().z() += 0.005;
    rest.objects.push_back(placed);
    Eigen::Isometry3d T_rest;
    {
      SimRobot settling(rest, robot, config.settle);
      T_rest = settling.T_world_object(1);
    }
    // A drop that did not come to rest on the table (it fell off, or through it) is no
    // resting pose.
    const Eigen::Vector3d rested = T_rest * centre;
    if (!T_rest.matrix().allFinite() || rested.z() < 0.0 ||
        std::abs(rested.x()) > 0.5 * rest.table_size.x() ||
        std::abs(rested.y()) > 0.5 * rest.table_size.y())
      continue;
    const Eigen::Vector3d up = T_rest.linear().transpose() * Eigen::Vector3d::UnitZ();
    if (std::any_of(ups.begin(), ups.end(), [&](const Eigen::Vector3d& u) {
          return u.dot(up) > std::cos(config.distinct_rest);
        }))
      continue;
    ups.push_back(up);
    rest.objects.front().T_world_object = T_rest;

    // The sampled grasps planned at this resting pose, best first, each knowing its source.
    struct Planned {
      GraspCandidate candidate;
      std::size_t source;
    };
    std::vector<Planned> planned;
    for (std::size_t i = 0; i < sampled.size(); ++i) {
      const GraspPlan one = plan_grasps(object, {sampled[i]}, T_rest,
                                        robot.mount.T_world_base.translation(), grasping);
      for (const GraspCandidate& c : one.candidates) planned.push_back({c, i});
    }
    std::stable_sort(planned.begin(), planned.end(), [](const Planned& a, const Planned& b) {
      return a.candidate.score > b.candidate.score;
    });
    int perfect = 0, tried = 0;
    for (const Planned& p : planned) {
      if (tried >= config.candidates || perfect >= config.enough) break;
      const GraspCandidate& c = p.candidate;
      ++tried;
      ++set.executed;
      tried_grasp[p.source] = 1;
      if (!trial(rest, robot, c, T_rest, trial_config, set.outcomes)) continue;
      // Held from the true pose: the same grasp planned from poses a little off.
      int held = 1;
      for (int k = 0; k < config.offset_trials; ++k) {
        const Eigen::Isometry3d T_estimate = validation_offset(config, k, T_rest * centre) * T_rest;
        GraspCandidate off = c;
        off.T_world_tcp = T_estimate * c.grasp.T_object_tcp;
        off.T_world_pre = off.T_world_tcp;
        off.T_world_pre.translation() -= grasping.pre_grasp * off.T_world_tcp.linear().col(2);
        ++set.executed;
        held += trial(rest, robot, off, T_estimate, trial_config, set.outcomes) ? 1 : 0;
      }
      Grasp g = c.grasp;
      g.robustness = static_cast<double>(held) / (1 + config.offset_trials);
      perfect += held == 1 + config.offset_trials ? 1 : 0;
      kept.emplace_back(g, p.source);
    }
  }
  set.rests = static_cast<int>(ups.size());
  for (std::size_t i = 0; i < sampled.size(); ++i) {
    if (!tried_grasp[i]) set.untested.push_back(sampled[i]);
  }
  // Most robust first; a grasp validated at several resting poses is listed once, at its best.
  std::stable_sort(kept.begin(), kept.end(), [](const auto& a, const auto& b) {
    return a.first.robustness > b.first.robustness;
  });
  std::vector<char> listed(sampled.size(), 0);
  for (const auto& [g, source] : kept) {
    if (!listed[source]) set.grasps.push_back(g);
    listed[source] = 1;
  }
  set.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!set.file.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(config.cache_dir, ec);
    if (ec) throw core::InputError(config.cache_dir, "cannot create the grasp cache folder");
    write_set(set.file, set, object.name);
  }
  return set;
}

}  // namespace posetriage::robot::mujoco
