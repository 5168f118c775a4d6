#include "scenes/scene_spec.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include "core/error.hpp"
#include "scenes/collision_parts.hpp"

namespace posetriage::scenes {

namespace {

std::string vec(const Eigen::VectorXd& v) { return mjcf_numbers(v); }
std::string quat(const Eigen::Matrix3d& R) { return mjcf_quat(R); }

// A MuJoCo camera at an OpenCV-convention pose: its x axis is OpenCV's x, its y is -y.
std::string camera_element(const std::string& name, const Eigen::Isometry3d& T_world_cam,
                           double fovy) {
  Eigen::VectorXd xyaxes(6);
  xyaxes << T_world_cam.linear().col(0), -T_world_cam.linear().col(1);
  return "    <camera name=\"" + name + "\" pos=\"" + vec(T_world_cam.translation()) +
         "\" xyaxes=\"" + vec(xyaxes) + "\" fovy=\"" + vec(Eigen::VectorXd::Constant(1, fovy)) +
         "\"/>\n";
}

// Points as MJCF text: x y z x y z ... (9 significant digits).
std::string points(const std::vector<Eigen::Vector3d>& vertices) {
  std::ostringstream os;
  os.precision(9);
  for (const auto& v : vertices) os << v.x() << " " << v.y() << " " << v.z() << " ";
  return os.str();
}

// A mesh asset's vertex and face attributes.
std::string inline_mesh(const core::geometry::TriangleMesh& mesh) {
  std::ostringstream face;
  for (const auto& f : mesh.triangles) face << f[0] << " " << f[1] << " " << f[2] << " ";
  return "vertex=\"" + points(mesh.vertices) + "\" face=\"" + face.str() + "\"";
}

// True if an OBJ file has faces under more than one o / g group (once per file and process).
bool multi_group_obj(const std::string& path) {
  static std::mutex mutex;
  static std::map<std::string, bool> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  const auto found = cache.find(path);
  if (found != cache.end()) return found->second;
  std::ifstream in(path);
  std::string line;
  int groups_with_faces = 0;
  bool faces_in_group = false;
  while (std::getline(in, line) && groups_with_faces < 2) {
    if (line.size() > 1 && (line[0] == 'o' || line[0] == 'g') && std::isspace(line[1])) {
      faces_in_group = false;
    } else if (line.size() > 1 && line[0] == 'f' && std::isspace(line[1]) && !faces_in_group) {
      faces_in_group = true;
      ++groups_with_faces;
    }
  }
  return cache[path] = groups_with_faces > 1;
}

}  // namespace

std::string mjcf_numbers(const Eigen::VectorXd& v) {
  std::ostringstream os;
  os.precision(9);
  for (int i = 0; i < v.size(); ++i) os << (i ? " " : "") << v[i];
  return os.str();
}

std::string mjcf_quat(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return mjcf_numbers(Eigen::Vector4d(q.w(), q.x(), q.y(), q.z()));
}

std::string body_name(int object_id) { return "object" + std::to_string(object_id); }
std::string occluder_name(int occluder_id) { return "occluder" + std::to_string(occluder_id); }

SceneMjcf build_mjcf(const SceneSpec& spec) {
  SceneMjcf out;
  std::ostringstream assets, world;
  world.precision(9);

  // Objects: free bodies; a mesh object draws its visual mesh and collides with its convex parts.
  for (const PlacedObject& placed : spec.objects) {
    const ObjectSpec& o = placed.object;
    const std::string body = body_name(placed.id);
    world << "    <body name=\"" << body << "\" pos=\"" << vec(placed.T_world_object.translation())
          << "\" quat=\"" << quat(placed.T_world_object.linear()) << "\">\n      <freejoint/>\n";
    const std::string common = "friction=\"" + vec(Eigen::Vector3d(o.friction, 0.005, 0.0001)) +
                               "\" rgba=\"" + vec(o.rgba) + "\"";
    switch (o.shape) {
      case ShapeKind::box:
        world << "      <geom name=\"" << body << "_surface\" type=\"box\" size=\""
              << vec(o.size / 2.0) << "\" mass=\"" << o.mass << "\" group=\"" << kVisualGroup
              << "\" " << common << "/>\n";
        break;
      case ShapeKind::cylinder:
        world << "      <geom name=\"" << body << "_surface\" type=\"cylinder\" size=\""
              << o.size.x() / 2.0 << " " << o.size.z() / 2.0 << "\" mass=\"" << o.mass
              << "\" group=\"" << kVisualGroup << "\" " << common << "/>\n";
        break;
      case ShapeKind::open_cylinder: {
        // Drawn as an inline mesh; MuJoCo would hull a mesh for contacts, so it collides as a
        // ring of wall boxes on a floor disc: a jaw can reach inside it and pinch the wall.
        assets << "    <mesh name=\"" << body << "_visual\" " << inline_mesh(surface_mesh(o))
               << "/>\n";
        world << "      <geom name=\"" << body << "_surface\" type=\"mesh\" mesh=\"" << body
              << "_visual\" contype=\"0\" conaffinity=\"0\" density=\"0\" group=\"" << kVisualGroup
              << "\" " << common << "/>\n";
        const OpenCanCollision walls = open_can_collision(o);
        const double floor_volume = M_PI * std::pow(walls.floor_radius, 2) * o.wall;
        const double wall_volume = 8.0 * walls.half_size.prod();
        const double density = o.mass / (floor_volume + walls.centres.size() * wall_volume);
        world << "      <geom name=\"" << body << "_collision\" type=\"cylinder\" size=\""
              << walls.floor_radius << " " << o.wall / 2.0 << "\" pos=\"0 0 " << walls.floor_z
              << "\" mass=\"" << density * floor_volume << "\" group=\"" << kCollisionGroup << "\" "
              << common << "/>\n";
        for (std::size_t k = 0; k < walls.centres.size(); ++k) {
          const Eigen::Vector3d& c = walls.centres[k];
          const Eigen::Matrix3d R =
              Eigen::AngleAxisd(std::atan2(c.y(), c.x()), Eigen::Vector3d::UnitZ())
                  .toRotationMatrix();
          world << "      <geom name=\"" << body << "_wall" << k << "\" type=\"box\" size=\""
                << vec(walls.half_size) << "\" pos=\"" << vec(c) << "\" quat=\"" << quat(R)
                << "\" mass=\"" << density * wall_volume << "\" group=\"" << kCollisionGroup
                << "\" " << common << "/>\n";
        }
        break;
      }
      case ShapeKind::mesh: {
        // Visual: the file as it is, unless it holds several groups with faces (MuJoCo 2.2.2
        // reads only the first of them): then its merged surface inline.
        if (multi_group_obj(o.visual_mesh)) {
          assets << "    <mesh name=\"" << body << "_visual\" " << inline_mesh(surface_mesh(o))
                 << "/>\n";
        } else {
          const std::string visual = body + "_visual.obj";
          out.files[visual] = o.visual_mesh;
          assets << "    <mesh name=\"" << body << "_visual\" file=\"" << visual << "\"/>\n";
        }
        world << "      <geom name=\"" << body << "_surface\" type=\"mesh\" mesh=\"" << body
              << "_visual\" contype=\"0\" conaffinity=\"0\" density=\"0\" group=\"" << kVisualGroup
              << "\" " << common << "/>\n";
        // Contacts: one mesh geom per convex part (MuJoCo collides a mesh geom's hull, so one
        // geom for a whole decomposition would be the hull of the object). Mass from the
        // catalog, centre and inertia of the union of the parts (not of each hull on its own).
        const CollisionGeometry& collision = collision_geometry(o);
        const MassDistribution& m = collision.mass;
        const Eigen::Matrix3d I = o.mass * m.inertia;
        Eigen::VectorXd full(6);
        full << I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2);
        world << "      <inertial pos=\"" << vec(m.centre) << "\" mass=\"" << o.mass
              << "\" fullinertia=\"" << vec(full) << "\"/>\n";
        for (std::size_t k = 0; k < collision.parts.size(); ++k) {
          const std::string part = body + "_collision" + std::to_string(k);
          assets << "    <mesh name=\"" << part << "\" vertex=\""
                 << points(collision.parts[k].mesh.vertices) << "\"/>\n";
          world << "      <geom name=\"" << part << "\" type=\"mesh\" mesh=\"" << part
                << "\" group=\"" << kCollisionGroup << "\" " << common << "/>\n";
        }
        break;
      }
    }
    world << "    </body>\n";
  }
  for (const Occluder& occluder : spec.occluders) {
    world << "    <geom name=\"" << occluder_name(occluder.id) << "\" type=\"box\" size=\""
          << vec(occluder.size / 2.0) << "\" pos=\"" << vec(occluder.T_world_occluder.translation())
          << "\" quat=\"" << quat(occluder.T_world_occluder.linear())
          << "\" contype=\"0\" conaffinity=\"0\" group=\"" << kOccluderGroup << "\" rgba=\""
          << vec(occluder.rgba) << "\"/>\n";
  }

