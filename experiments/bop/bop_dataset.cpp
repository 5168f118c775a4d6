#include "experiments/bop/bop_dataset.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.hpp"
#include "core/geometry/mesh.hpp"
#include "core/geometry/point_cloud.hpp"
#include "core/geometry/sampling.hpp"
#include "core/io/ply_format.hpp"
#include "experiments/dataset/dataset_layout.hpp"
#include "experiments/io/png_reader.hpp"

namespace posetriage::experiments::bop {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// A number of a JSON list that must be finite.
double finite_at(const json& list, std::size_t k, const std::string& where) {
  if (!list.is_array() || k >= list.size() || !list[k].is_number())
    throw core::InputError(where, "expected a list of numbers");
  const double v = list[k].get<double>();
  if (!std::isfinite(v)) throw core::InputError(where, "holds a non-finite number");
  return v;
}

// A rotation from 9 row-major numbers: within 1e-3 of orthonormal with determinant +1, then
// projected onto SO(3) (files store single precision).
Eigen::Matrix3d rotation_from(const double r[9], const std::string& where) {
  Eigen::Matrix3d R;
  for (int k = 0; k < 9; ++k) R(k / 3, k % 3) = r[k];
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-3 || R.determinant() < 0.0) {
    throw core::InputError(where, "R is not a rotation matrix");
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();
}

// A pose from BOP's cam_R_m2c (row-major) and cam_t_m2c (mm).
Eigen::Isometry3d pose_from(const json& R, const json& t, const std::string& where) {
  if (!R.is_array() || R.size() != 9 || !t.is_array() || t.size() != 3) {
    throw core::InputError(where, "cam_R_m2c needs 9 numbers and cam_t_m2c 3");
  }
  double r[9];
  for (std::size_t k = 0; k < 9; ++k) r[k] = finite_at(R, k, where);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation_from(r, where);
  for (std::size_t k = 0; k < 3; ++k)
    T.translation()[static_cast<int>(k)] = finite_at(t, k, where) / 1000.0;
  return T;
}

// A whole-number image or object id from a JSON key or value.
int id_from(const std::string& text, const std::string& where) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < 0 || v > 100'000'000)
    throw core::InputError(where, "'" + text + "' is not an id");
  return static_cast<int>(v);
}

}  // namespace

