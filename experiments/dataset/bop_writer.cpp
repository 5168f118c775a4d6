#include "experiments/dataset/bop_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/geometry/point_cloud.hpp"
#include "core/geometry/sampling.hpp"
#include "experiments/dataset/dataset_layout.hpp"
#include "experiments/io/png_writer.hpp"

namespace posetriage::experiments::dataset {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr int kPngCompression =
    1;  // zlib's fastest level: PNG encoding is a large share of a sample's cost

json rotation_json(const Eigen::Matrix3d& R) {
  json r = json::array();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r.push_back(R(i, j));
  }
  return r;
}

json translation_mm(const Eigen::Vector3d& t) {
  return {1000.0 * t.x(), 1000.0 * t.y(), 1000.0 * t.z()};
}

// A 4 x 4 symmetry transformation, row-major, translation in mm (BOP's layout).
json symmetry(const Eigen::Matrix3d& R) {
  json m = json::array();
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j)
      m.push_back(i < 3 && j < 3 ? R(i, j) : (i == 3 && j == 3 ? 1.0 : 0.0));
  }
  return m;
}

// Binary PLY of the mesh scaled to millimetres.
std::string ply_mm(const core::geometry::TriangleMesh& mesh) {
  std::string out =
      "ply\nformat binary_little_endian 1.0\ncomment posetriage object model, millimetres\n";
  out += "element vertex " + std::to_string(mesh.vertices.size()) +
         "\nproperty float x\nproperty float y\nproperty float z\n";
  out += "element face " + std::to_string(mesh.triangles.size()) +
         "\nproperty list uchar int vertex_indices\nend_header\n";
  const auto put = [&out](const void* p, std::size_t n) {
    out.append(static_cast<const char*>(p), n);
  };
  for (const auto& v : mesh.vertices) {
    const float xyz[3] = {static_cast<float>(1000.0 * v.x()), static_cast<float>(1000.0 * v.y()),
                          static_cast<float>(1000.0 * v.z())};
    put(xyz, sizeof(xyz));
  }
  for (const auto& f : mesh.triangles) {
    const std::uint8_t three = 3;
    const std::int32_t idx[3] = {f.x(), f.y(), f.z()};
    put(&three, 1);
    put(idx, sizeof(idx));
  }
  return out;
}

// Largest distance between two vertices, mm: exact for up to 3,000 vertices, otherwise over the
// 3,000 vertices farthest point sampling picks (the extremes, so within a fraction of a mm).
double diameter_mm(const std::vector<Eigen::Vector3d>& vertices) {
  std::vector<Eigen::Vector3d> v = vertices;
  if (v.size() > 3000) {
    std::vector<Eigen::Vector3d> picked;
    for (std::size_t i : core::geometry::farthest_point_sampling(vertices, 3000))
      picked.push_back(vertices[i]);
    v.swap(picked);
  }
  double best = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    for (std::size_t j = i + 1; j < v.size(); ++j)
      best = std::max(best, (v[i] - v[j]).squaredNorm());
  }
  return 1000.0 * std::sqrt(best);
}

}  // namespace

void sync_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  const bool ok = fd >= 0 && ::fsync(fd) == 0;
  if (fd >= 0) ::close(fd);
  if (!ok)
    throw core::InputError(path, "cannot flush to disk: " + std::string(std::strerror(errno)));
}

void write_file_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary);
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.close();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw core::InputError(path, "cannot write (disk full or not writable?)");
    }
  }
  sync_file(tmp);
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw core::InputError(path, "cannot move into place: " + ec.message());
  }
}

void write_bop_models(const std::string& bop_dir, const std::vector<BopModel>& models) {
  const fs::path dir = fs::path(bop_dir) / "models";
  fs::create_directories(dir);
  json info = json::object();
  for (const BopModel& m : models) {
    write_file_atomic((dir / ("obj_" + number6(m.obj_id) + ".ply")).string(), ply_mm(m.mesh));
    const Eigen::AlignedBox3d box = core::geometry::bounds(m.mesh.vertices);
    json entry = {{"diameter", diameter_mm(m.mesh.vertices)}, {"min_x", 1000.0 * box.min().x()},
                  {"min_y", 1000.0 * box.min().y()},          {"min_z", 1000.0 * box.min().z()},
                  {"size_x", 1000.0 * box.sizes().x()},       {"size_y", 1000.0 * box.sizes().y()},
                  {"size_z", 1000.0 * box.sizes().z()},       {"name", m.spec->name}};
    // Symmetries of the untextured primitives (the object frame is centred, cylinder axis z).
    const Eigen::Matrix3d flip_x =
        Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const Eigen::Matrix3d flip_y =
        Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Eigen::Matrix3d flip_z =
        Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    switch (m.spec->shape) {
      case scenes::ShapeKind::box:
        entry["symmetries_discrete"] = {symmetry(flip_x), symmetry(flip_y), symmetry(flip_z)};
        break;
      case scenes::ShapeKind::cylinder:
        entry["symmetries_continuous"] = {{{"axis", {0, 0, 1}}, {"offset", {0, 0, 0}}}};
        entry["symmetries_discrete"] = {symmetry(flip_x)};
        break;
      case scenes::ShapeKind::open_cylinder:
        entry["symmetries_continuous"] = {{{"axis", {0, 0, 1}}, {"offset", {0, 0, 0}}}};
        break;
      case scenes::ShapeKind::mesh:
        break;  // textured scans: no symmetry is assumed
    }
    info[std::to_string(m.obj_id)] = entry;
  }
  write_file_atomic((dir / "models_info.json").string(), info.dump(2) + "\n");
}