  const CameraSpec& cam = spec.camera;
  Eigen::Isometry3d T_world_projector = cam.T_world_cam;
  T_world_projector.translation() += cam.T_world_cam.linear().col(0) * cam.baseline;

  // The IR pair and its dot projector share one vertical field of view from the IR focal length.
  const double ir_fovy = 2.0 * std::atan(0.5 * cam.ir_height / cam.ir_focal) * 180.0 / M_PI;
  const auto shifted = [&](double dx) {
    Eigen::Isometry3d T = cam.T_world_cam;
    T.translation() += cam.T_world_cam.linear().col(0) * dx;
    return T;
  };
  const std::string ir_cameras =
      camera_element(kIrLeftName, cam.T_world_cam, ir_fovy) +
      camera_element(kIrRightName, shifted(cam.ir_baseline), ir_fovy) +
      camera_element(kIrProjectorName, shifted(cam.ir_baseline / 2.0), ir_fovy);

  // Fixed extent 1: the near and far planes are then 0.01 m and 10 m.
  std::ostringstream xml;
  xml << "<mujoco model=\"" << spec.name << "\">\n"
      << "  <compiler angle=\"radian\"/>\n"
      // MuJoCo's friction is soft: under a steady load below the friction limit a contact still
      // creeps. A 665 g hammer held through its centre of mass turned 20-30 deg in the jaws while
      // being lifted and fell out. The no-slip pass after each step removes that creep (elliptic
      // cones with impratio 10 did less well in the grasp bench: 375 against 380 of 440).
      << "  <option timestep=\"0.002\" noslip_iterations=\"5\">\n"
      // Several contact points per convex pair (MuJoCo's default is one): a mesh resting on the
      // table or held between the pads touches along a face, not at a single point.
      << "    <flag multiccd=\"enable\"/>\n  </option>\n"
      << "  <statistic extent=\"1\" center=\"0 0 0\"/>\n"
      << "  <visual>\n    <global offwidth=\"" << std::max(cam.width, cam.ir_width)
      << "\" offheight=\"" << std::max(cam.height, cam.ir_height) << "\"/>\n"
      << "    <map znear=\"0.01\" zfar=\"10\"/>\n    <quality offsamples=\"0\" "
         "shadowsize=\"2048\"/>\n"
      << "    <headlight ambient=\"0.3 0.3 0.3\" diffuse=\"0.4 0.4 0.4\"/>\n  </visual>\n"
      << "  <asset>\n"
      << assets.str() << "  </asset>\n"
      << "  <worldbody>\n"
      << "    <light name=\"key\" pos=\"0.3 -0.3 1.5\" dir=\"-0.2 0.2 -1\" diffuse=\"0.6 0.6 "
         "0.6\"/>\n"
      << "    <geom name=\"table\" type=\"box\" size=\"" << vec(spec.table_size / 2.0)
      << "\" pos=\"0 0 " << -spec.table_size.z() / 2.0 << "\" rgba=\"0.55 0.45 0.35 1\" group=\""
      << kVisualGroup << "\"/>\n"
      << world.str() << camera_element(kCameraName, cam.T_world_cam, cam.fovy)
      << camera_element(kProjectorName, T_world_projector, cam.fovy) << ir_cameras
      << spec.extra_bodies << "  </worldbody>\n";
  if (!spec.extra_actuators.empty())
    xml << "  <actuator>\n" << spec.extra_actuators << "  </actuator>\n";
  xml << spec.extra_top << "</mujoco>\n";
  for (const auto& [name, path] : spec.extra_files) {
    if (!out.files.emplace(name, path).second) {
      throw core::InputError(path, "its name '" + name + "' is taken by another file of the scene");
    }
  }
  out.xml = xml.str();
  return out;
}

}  // namespace posetriage::scenes