BopDataset::BopDataset(const std::string& dir, const std::string& split,
                       const BopSelection& selection, int model_points)
    : root_(fs::path(dir).lexically_normal()), split_(split), model_points_(model_points) {
  if (!fs::is_directory(root_)) throw core::InputError(dir, "no such folder");
  if (!fs::is_directory(root_ / "models"))
    throw core::InputError((root_ / "models").string(), "no such folder (BOP models)");
  const fs::path split_dir = root_ / split;
  if (split.empty() || !fs::is_directory(split_dir))
    throw core::InputError(split_dir.string(), "no such folder (the split)");
  if (fs::exists(root_ / "models" / "models_info.json")) {
    const json info = dataset::read_json(root_ / "models" / "models_info.json");
    if (!info.is_object())
      throw core::InputError((root_ / "models" / "models_info.json").string(),
                             "must map obj_id to an entry");
    for (const auto& [key, entry] : info.items())
      info_[id_from(key, (root_ / "models" / "models_info.json").string())] = entry.dump();
  }
  // Scene folders are named by their 6-digit id.
  std::vector<int> scene_ids;
  for (const auto& entry : fs::directory_iterator(split_dir)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_directory() || name.size() != 6 ||
        name.find_first_not_of("0123456789") != std::string::npos)
      continue;
    const int id = std::stoi(name);
    if (selection.scenes.empty() || selection.scenes.count(id)) scene_ids.push_back(id);
  }
  std::sort(scene_ids.begin(), scene_ids.end());
  if (scene_ids.empty())
    throw core::InputError(split_dir.string(),
                           "holds no scene folder (000000, 000001, ...) selected");
  for (const int scene_id : scene_ids) {
    const fs::path scene_dir = split_dir / dataset::number6(scene_id);
    const fs::path camera_file = scene_dir / "scene_camera.json";
    if (!fs::exists(camera_file)) throw core::InputError(camera_file.string(), "is missing");
    const json cameras = dataset::read_json(camera_file);
    const fs::path gt_file = scene_dir / "scene_gt.json",
                   info_file = scene_dir / "scene_gt_info.json";
    const json gt = fs::exists(gt_file) ? dataset::read_json(gt_file) : json::object();
    const json gt_info = fs::exists(info_file) ? dataset::read_json(info_file) : json::object();
    has_truth_ = has_truth_ || fs::exists(gt_file);
    if (!cameras.is_object() || !gt.is_object() || !gt_info.is_object()) {
      throw core::InputError(
          scene_dir.string(),
          "scene_camera.json, scene_gt.json and scene_gt_info.json map image ids");
    }
    for (const auto& [key, value] : gt.items()) {
      if (!cameras.contains(key))
        throw core::InputError(camera_file.string(),
                               "has no entry for image " + key + " of scene_gt.json");
      (void)value;
    }
    std::vector<BopImage> scene_images;
    for (const auto& [key, cam] : cameras.items()) {
      BopImage image;
      image.scene_id = scene_id;
      image.im_id = id_from(key, camera_file.string());
      image.scene_dir = scene_dir;
      const std::string where = camera_file.string() + " [" + key + "]";
      if (!cam.is_object() || !cam.contains("cam_K") || !cam["cam_K"].is_array() ||
          cam["cam_K"].size() != 9) {
        throw core::InputError(where, "needs cam_K (9 numbers)");
      }
      image.camera.fx = finite_at(cam["cam_K"], 0, where);
      image.camera.cx = finite_at(cam["cam_K"], 2, where);
      image.camera.fy = finite_at(cam["cam_K"], 4, where);
      image.camera.cy = finite_at(cam["cam_K"], 5, where);
      image.depth_scale = cam.contains("depth_scale")
                              ? finite_at(json::array({cam["depth_scale"]}), 0, where)
                              : 1.0;
      if (!(image.camera.fx > 0.0 && image.camera.fy > 0.0 && image.depth_scale > 0.0)) {
        throw core::InputError(where, "fx, fy and depth_scale must be > 0");
      }
      image.depth_file = scene_dir / "depth" / (dataset::number6(image.im_id) + ".png");
      if (!fs::exists(image.depth_file))
        throw core::InputError(image.depth_file.string(), "is missing");
      if (gt.contains(key)) {
        const json& list = gt[key];
        if (!list.is_array())
          throw core::InputError(gt_file.string() + " [" + key + "]", "must be a list");
        for (std::size_t k = 0; k < list.size(); ++k) {
          const std::string w = gt_file.string() + " [" + key + "][" + std::to_string(k) + "]";
          if (!list[k].is_object() || !list[k].contains("obj_id") ||
              !list[k]["obj_id"].is_number_integer()) {
            throw core::InputError(w, "needs obj_id, cam_R_m2c and cam_t_m2c");
          }
          BopGroundTruth t;
          t.gt_index = static_cast<int>(k);
          t.obj_id = list[k]["obj_id"].get<int>();
          t.T_cam_object =
              pose_from(list[k].value("cam_R_m2c", json()), list[k].value("cam_t_m2c", json()), w);
          if (gt_info.contains(key) && gt_info[key].is_array() && k < gt_info[key].size() &&
              gt_info[key][k].is_object()) {
            t.visible_fraction = gt_info[key][k].value("visib_fract", -1.0);
          }
          if (selection.objects.empty() || selection.objects.count(t.obj_id))
            image.truth.push_back(t);
        }
      }
      scene_images.push_back(image);
    }
    std::sort(scene_images.begin(), scene_images.end(),
              [](const BopImage& a, const BopImage& b) { return a.im_id < b.im_id; });
    images_.insert(images_.end(), scene_images.begin(), scene_images.end());
  }
}

std::string BopDataset::name() const { return root_.filename().string(); }

