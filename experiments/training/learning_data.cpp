#include "experiments/training/learning_data.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.hpp"
#include "core/geometry/diameter.hpp"
#include "core/geometry/kdtree.hpp"
#include "experiments/dataset/dataset_layout.hpp"
#include "experiments/dataset/h5_file.hpp"
#include "experiments/dataset/sample_table.hpp"
#include "experiments/io/sha256.hpp"

namespace posetriage::experiments::training {

namespace {

// The world's z axis in the camera frame of BOP image `im_id` of scene `scene_id` (the third
// column of cam_R_w2c), read once per scene file.
class UpVectors {
 public:
  explicit UpVectors(std::filesystem::path dir) : dir_(std::move(dir)) {}
  Eigen::Vector3d operator()(int scene_id, int im_id) {
    const std::filesystem::path path =
        dir_ / "bop" / "train" / dataset::number6(scene_id) / "scene_camera.json";
    if (path != current_) {
      std::ifstream in(path);
      if (!in) throw core::InputError(path.string(), "cannot be read (the sample's camera)");
      try {
        cameras_ = nlohmann::json::parse(in);
      } catch (const nlohmann::json::exception& e) {
        throw core::InputError(path.string(), std::string("does not parse: ") + e.what());
      }
      current_ = path;
    }
    const auto camera = cameras_.find(std::to_string(im_id));
    if (camera == cameras_.end() || !camera->contains("cam_R_w2c") ||
        (*camera)["cam_R_w2c"].size() != 9) {
      throw core::InputError(path.string(), "has no cam_R_w2c for image " + std::to_string(im_id));
    }
    const auto& R = (*camera)["cam_R_w2c"];
    return Eigen::Vector3d(R[2].get<double>(), R[5].get<double>(), R[8].get<double>()).normalized();
  }

