#include "experiments/bop/bop_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/metrics/pose_error.hpp"

namespace posetriage::experiments::bop {

namespace {

// Per object at most this many vertices (farthest points keep the extremes that decide a
// maximum distance), so that MSSD over hundreds of symmetries stays cheap.
constexpr std::size_t kMaxVertices = 1000;

const std::vector<Eigen::Vector3d>& evaluation_vertices(const BopObject& object) {
  static std::map<const BopObject*, std::vector<Eigen::Vector3d>> cache;
  auto& v = cache[&object];
  if (v.empty()) {
    if (object.vertices.size() <= kMaxVertices) {
      v = object.vertices;
    } else {
      const std::size_t step = object.vertices.size() / kMaxVertices + 1;
      for (std::size_t i = 0; i < object.vertices.size(); i += step)
        v.push_back(object.vertices[i]);
    }
  }
  return v;
}

double mean(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

}  // namespace

PoseErrors pose_errors(const BopObject& object, const core::geometry::PinholeCamera& camera,
                       const Eigen::Isometry3d& T_estimate, const Eigen::Isometry3d& T_truth) {
  PoseErrors e;
  e.add = core::metrics::add_error(object.points, T_estimate, T_truth);
  e.adds = core::metrics::adds_error(object.points, T_estimate, T_truth);
  const std::vector<Eigen::Vector3d>& vertices = evaluation_vertices(object);
  std::vector<Eigen::Vector3d> estimated(vertices.size());
  for (std::size_t i = 0; i < vertices.size(); ++i) estimated[i] = T_estimate * vertices[i];
  const auto project = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector2d(camera.fx * p.x() / p.z() + camera.cx,
                           camera.fy * p.y() / p.z() + camera.cy);
  };
  e.mssd = e.mspd = std::numeric_limits<double>::infinity();
  for (const Eigen::Isometry3d& S : object.symmetries) {
    const Eigen::Isometry3d T = T_truth * S;
    double worst3 = 0.0, worst2 = 0.0;
    for (std::size_t i = 0; i < vertices.size(); ++i) {
      const Eigen::Vector3d truth = T * vertices[i];
      worst3 = std::max(worst3, (estimated[i] - truth).norm());
      // Points behind the camera have no projection: they count as far off.
      const double d2 = estimated[i].z() > 1e-6 && truth.z() > 1e-6
                            ? (project(estimated[i]) - project(truth)).norm()
                            : std::numeric_limits<double>::infinity();
      worst2 = std::max(worst2, d2);
    }
    e.mssd = std::min(e.mssd, worst3);
    e.mspd = std::min(e.mspd, worst2);
  }
  return e;
}

double mssd_recall(const std::vector<double>& errors, const std::vector<double>& diameters) {
  if (errors.empty()) return 0.0;
  double sum = 0.0;
  for (int k = 1; k <= 10; ++k) {
    std::size_t ok = 0;
    for (std::size_t i = 0; i < errors.size(); ++i) ok += errors[i] < 0.05 * k * diameters[i];
    sum += static_cast<double>(ok) / static_cast<double>(errors.size());
  }
  return sum / 10.0;
}

double mspd_recall(const std::vector<double>& errors, const std::vector<double>& widths) {
  if (errors.empty()) return 0.0;
  double sum = 0.0;
  for (int k = 1; k <= 10; ++k) {
    std::size_t ok = 0;
    for (std::size_t i = 0; i < errors.size(); ++i) ok += errors[i] < 5.0 * k * widths[i] / 640.0;
    sum += static_cast<double>(ok) / static_cast<double>(errors.size());
  }
  return sum / 10.0;
}

void MetricsTable::add(const BopObject& object, const BopImage& image, int width,
                       const std::string& method, const Eigen::Isometry3d& T_estimate,
                       const Eigen::Isometry3d& T_truth) {
  if (std::find(methods_.begin(), methods_.end(), method) == methods_.end())
    methods_.push_back(method);
  const PoseErrors p = pose_errors(object, image.camera, T_estimate, T_truth);
  Errors& e = by_method_object_[method][object.obj_id];
  e.add.push_back(p.add);
  e.adds.push_back(p.adds);
  e.mssd.push_back(p.mssd);
  e.mspd.push_back(p.mspd);
  e.diameter.push_back(object.diameter);
  e.width.push_back(width);
}

void MetricsTable::add_detection(bool accepted, bool icp_within_1cm) {
  ++detector_[accepted][icp_within_1cm];
}

void MetricsTable::add_attribution(const std::string& source) { ++attributions_[source]; }

nlohmann::json MetricsTable::summary(const Errors& e) const {
  const auto below = [](const std::vector<double>& v, const std::vector<double>& limit,
                        double scale) {
    std::size_t ok = 0;
    for (std::size_t i = 0; i < v.size(); ++i)
      ok += v[i] < scale * (limit.empty() ? 1.0 : limit[i]);
    return v.empty() ? 0.0 : static_cast<double>(ok) / static_cast<double>(v.size());
  };
  return {{"n", e.adds.size()},
          {"add_1cm", below(e.add, {}, 0.01)},
          {"add_10pct", below(e.add, e.diameter, 0.1)},
          {"adds_1cm", below(e.adds, {}, 0.01)},
          {"adds_10pct", below(e.adds, e.diameter, 0.1)},
          {"adds_auc", core::metrics::error_auc(e.adds, 0.1)},
          {"mssd_recall", mssd_recall(e.mssd, e.diameter)},
          {"mspd_recall", mspd_recall(e.mspd, e.width)},
          {"adds_mean_mm", 1000.0 * mean(e.adds)}};
}

nlohmann::json MetricsTable::json_summary() const {
  nlohmann::json out = nlohmann::json::object();
  for (const std::string& method : methods_) {
    Errors all;
    nlohmann::json per_object = nlohmann::json::object();
    for (const auto& [obj_id, e] : by_method_object_.at(method)) {
      per_object[std::to_string(obj_id)] = summary(e);
      for (auto [to, from] : {std::pair{&all.add, &e.add},
                              {&all.adds, &e.adds},
                              {&all.mssd, &e.mssd},
                              {&all.mspd, &e.mspd},
                              {&all.diameter, &e.diameter},
                              {&all.width, &e.width}}) {
        to->insert(to->end(), from->begin(), from->end());
      }
    }
    out["methods"][method] = {{"overall", summary(all)}, {"per_object", per_object}};
  }
  out["detector"] = {{"accepted_good", detector_[1][1]},
                     {"accepted_bad", detector_[1][0]},
                     {"rejected_good", detector_[0][1]},
                     {"rejected_bad", detector_[0][0]}};
  out["attributions"] = attributions_;
  return out;
}

std::string MetricsTable::markdown(const std::string& title) const {
  const nlohmann::json j = json_summary();
  std::string md = title;
  char row[320];
  const auto line = [&](const std::string& method, const std::string& object,
                        const nlohmann::json& s) {
    std::snprintf(row, sizeof(row),
                  "| %s | %s | %d | %.1f %% | %.1f %% | %.1f %% | %.1f %% | %.3f | %.3f | %.3f |\n",
                  method.c_str(), object.c_str(), s["n"].get<int>(),
                  100 * s["add_1cm"].get<double>(), 100 * s["add_10pct"].get<double>(),
                  100 * s["adds_1cm"].get<double>(), 100 * s["adds_10pct"].get<double>(),
                  s["adds_auc"].get<double>(), s["mssd_recall"].get<double>(),
                  s["mspd_recall"].get<double>());
    md += row;
  };
  md +=
      "| method | object | n | ADD < 1 cm | ADD < 0.1 d | ADD-S < 1 cm | ADD-S < 0.1 d | ADD-S AUC "
      "| MSSD recall | MSPD recall |\n"
      "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const std::string& method : methods_) line(method, "all", j["methods"][method]["overall"]);
  md +=
      "\nPer object:\n\n| method | object | n | ADD < 1 cm | ADD < 0.1 d | ADD-S < 1 cm | ADD-S < "
      "0.1 d | ADD-S AUC | MSSD recall | MSPD recall |\n"
      "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const std::string& method : methods_) {
    for (const auto& [obj, s] : j["methods"][method]["per_object"].items())
      line(method, "obj_" + obj, s);
  }
  const auto& d = j["detector"];
  if (d["accepted_good"].get<int>() + d["accepted_bad"].get<int>() + d["rejected_good"].get<int>() +
          d["rejected_bad"].get<int>() >
      0) {
    md +=
        "\nDetector on the ICP estimates (against ADD-S < 1 cm):\n\n| | ICP within 1 cm | ICP "
        "beyond |\n| --- | --- | --- |\n";
    md += "| accepted | " + std::to_string(d["accepted_good"].get<int>()) + " | " +
          std::to_string(d["accepted_bad"].get<int>()) + " |\n";
    md += "| rejected | " + std::to_string(d["rejected_good"].get<int>()) + " | " +
          std::to_string(d["rejected_bad"].get<int>()) + " |\n";
    md += "\nFirst attribution: " + j["attributions"].dump() + "\n";
  }
  return md;
}

}  // namespace posetriage::experiments::bop