const BopObject& BopDataset::object(int obj_id) {
  const auto found = objects_.find(obj_id);
  if (found != objects_.end()) return found->second;
  const fs::path file = root_ / "models" / ("obj_" + dataset::number6(obj_id) + ".ply");
  if (!fs::exists(file))
    throw core::InputError(file.string(),
                           "is missing: obj_id " + std::to_string(obj_id) + " has no model");
  core::io::PlyContents ply = core::io::read_ply(file.string());
  BopObject o;
  o.obj_id = obj_id;
  for (Eigen::Vector3d& v : ply.vertices) {
    if (!v.allFinite()) throw core::InputError(file.string(), "has a NaN or infinite vertex");
    v /= 1000.0;  // BOP models are in millimetres
  }
  if (ply.vertices.size() < 3) throw core::InputError(file.string(), "has fewer than 3 vertices");
  o.vertices = ply.vertices;
  o.is_mesh = !ply.triangles.empty();
  if (o.is_mesh) {
    const core::geometry::TriangleMesh mesh{ply.vertices, ply.triangles};
    if (!(mesh.area() > 0.0)) throw core::InputError(file.string(), "mesh has zero surface area");
    o.points =
        core::geometry::sample_surface(mesh, static_cast<std::size_t>(model_points_), 1).points;
  } else if (static_cast<int>(ply.vertices.size()) > model_points_) {
    for (const std::size_t i : core::geometry::farthest_point_sampling(
             ply.vertices, static_cast<std::size_t>(model_points_))) {
      o.points.push_back(ply.vertices[i]);
    }
  } else {
    o.points = ply.vertices;
  }
  const Eigen::AlignedBox3d box = core::geometry::bounds(o.vertices);
  o.centre = box.center();
  o.symmetries.push_back(Eigen::Isometry3d::Identity());
  const std::string info_where =
      (root_ / "models" / "models_info.json").string() + " [" + std::to_string(obj_id) + "]";
  const json info = info_.count(obj_id) ? json::parse(info_[obj_id]) : json::object();
  if (info.contains("diameter")) {
    o.diameter = finite_at(json::array({info["diameter"]}), 0, info_where) / 1000.0;
  } else {
    o.diameter = box.sizes().norm();  // the box diagonal bounds the diameter from above
  }
  if (!(o.diameter > 0.0)) throw core::InputError(info_where, "diameter must be > 0");
  // Discrete symmetries (4 x 4 row-major, t in mm), then each continuous axis in steps that move
  // no point by more than 1 % of the diameter (bop_toolkit's default).
  std::vector<Eigen::Isometry3d> discrete{Eigen::Isometry3d::Identity()};
  for (const json& m : info.value("symmetries_discrete", json::array())) {
    if (!m.is_array() || m.size() != 16)
      throw core::InputError(info_where, "a discrete symmetry needs 16 numbers");
    double r[9];
    Eigen::Isometry3d S = Eigen::Isometry3d::Identity();
    for (int k = 0; k < 9; ++k)
      r[k] = finite_at(m, static_cast<std::size_t>(4 * (k / 3) + k % 3), info_where);
    S.linear() = rotation_from(r, info_where);
    for (int k = 0; k < 3; ++k)
      S.translation()[k] = finite_at(m, static_cast<std::size_t>(4 * k + 3), info_where) / 1000.0;
    discrete.push_back(S);
  }
  std::vector<Eigen::Isometry3d> continuous{Eigen::Isometry3d::Identity()};
  for (const json& c : info.value("symmetries_continuous", json::array())) {
    if (!c.is_object() || !c.contains("axis"))
      throw core::InputError(info_where, "a continuous symmetry needs an axis");
    Eigen::Vector3d axis(finite_at(c["axis"], 0, info_where), finite_at(c["axis"], 1, info_where),
                         finite_at(c["axis"], 2, info_where));
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();
    if (c.contains("offset")) {
      offset = Eigen::Vector3d(finite_at(c["offset"], 0, info_where),
                               finite_at(c["offset"], 1, info_where),
                               finite_at(c["offset"], 2, info_where)) /
               1000.0;
    }
    if (axis.norm() < 1e-9)
      throw core::InputError(info_where, "a continuous symmetry's axis must not be zero");
    axis.normalize();
    double radius = 0.0;
    for (const Eigen::Vector3d& v : o.vertices)
      radius = std::max(radius, (v - offset).cross(axis).norm());
    const int steps = std::max(
        1, std::min(3600, static_cast<int>(std::ceil(2.0 * M_PI * radius / (0.01 * o.diameter)))));
    for (int k = 1; k < steps; ++k) {
      Eigen::Isometry3d S = Eigen::Isometry3d::Identity();
      S.linear() = Eigen::AngleAxisd(2.0 * M_PI * k / steps, axis).toRotationMatrix();
      S.translation() = offset - S.linear() * offset;
      continuous.push_back(S);
    }
  }
  o.symmetries.clear();
  for (const Eigen::Isometry3d& d : discrete) {
    for (const Eigen::Isometry3d& c : continuous) o.symmetries.push_back(c * d);
  }
  return objects_.emplace(obj_id, std::move(o)).first->second;
}