void write_bop_camera(const std::string& bop_dir, const core::geometry::PinholeCamera& K,
                      double depth_scale) {
  fs::create_directories(bop_dir);
  const json camera = {{"cx", K.cx},      {"cy", K.cy}, {"depth_scale", depth_scale},
                       {"fx", K.fx},      {"fy", K.fy}, {"height", K.height},
                       {"width", K.width}};
  write_file_atomic((fs::path(bop_dir) / "camera.json").string(), camera.dump(2) + "\n");
}

struct BopSceneWriter::Json {
  json camera = json::object(), gt = json::object(), info = json::object();
};

BopSceneWriter::BopSceneWriter(std::string folder, double depth_scale,
                               const std::map<std::string, const BopModel*>& models)
    : folder_(std::move(folder)),
      depth_scale_(depth_scale),
      models_(models),
      json_(std::make_shared<Json>()) {
  for (const char* sub : {"rgb", "depth", "mask", "mask_visib"})
    fs::create_directories(fs::path(folder_) / sub);
}

void BopSceneWriter::add(int im_id, const sim::Sample& s) {
  const core::geometry::PinholeCamera& K = s.clean.camera;
  const int w = K.width, h = K.height;
  const std::size_t pixels = static_cast<std::size_t>(w) * h;
  const std::string im = number6(im_id);
  io::write_png_rgb(folder_ + "/rgb/" + im + ".png", w, h, s.clean.rgb, kPngCompression);
  std::vector<std::uint16_t> depth(pixels);
  for (std::size_t i = 0; i < pixels; ++i) {
    const double units = s.depth.depth[i] * 1000.0 / depth_scale_;
    depth[i] = std::isfinite(units) && units > 0.0
                   ? static_cast<std::uint16_t>(std::min(65535.0, std::round(units)))
                   : 0;
  }
  io::write_png_gray16(folder_ + "/depth/" + im + ".png", w, h, depth, kPngCompression);

  const Eigen::Isometry3d T_cam_world = s.T_world_cam.inverse();
  json_->camera[std::to_string(im_id)] = {{"cam_K", rotation_json(K.K())},
                                          {"depth_scale", depth_scale_},
                                          {"cam_R_w2c", rotation_json(T_cam_world.linear())},
                                          {"cam_t_w2c", translation_mm(T_cam_world.translation())}};
  json gts = json::array(), infos = json::array();
  for (std::size_t gt = 0; gt < s.spec.objects.size(); ++gt) {
    const scenes::PlacedObject& placed = s.spec.objects[gt];
    const BopModel& model = *models_.at(placed.object.name);
    const Eigen::Isometry3d& T = s.T_cam_objects[gt];
    gts.push_back({{"cam_R_m2c", rotation_json(T.linear())},
                   {"cam_t_m2c", translation_mm(T.translation())},
                   {"obj_id", model.obj_id}});
    // Masks: the whole object (occluders hidden) and its visible part, both from ideal labels.
    std::vector<std::uint8_t> full(pixels, 0), visible(pixels, 0);
    std::size_t all = 0, visib = 0, valid = 0;
    int u0 = w, v0 = h, u1 = -1, v1 = -1;
    for (std::size_t i = 0; i < pixels; ++i) {
      if (s.unoccluded_ids[i] == placed.id) {
        full[i] = 255;
        ++all;
        valid += s.depth.depth[i] > 0.0;
      }
      if (s.clean.object_id[i] == placed.id) {
        visible[i] = 255;
        ++visib;
        const int u = static_cast<int>(i % w), v = static_cast<int>(i / w);
        u0 = std::min(u0, u), v0 = std::min(v0, v), u1 = std::max(u1, u), v1 = std::max(v1, v);
      }
    }
    const std::string mask = im + "_" + number6(static_cast<int>(gt)) + ".png";
    io::write_png_gray8(folder_ + "/mask/" + mask, w, h, full, kPngCompression);
    io::write_png_gray8(folder_ + "/mask_visib/" + mask, w, h, visible, kPngCompression);
    // bbox_obj: the projected model, also beyond the image border (as BOP's renders give it).
    double pu0 = 1e18, pv0 = 1e18, pu1 = -1e18, pv1 = -1e18;
    for (const auto& p_object : model.mesh.vertices) {
      const Eigen::Vector3d p = T * p_object;
      if (!(p.z() > 1e-6)) continue;
      const double u = K.fx * p.x() / p.z() + K.cx, v = K.fy * p.y() / p.z() + K.cy;
      pu0 = std::min(pu0, u), pv0 = std::min(pv0, v), pu1 = std::max(pu1, u),
      pv1 = std::max(pv1, v);
    }
    const json bbox_obj = pu1 >= pu0 ? json{std::lround(pu0), std::lround(pv0),
                                            std::lround(pu1 - pu0) + 1, std::lround(pv1 - pv0) + 1}
                                     : json{-1, -1, -1, -1};
    const json bbox_visib = u1 >= 0 ? json{u0, v0, u1 - u0 + 1, v1 - v0 + 1} : json{-1, -1, -1, -1};
    infos.push_back(
        {{"bbox_obj", bbox_obj},
         {"bbox_visib", bbox_visib},
         {"px_count_all", all},
         {"px_count_valid", valid},
         {"px_count_visib", visib},
         {"visib_fract", all > 0 ? static_cast<double>(visib) / static_cast<double>(all) : 0.0}});
  }
  json_->gt[std::to_string(im_id)] = gts;
  json_->info[std::to_string(im_id)] = infos;
}

void BopSceneWriter::finish() {
  write_file_atomic(folder_ + "/scene_camera.json", json_->camera.dump(2) + "\n");
  write_file_atomic(folder_ + "/scene_gt.json", json_->gt.dump(2) + "\n");
  write_file_atomic(folder_ + "/scene_gt_info.json", json_->info.dump(2) + "\n");
}

}  // namespace posetriage::experiments::dataset
