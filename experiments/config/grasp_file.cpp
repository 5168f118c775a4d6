#include "experiments/config/grasp_file.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "experiments/config/yaml_reader.hpp"

namespace posetriage::experiments::config {

namespace {

// Three or four numbers of `key`, all finite.
Eigen::VectorXd numbers(YamlReader& r, const std::string& key, int count) {
  std::vector<double> values;
  r.read_list(key, values);
  if (static_cast<int>(values.size()) != count)
    r.fail(key, "must be a list of " + std::to_string(count) + " numbers");
  Eigen::VectorXd v(count);
  for (int i = 0; i < count; ++i) {
    if (!std::isfinite(values[static_cast<std::size_t>(i)])) r.fail(key, "must be finite");
    v[i] = values[static_cast<std::size_t>(i)];
  }
  return v;
}

}  // namespace

GraspFile read_grasp_file(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw core::InputError(path, "no such grasp file");
  GraspFile file;
  YamlReader root = YamlReader::load_file(path);
  std::string mode = "replace";
  root.read("object", file.object).read("mode", mode);
  if (mode != "replace" && mode != "first")
    root.fail("mode", "must be replace or first, got '" + mode + "'");
  file.replace = mode == "replace";
  const YAML::Node list = root.take("grasps");
  if (!list || !list.IsSequence() || list.size() == 0)
    root.fail("grasps", "must be a non-empty list of grasps");
  for (std::size_t i = 0; i < list.size(); ++i) {
    YamlReader r(list[i], path, "grasps[" + std::to_string(i) + "].");
    scenes::AnnotatedGrasp g;
    const Eigen::Vector3d t = numbers(r, "translation", 3);
    const Eigen::Vector4d q = numbers(r, "rotation_xyzw", 4);
    if (std::abs(q.norm() - 1.0) > 1e-3) r.fail("rotation_xyzw", "must be a unit quaternion");
    g.T_object_tcp.linear() =
        Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
    g.T_object_tcp.translation() = t;
    if (r.has("approach")) {
      const Eigen::Vector3d a = numbers(r, "approach", 3);
      if (!(a.norm() > 0.0) ||
          a.normalized().dot(g.T_object_tcp.linear().col(2)) < std::cos(M_PI / 36))
        r.fail("approach", "must be the TCP's z axis (the rotation's third column)");
    }
    g.width = -1.0;
    r.read("width", g.width).read("robustness", g.robustness);
    if (!(g.width > 0.0 && g.width <= 0.3)) r.fail("width", "must be in (0, 0.3] m");
    if (!(g.robustness >= 0.0 && g.robustness <= 1.0)) r.fail("robustness", "must be in [0, 1]");
    r.finish();
    file.grasps.push_back(g);
  }
  root.finish();
  return file;
}

void attach_grasp_file(const std::string& path, scenes::ObjectSpec& object) {
  const GraspFile file = read_grasp_file(path);
  if (!file.object.empty() && file.object != object.name) {
    throw core::InputError(
        path, "object: the grasps are for '" + file.object + "', not for '" + object.name + "'");
  }
  object.grasp_file = path;
  object.grasps = file.grasps;
  object.grasps_replace = file.replace;
}

void write_grasp_file(const std::string& path, const std::string& object, bool replace,
                      const std::vector<scenes::AnnotatedGrasp>& grasps) {
  std::ofstream out(path);
  out.precision(9);
  out << "# posetriage grasp file: grasps of one object in its frame, best first (name it in a\n"
         "# catalog entry as `grasps: FILE`).\n"
      << "object: " << object << "    # the catalog name\n"
      << "mode: " << (replace ? "replace" : "first")
      << "    # replace: these grasps alone; first: ahead of the sampled set\n"
      << "grasps:\n";
  for (const scenes::AnnotatedGrasp& g : grasps) {
    const Eigen::Quaterniond q(g.T_object_tcp.linear());
    const Eigen::Vector3d t = g.T_object_tcp.translation(), a = g.T_object_tcp.linear().col(2);
    out << "  - translation: [" << t.x() << ", " << t.y() << ", " << t.z()
        << "]    # m, the TCP in the object frame\n"
        << "    rotation_xyzw: [" << q.x() << ", " << q.y() << ", " << q.z() << ", " << q.w()
        << "]    # TCP axes: z along the approach, y across the jaws\n"
        << "    approach: [" << a.x() << ", " << a.y() << ", " << a.z()
        << "]    # the approach direction (the TCP's z)\n"
        << "    width: " << g.width << "    # m across the jaws\n"
        << "    robustness: " << g.robustness
        << "    # fraction of the physics trials it held in\n";
  }
  if (!out) throw core::InputError(path, "cannot write the grasp file");
}

}  // namespace posetriage::experiments::config