core::geometry::DepthImage BopDataset::depth(const BopImage& image) const {
  const io::PngImage png = io::read_png(image.depth_file.string());
  if (png.bit_depth != 16 || png.channels != 1) {
    throw core::InputError(image.depth_file.string(), "is not a 16-bit single-channel depth PNG (" +
                                                          std::to_string(png.channels) +
                                                          " channel(s) of " +
                                                          std::to_string(png.bit_depth) + " bits)");
  }
  core::geometry::DepthImage d;
  d.width = png.width;
  d.height = png.height;
  d.depth.resize(png.data16.size());
  const double to_metres = image.depth_scale / 1000.0;  // value x depth_scale = mm
  for (std::size_t i = 0; i < d.depth.size(); ++i)
    d.depth[i] = static_cast<float>(png.data16[i] * to_metres);
  return d;
}

std::vector<std::uint8_t> BopDataset::visible_mask(const BopImage& image, int gt_index, int width,
                                                   int height) const {
  const fs::path file = image.scene_dir / "mask_visib" /
                        (dataset::number6(image.im_id) + "_" + dataset::number6(gt_index) + ".png");
  if (!fs::exists(file))
    throw core::InputError(file.string(), "is missing (--crop mask needs mask_visib)");
  const io::PngImage png = io::read_png(file.string());
  if (png.width != width || png.height != height || png.bit_depth != 8 || png.channels != 1) {
    throw core::InputError(file.string(),
                           "is not an 8-bit single-channel mask of the depth image's size");
  }
  std::vector<std::uint8_t> mask(png.data8.size());
  for (std::size_t i = 0; i < mask.size(); ++i) mask[i] = png.data8[i] != 0;
  return mask;
}

std::vector<BopEstimate> read_bop_results(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw core::InputError(path, "cannot be read");
  std::string line;
  if (!std::getline(in, line))
    throw core::InputError(path,
                           "is empty (expected the header scene_id,im_id,obj_id,score,R,t,time)");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != "scene_id,im_id,obj_id,score,R,t,time") {
    throw core::InputError(
        path, "line 1: expected the header scene_id,im_id,obj_id,score,R,t,time, got '" +
                  line.substr(0, 80) + "'");
  }
  std::vector<BopEstimate> out;
  for (int number = 2; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::string where = path + ": line " + std::to_string(number);
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    if (cells.size() != 7)
      throw core::InputError(where, "expected 7 columns, got " + std::to_string(cells.size()));
    auto numbers = [&](const std::string& cell, std::size_t count, const char* column) {
      std::vector<double> v;
      std::stringstream words(cell);
      for (std::string w; words >> w;) {
        char* end = nullptr;
        const double x = std::strtod(w.c_str(), &end);
        if (*end != '\0' || !std::isfinite(x))
          throw core::InputError(
              where, std::string(column) + ": '" + w.substr(0, 30) + "' is not a finite number");
        v.push_back(x);
      }
      if (v.size() != count)
        throw core::InputError(
            where, std::string(column) + " needs " + std::to_string(count) + " numbers");
      return v;
    };
    BopEstimate e;
    e.scene_id = id_from(cells[0], where + " (scene_id)");
    e.im_id = id_from(cells[1], where + " (im_id)");
    e.obj_id = id_from(cells[2], where + " (obj_id)");
    e.score = numbers(cells[3], 1, "score")[0];
    const std::vector<double> R = numbers(cells[4], 9, "R"), t = numbers(cells[5], 3, "t");
    e.T_cam_object.linear() = rotation_from(R.data(), where);
    e.T_cam_object.translation() = Eigen::Vector3d(t[0], t[1], t[2]) / 1000.0;
    e.time = numbers(cells[6], 1, "time")[0];
    out.push_back(e);
  }
  return out;
}

std::string bop_results_csv(const std::vector<BopEstimate>& estimates) {
  std::string out = "scene_id,im_id,obj_id,score,R,t,time\n";
  char cell[64];
  for (const BopEstimate& e : estimates) {
    out += std::to_string(e.scene_id) + "," + std::to_string(e.im_id) + "," +
           std::to_string(e.obj_id) + ",";
    std::snprintf(cell, sizeof(cell), "%.6f", e.score);
    out += std::string(cell) + ",";
    for (int k = 0; k < 9; ++k) {
      std::snprintf(cell, sizeof(cell), "%.9g", e.T_cam_object.linear()(k / 3, k % 3));
      out += std::string(k ? " " : "") + cell;
    }
    out += ",";
    for (int k = 0; k < 3; ++k) {
      std::snprintf(cell, sizeof(cell), "%.6f", 1000.0 * e.T_cam_object.translation()[k]);
      out += std::string(k ? " " : "") + cell;
    }
    std::snprintf(cell, sizeof(cell), ",%.6f\n", e.time);
    out += cell;
  }
  return out;
}

}  // namespace posetriage::experiments::bop