 private:
  std::filesystem::path dir_, current_;
  nlohmann::json cameras_;
};

// A stored model cloud P_M (/models/obj_XXXXXX, object frame) as the residual channel uses it.
struct StoredModel {
  std::unique_ptr<core::geometry::KdTree> tree;
  double diameter = 0.0;  // m
};

// The model of `object_id` (named `name`) from `file`, read the first time the object is seen.
template <typename Fail>
const StoredModel& stored_model(std::map<std::string, StoredModel>& models,
                                const dataset::H5File& file, int object_id, const std::string& name,
                                const Fail& fail) {
  const auto known = models.find(name);
  if (known != models.end()) return known->second;
  char record[32];
  std::snprintf(record, sizeof(record), "/models/obj_%06d", object_id);
  const std::vector<float> cloud = file.read<float>(record);
  std::vector<Eigen::Vector3d> points;
  for (std::size_t p = 0; p + 2 < cloud.size(); p += 3) {
    points.emplace_back(cloud[p], cloud[p + 1], cloud[p + 2]);
    if (!points.back().allFinite()) fail(std::string(record) + " holds a non-finite value");
  }
  if (cloud.size() % 3 != 0 || points.size() < 2)
    fail(std::string(record) + " is not a model cloud of at least 2 points [M, 3]");
  StoredModel m;
  m.diameter = core::geometry::point_set_diameter(points);
  if (!(m.diameter > 0.0)) fail(std::string(record) + ": the model cloud has no extent");
  m.tree = std::make_unique<core::geometry::KdTree>(std::move(points));
  return models.emplace(name, std::move(m)).first->second;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

Eigen::Isometry3d pose_at(const std::vector<double>& column, std::size_t i) {
  Eigen::Isometry3d T;
  T.matrix() =
      Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(column.data() + 16 * i);
  return T;
}

std::vector<std::filesystem::path> dataset_shards(const std::string& dir_name,
                                                  std::string& identities) {
  namespace fs = std::filesystem;
  const fs::path dir(dir_name);
  if (!fs::is_regular_file(dir / "dataset.json")) {
    throw core::InputError(dir_name,
                           "is not a dataset folder (no dataset.json; see posetriage generate)");
  }
  identities += read_text(dir / "dataset.json");
  std::vector<fs::path> shards;
  if (fs::is_directory(dir / "samples")) {
    for (const auto& e : fs::directory_iterator(dir / "samples")) {
      if (e.path().extension() == ".h5") shards.push_back(e.path());
    }
  }
  std::sort(shards.begin(), shards.end());
  if (shards.empty()) throw core::InputError(dir_name, "holds no samples/*.h5 files");
  return shards;
}

std::map<int, std::string> model_names(const dataset::H5File& file) {
  std::map<int, std::string> names;
  for (const std::string& m : file.members("/models")) {
    const std::string record = "/models/" + m;
    names[static_cast<int>(file.int_attribute(record, "obj_id"))] =
        file.string_attribute(record, "name");
  }
  return names;
}

LearningData load_learning_data(const std::vector<std::string>& dirs, int cloud_points,
                                core::pipeline::AttributorInput input) {
  namespace fs = std::filesystem;
  namespace pl = core::pipeline;
  if (dirs.empty()) throw core::InputError("--data", "name at least one dataset folder");
  LearningData data;
  data.dirs = dirs;
  data.points = cloud_points;
  data.input = input;
  data.channels = pl::attributor_channels(input);
  const bool residual = cloud_points > 0 && input == pl::AttributorInput::cloud_residual;
  std::string identities;
  for (std::size_t d = 0; d < dirs.size(); ++d) {
    const fs::path dir(dirs[d]);
    const std::vector<fs::path> shards = dataset_shards(dirs[d], identities);
    UpVectors up(dir);
    // The model clouds of this dataset's objects, read once each (their diameters for the
    // detector's relative features; the clouds for cloud_residual).
    std::map<std::string, StoredModel> models;
    for (const fs::path& path : shards) {
      const std::string where = path.string();
      const dataset::H5File file = dataset::H5File::open(where);
      const dataset::SampleTable t = dataset::SampleTable::read(file);
      const std::map<int, std::string> names = model_names(file);
      if (cloud_points > t.points) {
        throw core::InputError(where, "holds clouds of " + std::to_string(t.points) + " points, " +
                                          std::to_string(cloud_points) + " asked for");
      }
      for (std::size_t i = 0; i < t.size(); ++i) {
        const auto fail = [&](const std::string& what) {
          throw core::InputError(where,
                                 "sample " + std::to_string(t.sample_index[i]) + ": " + what);
        };
        const auto name = names.find(t.object_id[i]);
        if (name == names.end())
          fail("object_id " + std::to_string(t.object_id[i]) + " has no /models record");
        core::metrics::AlignmentMetrics metrics;
        metrics.fitness_1 = t.fitness_1[i];
        metrics.fitness_2 = t.fitness_2[i];
        metrics.rmse_inlier = t.rmse_inlier[i];
        metrics.d_model_scene = t.d_model_scene[i];
        metrics.d_scene_model = t.d_scene_model[i];
        const StoredModel& model = stored_model(models, file, t.object_id[i], name->second, fail);
        const core::pipeline::DetectorFeatures f =
            core::pipeline::detector_features(metrics, pose_at(t.T_cam_object_icp, i),
                                              pose_at(t.T_cam_object_init, i), model.diameter);
        for (int k = 0; k < kDetectorFeatures; ++k) {
          if (!std::isfinite(f[static_cast<std::size_t>(k)]))
            fail(std::string(kDetectorFeatureNames[static_cast<std::size_t>(k)]) +
                 " is not finite");
        }
        if (!std::isfinite(t.adds[i])) fail("adds is not finite");
        if (t.error_case[i] < 0 || t.error_case[i] > 3)
          fail("error_case " + std::to_string(t.error_case[i]) + " is not 0-3");
        if (cloud_points > 0) {
          const float* src = t.scene_points.data() + i * static_cast<std::size_t>(t.points) * 3;
          std::vector<Eigen::Vector3d> ordered;
          for (int p = 0; p < cloud_points; ++p) {
            const Eigen::Vector3d v(src[3 * p], src[3 * p + 1], src[3 * p + 2]);
            if (!v.allFinite()) fail("scene_points hold a non-finite value");
            ordered.push_back(v);
          }
          pl::ModelPlacement placement;
          if (residual) {
            // The model cloud placed at the sample's ICP estimate, as the live loop judges it.
            placement.model = model.tree.get();
            placement.diameter = model.diameter;
            placement.T_scene_model = pose_at(t.T_cam_object_icp, i);
            if (!placement.T_scene_model.matrix().allFinite())
              fail("T_cam_object_icp is not finite");
          }
          const std::vector<float> x =
              pl::attributor_features(ordered, input, residual ? &placement : nullptr);
          data.clouds.insert(data.clouds.end(), x.begin(), x.end());
          const Eigen::Vector3d u = up(t.bop_scene_id[i], t.bop_im_id[i]);
          if (!u.allFinite()) fail("its camera rotation is not finite");
          for (int k = 0; k < 3; ++k) data.up.push_back(static_cast<float>(u[k]));
        }
        data.dataset.push_back(static_cast<int>(d));
        data.sample_index.push_back(t.sample_index[i]);
        data.object.push_back(name->second);
        data.error_case.push_back(t.error_case[i]);
        data.grasp_outcome.push_back(t.grasp_outcome[i]);
        data.adds.push_back(t.adds[i]);
        data.features.insert(data.features.end(), f.begin(), f.end());
      }
    }
  }
  if (data.size() == 0) throw core::InputError("--data", "the datasets hold no samples");
  data.data_hash = io::sha256_hex(identities).substr(0, 16);
  return data;
}

}  // namespace posetriage::experiments::training
