// posetriage dataset check / merge.

#include <unistd.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "experiments/config/scene_config.hpp"
#include "experiments/dataset/bop_writer.hpp"
#include "experiments/dataset/dataset_check.hpp"
#include "experiments/dataset/dataset_layout.hpp"
#include "experiments/dataset/h5_file.hpp"
#include "experiments/dataset/sample_table.hpp"
#include "experiments/io/png_reader.hpp"
#include "experiments/io/sha256.hpp"

namespace posetriage::experiments::dataset {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw core::InputError(path.string(), "cannot read");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Collects problems; each names the file and what is wrong.
class Problems {
 public:
  void add(const std::string& where, const std::string& what) {
    if (count_ < kShown) list_ << "  " << where << ": " << what << "\n";
    ++count_;
  }
  int count() const { return count_; }
  void print(std::ostream& os) const {
    os << list_.str();
    if (count_ > kShown) os << "  ... and " << count_ - kShown << " more\n";
  }

 private:
  static constexpr int kShown = 25;
  int count_ = 0;
  std::ostringstream list_;
};

bool finite(const std::vector<double>& v) {
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

// obj_id -> name of every /models entry of a shard file.
std::map<int, std::string> model_names(const H5File& file) {
  std::map<int, std::string> names;
  for (const std::string& member : file.members("/models")) {
    const std::string path = "/models/" + member;
    names[static_cast<int>(file.int_attribute(path, "obj_id"))] =
        file.string_attribute(path, "name");
  }
  return names;
}

// Checks every sample of one shard file against the identity and the BOP files.
void check_shard(const DatasetLayout& layout, const json& identity, int k, const H5File& file,
                 const SampleTable& t, std::set<std::uint64_t>& seen, std::map<int, json>& scene_gt,
                 Problems& problems) {
  const std::string where = file.path();
  const int m = identity["shards"], num = identity["num_samples"], points = identity["points"];
  if (t.points != points) {
    problems.add(where, "N is " + std::to_string(t.points) + ", dataset.json says " +
                            std::to_string(points));
    return;  // the per-sample checks below index the clouds by N
  }
  for (const char* key : {"seed", "shards", "num_samples"}) {
    if (file.int_attribute("/", key) != identity[key].get<std::int64_t>())
      problems.add(where, std::string("attribute ") + key + " differs from dataset.json");
  }
  if (file.string_attribute("/", "config_hash") != identity["config_hash"].get<std::string>()) {
    problems.add(where, "config_hash differs from dataset.json");
  }
  const std::map<int, std::string> models = model_names(file);
  for (const auto& [obj_id, name] : models) {
    std::vector<std::size_t> dims;
    char path[32];
    std::snprintf(path, sizeof(path), "/models/obj_%06d", obj_id);
    const std::vector<float> p = file.read<float>(path, &dims);
    if (dims.size() != 2 || dims[1] != 3 || dims[0] < 16)
      problems.add(where, "model " + name + " is not a [P, 3] cloud");
    for (float x : p) {
      if (!std::isfinite(x)) {
        problems.add(where, "model " + name + " has non-finite points");
        break;
      }
    }
  }
  const json info = fs::exists(layout.bop() / "models" / "models_info.json")
                        ? read_json(layout.bop() / "models" / "models_info.json")
                        : json::object();
  for (std::size_t n = 0; n < t.size(); ++n) {
    const std::uint64_t i = t.sample_index[n];
    const std::string s = where + " sample " + std::to_string(i);
    if (i % static_cast<std::uint64_t>(m) != static_cast<std::uint64_t>(k) ||
        i >= static_cast<std::uint64_t>(num)) {
      problems.add(
          s, "index does not belong to shard " + std::to_string(k) + " of " + std::to_string(m));
    }
    if (!seen.insert(i).second) problems.add(s, "index appears twice");
    if (t.error_case[n] < 0 || t.error_case[n] > 3)
      problems.add(s, "error_case " + std::to_string(t.error_case[n]) + " is not 0-3");
    if (!models.count(t.object_id[n]))
      problems.add(s, "object_id " + std::to_string(t.object_id[n]) + " has no /models entry");
    if (!info.contains(std::to_string(t.object_id[n])))
      problems.add(s, "object_id has no models_info.json entry");
    for (const std::vector<float>* cloud : {&t.scene_points, &t.clean_points}) {
      for (std::size_t q = n * points * 3; q < (n + 1) * points * 3; ++q) {
        if (!std::isfinite((*cloud)[q])) {
          problems.add(s, "non-finite point");
          break;
        }
      }
    }
    for (const std::vector<double>* poses :
         {&t.T_cam_object, &t.T_cam_object_init, &t.T_cam_object_icp}) {
      Eigen::Matrix4d T;
      for (int e = 0; e < 16; ++e) T(e / 4, e % 4) = (*poses)[n * 16 + e];
      const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
      if (!T.allFinite() || (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
          std::abs(R.determinant() - 1.0) > 1e-6 ||
          (T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 0.0) {
        problems.add(s, "a pose is not a rigid transformation");
      }
    }
    const std::vector<double> scalars = {
        t.fitness_1[n],        t.fitness_2[n],      t.rmse_inlier[n], t.d_model_scene[n],
        t.d_scene_model[n],    t.chamfer[n],        t.add[n],         t.adds[n],
        t.visible_fraction[n], t.adds_hypothesis[n]};
    if (!finite(scalars)) problems.add(s, "non-finite metric");
    if (t.fitness_1[n] < 0 || t.fitness_1[n] > 1 || t.fitness_2[n] < t.fitness_1[n] - 1e-12 ||
        t.fitness_2[n] > 1) {
      problems.add(s, "fitness outside [0, 1] or F_tau2 < F_tau1");
    }
    if (t.grasp_outcome[n] < -1 || t.grasp_outcome[n] > 6)
      problems.add(s, "grasp_outcome outside -1..6");
    if (t.visible_fraction[n] < 0 || t.visible_fraction[n] > 1 || t.adds[n] < 0 ||
        t.adds_hypothesis[n] < 0 || t.add[n] < t.adds[n] - 1e-9) {
      problems.add(s, "visible_fraction outside [0, 1], a negative ADD-S or ADD < ADD-S");
    }
    // BOP cross-references: images present, gt 0 is the target at the same pose in mm.
    const int scene = t.bop_scene_id[n], im = t.bop_im_id[n];
    const fs::path folder = layout.scene(scene);
    char im_name[32];
    std::snprintf(im_name, sizeof(im_name), "%06d", im);
    // Each image is decoded whole: present, a PNG of the expected kind, the same size as the
    // others.
    const struct {
      fs::path file;
      int channels, bit_depth;
    } images[] = {{folder / "rgb" / (std::string(im_name) + ".png"), 3, 8},
                  {folder / "depth" / (std::string(im_name) + ".png"), 1, 16},
                  {folder / "mask_visib" / (std::string(im_name) + "_000000.png"), 1, 8}};
    int width = -1, height = -1;
    for (const auto& image : images) {
      if (!fs::exists(image.file)) {
        problems.add(s, "BOP file " + image.file.string() + " is missing");
        continue;
      }
      try {
        const io::PngImage png = io::read_png(image.file.string());
        if (png.channels != image.channels || png.bit_depth != image.bit_depth) {
          problems.add(image.file.string(), std::to_string(png.channels) + " channel(s) of " +
                                                std::to_string(png.bit_depth) + " bits, expected " +
                                                std::to_string(image.channels) + " of " +
                                                std::to_string(image.bit_depth));
        }
        if (width >= 0 && (png.width != width || png.height != height)) {
          problems.add(image.file.string(), "its size differs from the other images of " + s);
        }
        width = png.width;
        height = png.height;
      } catch (const core::InputError& e) {
        problems.add(s, e.what());
      }
    }
    if (!scene_gt.count(scene)) {
      scene_gt[scene] = fs::exists(folder / "scene_gt.json") ? read_json(folder / "scene_gt.json")
                                                             : json::object();
    }
    const json& gt = scene_gt[scene];
    const std::string key = std::to_string(im);
    if (!gt.contains(key) || gt[key].empty()) {
      problems.add(s, "no entry " + key + " in " + (folder / "scene_gt.json").string());
      continue;
    }
    const json& g = gt[key][0];
    if (g.value("obj_id", -1) != t.object_id[n])
      problems.add(s, "BOP obj_id differs from object_id");
    double pose_error = 0.0;
    for (int r = 0; r < 3; ++r) {
      pose_error = std::max(pose_error, std::abs(g["cam_t_m2c"][r].get<double>() -
                                                 1000.0 * t.T_cam_object[n * 16 + 4 * r + 3]));
      for (int c = 0; c < 3; ++c) {
        pose_error =
            std::max(pose_error, 1000.0 * std::abs(g["cam_R_m2c"][3 * r + c].get<double>() -
                                                   t.T_cam_object[n * 16 + 4 * r + c]));
      }
    }
    if (pose_error > 1e-6)
      problems.add(s, "BOP cam_R_m2c / cam_t_m2c (mm) differ from T_cam_object (m)");
  }
  for (std::size_t r = 0; r < t.rejected_index.size(); ++r) {
    if (!seen.insert(t.rejected_index[r]).second)
      problems.add(where, "rejected index " + std::to_string(t.rejected_index[r]) +
                              " also appears elsewhere");
    if (t.rejected_reason[r] < 1 || t.rejected_reason[r] > kRejectReasons)
      problems.add(where, "unknown reject reason");
  }
  const std::size_t expected = static_cast<std::size_t>(shard_size(num, k, m));
  if (t.size() + t.rejected_index.size() != expected) {
    problems.add(where, std::to_string(t.size() + t.rejected_index.size()) +
                            " indices accounted for, shard has " + std::to_string(expected));
  }
}

}  // namespace

int check_dataset(const std::string& dir, std::ostream& report) {
  const DatasetLayout layout{fs::path(dir)};
  if (!fs::is_directory(layout.root)) throw core::InputError(dir, "no such folder");
  if (!fs::exists(layout.identity()))
    throw core::InputError(dir, "holds no dataset.json: not a posetriage dataset");
  const json identity = read_json(layout.identity());
  Problems problems;
  if (identity.value("format", "") != kDatasetFormat ||
      identity.value("version", 0) != kDatasetVersion) {
    throw core::InputError(layout.identity().string(), "is not a posetriage dataset of version " +
                                                           std::to_string(kDatasetVersion));
  }
  try {
    const config::SceneConfig config =
        config::parse_scene_config(read_text(layout.config()), layout.config().string());
    if (config::config_hash(config) != identity["config_hash"].get<std::string>()) {
      problems.add(layout.config().string(), "its hash differs from dataset.json's config_hash");
    }
  } catch (const core::InputError& e) {
    problems.add(layout.config().string(), e.what());
  }
  const json manifest =
      fs::exists(layout.manifest()) ? read_json(layout.manifest()) : json::object();
  if (manifest.empty()) problems.add(layout.manifest().string(), "is missing");
  for (const char* f : {"camera.json", "models/models_info.json"}) {
    if (!fs::exists(layout.bop() / f)) problems.add((layout.bop() / f).string(), "is missing");
  }
  const int m = identity["shards"];
  std::set<std::uint64_t> seen;
  std::map<int, json> scene_gt;
  SampleTable all;
  std::map<int, std::string> names;
  int shards_present = 0;
  for (int k = 0; k < m; ++k) {
    const fs::path file = layout.shard_file(k, m);
    if (!fs::exists(file)) {
      problems.add(file.string(), "is missing: shard " + std::to_string(k) + " of " +
                                      std::to_string(m) + " has not finished");
      continue;
    }
    ++shards_present;
    std::string recorded;
    for (const auto& r : manifest.value("shard_files", json::array())) {
      if (r.value("shard", -1) == k) recorded = r.value("sha256", "");
    }
    if (recorded.empty())
      problems.add(layout.manifest().string(), "has no record of shard " + std::to_string(k));
    else if (recorded != io::sha256_file(file.string()))
      problems.add(file.string(), "sha256 differs from manifest.json");
    try {
      const H5File h5 = H5File::open(file.string());
      const SampleTable t = SampleTable::read(h5);
      check_shard(layout, identity, k, h5, t, seen, scene_gt, problems);
      for (const auto& [id, name] : model_names(h5)) names[id] = name;
      all.append(t);
    } catch (const core::InputError& e) {
      problems.add(file.string(), e.what());
    }
  }
  const json summary = summarise_samples(all, names);
  report << "dataset " << dir << ": " << shards_present << " of " << m << " shard(s), "
         << summary["samples"] << " samples of N = " << identity["points"] << " points, "
         << summary["rejected"] << " rejected of " << identity["num_samples"]
         << " indices\nper case: " << summary["per_case"].dump()
         << "\nper object: " << summary["per_object"].dump() << "\n";
  if (!summary["rejected_by_reason"].empty())
    report << "rejected: " << summary["rejected_by_reason"].dump() << "\n";
  // The stored plain-ICP estimates: success (ADD-S < 1 cm) and mean visible fraction per case.
  const char* case_names[] = {"none", "noise", "bad_init", "occlusion"};
  report << "plain ICP, ADD-S < 1 cm:";
  for (int c = 0; c < 4; ++c) {
    int n = 0, good = 0, graspable = 0, grasped = 0;
    double visible = 0.0;
    for (std::size_t k = 0; k < all.size(); ++k) {
      if (all.error_case[k] != c) continue;
      ++n;
      good += all.adds[k] < 0.01;
      visible += all.visible_fraction[k];
      // Grasp labels: outcomes other than "not run" and "no grasp fits the object".
      graspable += all.grasp_outcome[k] == 0 || all.grasp_outcome[k] > 1;
      grasped += all.grasp_outcome[k] == 0;
    }
    if (n == 0) continue;
    char line[160];
    std::snprintf(line, sizeof(line), " %s %.1f %% (visible %.2f", case_names[c], 100.0 * good / n,
                  visible / n);
    report << line;
    if (graspable > 0) {
      std::snprintf(line, sizeof(line), ", grasp success %.1f %% of %d",
                    100.0 * grasped / graspable, graspable);
      report << line;
    }
    report << ")";
  }
  report << "\n";
  if (problems.count() == 0) {
    report << "check passed\n";
  } else {
    report << problems.count() << " problem(s):\n";
    problems.print(report);
  }
  return problems.count();
}

void merge_datasets(const std::vector<std::string>& inputs, const std::string& out,
                    std::ostream& report) {
  if (inputs.empty()) throw core::InputError("dataset merge", "name at least one dataset folder");
  fs::path target = fs::path(out).lexically_normal();
  if (target.filename().empty()) target = target.parent_path();
  if (target.empty()) throw core::InputError("--out", "must name a folder");
  if (fs::exists(target))
    throw core::InputError(target.string(), "already exists: merge writes a new folder");
  json identity;
  std::map<int, fs::path> shard_files;
  std::map<int, std::string> shard_sha;
  for (const std::string& in : inputs) {
    const DatasetLayout layout{fs::path(in)};
    if (!fs::exists(layout.identity()))
      throw core::InputError(in, "holds no dataset.json: not a posetriage dataset");
    const json id = read_json(layout.identity());
    if (identity.is_null()) identity = id;
    if (id != identity)
      throw core::InputError(
          in, "is a different dataset from " + inputs.front() + " (dataset.json differs)");
    const int m = id["shards"];
    // Every shard taken is the one its folder's manifest records; a shard in two folders must
    // be the same file in both.
    const json manifest =
        fs::exists(layout.manifest()) ? read_json(layout.manifest()) : json::object();
    for (int k = 0; k < m; ++k) {
      const fs::path file = layout.shard_file(k, m);
      if (!fs::exists(file)) continue;
      std::string recorded;
      for (const auto& r : manifest.value("shard_files", json::array())) {
        if (r.value("shard", -1) == k) recorded = r.value("sha256", "");
      }
      if (recorded.empty())
        throw core::InputError(layout.manifest().string(),
                               "has no record of shard " + std::to_string(k));
      const std::string actual = io::sha256_file(file.string());
      if (actual != recorded)
        throw core::InputError(file.string(), "sha256 differs from " + layout.manifest().string() +
                                                  ": the shard is corrupt");
      if (shard_sha.count(k) && shard_sha[k] != actual) {
        throw core::InputError(file.string(), "conflicts with shard " + std::to_string(k) + " in " +
                                                  shard_files[k].string() +
                                                  " (different contents)");
      }
      if (!shard_files.count(k)) {
        shard_files[k] = layout.root;
        shard_sha[k] = actual;
      }
    }
  }
  const int m = identity["shards"];
  for (int k = 0; k < m; ++k) {
    if (!shard_files.count(k)) {
      throw core::InputError("dataset merge", "shard " + std::to_string(k) + " of " +
                                                  std::to_string(m) + " is in none of the folders");
    }
  }
  const fs::path partial = target.string() + ".partial-" + std::to_string(::getpid());
  const DatasetLayout result{partial};
  std::size_t merged = 0, rejected = 0;
  try {
    const DatasetLayout first{fs::path(inputs.front())};
    fs::create_directories(result.scenes());
    fs::copy_file(first.config(), result.config());
    fs::copy_file(first.readme(), result.readme());
    fs::copy_file(first.bop() / "camera.json", result.bop() / "camera.json");
    fs::copy(first.bop() / "models", result.bop() / "models", fs::copy_options::recursive);
    SampleTable all;
    std::map<int, std::string> names;
    const H5File models_source =
        H5File::open(DatasetLayout{shard_files[0]}.shard_file(0, m).string());
    for (const auto& [k, root] : shard_files) {
      const DatasetLayout layout{root};
      const H5File h5 = H5File::open(layout.shard_file(k, m).string());
      const SampleTable t = SampleTable::read(h5);
      for (const int scene : std::set<int>(t.bop_scene_id.begin(), t.bop_scene_id.end())) {
        fs::copy(layout.scene(scene), result.scene(scene), fs::copy_options::recursive);
      }
      for (const auto& [id, name] : model_names(h5)) names[id] = name;
      all.append(t);
    }
    all.sort_by_index();
    merged = all.size();
    rejected = all.rejected_index.size();
    fs::create_directories(result.shard_file(0, 1).parent_path());
    {
      H5File h5 = H5File::create(result.shard_file(0, 1).string());
      all.write(h5);
      for (const std::string& member : models_source.members("/models")) {
        const std::string path = "/models/" + member;
        std::vector<std::size_t> dims;
        const std::vector<float> points = models_source.read<float>(path, &dims);
        h5.write(path, points, dims);
        h5.set_attribute(path, "name", models_source.string_attribute(path, "name"));
        h5.set_attribute(path, "obj_id", models_source.int_attribute(path, "obj_id"));
      }
      for (const char* key : {"format", "config_hash"})
        h5.set_attribute("/", key, models_source.string_attribute("/", key));
      for (const char* key : {"version", "seed", "num_samples"})
        h5.set_attribute("/", key, models_source.int_attribute("/", key));
      h5.set_attribute("/", "shard", std::int64_t{0});
      h5.set_attribute("/", "shards", std::int64_t{1});
      h5.close();
    }
    identity["shards"] = 1;
    write_shard_record(result, 0, 1, all, names);
    write_file_atomic(result.identity().string(), identity.dump(2) + "\n");
    write_manifest(result, identity, read_text(result.config()));
    // The merged folder must pass the same check as any dataset (images decoded, poses, counts).
    std::ostringstream check_report;
    if (check_dataset(partial.string(), check_report) != 0) {
      throw core::InputError(target.string(),
                             "the merged dataset fails its check:\n" + check_report.str());
    }
    fs::rename(partial, target);
  } catch (const fs::filesystem_error& e) {
    std::error_code ec;
    fs::remove_all(partial, ec);
    throw core::InputError(target.string(), std::string("merge failed: ") + e.what());
  } catch (...) {
    std::error_code ec;
    fs::remove_all(partial, ec);
    throw;
  }
  report << "merged " << m << " shard(s) from " << inputs.size() << " folder(s) into "
         << target.string() << ": " << merged << " samples, " << rejected << " rejected indices\n";
}

}  // namespace posetriage::experiments::dataset
