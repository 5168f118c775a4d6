#include "experiments/training/reconstruction_data.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>

#include "core/error.hpp"
#include "experiments/dataset/h5_file.hpp"
#include "experiments/dataset/sample_table.hpp"
#include "experiments/io/sha256.hpp"
#include "experiments/training/learning_data.hpp"

namespace posetriage::experiments::training {

namespace {

bool finite(const float* v, std::size_t n) {
  return std::all_of(v, v + n, [](float x) { return std::isfinite(x); });
}

}  // namespace

ReconstructionData load_reconstruction_data(const std::vector<std::string>& dirs,
                                            const std::vector<int>& cases, int points,
                                            int model_points) {
  namespace fs = std::filesystem;
  using core::learning::kReconstructionScale;
  if (dirs.empty()) throw core::InputError("--data", "name at least one dataset folder");
  if (points < 32 || model_points < 16)
    throw core::InputError("reconstruction data", "N >= 32 and M >= 16 points");
  ReconstructionData data;
  data.dirs = dirs;
  data.pairs.points = points;
  data.pairs.model_points = model_points;
  std::string identities;
  std::map<std::string, int> model_index;  // "dataset/object" -> model_clouds entry
  for (std::size_t d = 0; d < dirs.size(); ++d) {
    for (const fs::path& path : dataset_shards(dirs[d], identities)) {
      const std::string where = path.string();
      const dataset::H5File file = dataset::H5File::open(where);
      const dataset::SampleTable t = dataset::SampleTable::read(file);
      const std::map<int, std::string> names = model_names(file);
      if (points > t.points) {
        throw core::InputError(where, "holds clouds of " + std::to_string(t.points) + " points, " +
                                          std::to_string(points) + " asked for");
      }
      if (data.stored_points != 0 && data.stored_points != t.points) {
        throw core::InputError(where, "holds clouds of " + std::to_string(t.points) +
                                          " points, the datasets before " +
                                          std::to_string(data.stored_points));
      }
      data.stored_points = t.points;
      const std::size_t stored = 3 * static_cast<std::size_t>(t.points);
      for (std::size_t i = 0; i < t.size(); ++i) {
        if (std::find(cases.begin(), cases.end(), t.error_case[i]) == cases.end()) continue;
        const auto fail = [&](const std::string& what) {
          throw core::InputError(where,
                                 "sample " + std::to_string(t.sample_index[i]) + ": " + what);
        };
        const auto name = names.find(t.object_id[i]);
        if (name == names.end())
          fail("object_id " + std::to_string(t.object_id[i]) + " has no /models record");
        // The model cloud of the target, once per dataset and object.
        const std::string key = std::to_string(d) + "/" + name->second;
        auto model = model_index.find(key);
        if (model == model_index.end()) {
          char record[32];
          std::snprintf(record, sizeof(record), "/models/obj_%06d", t.object_id[i]);
          std::vector<float> cloud = file.read<float>(record);
          if (cloud.size() < 3 * static_cast<std::size_t>(model_points) || cloud.size() % 3 ||
              !finite(cloud.data(), cloud.size())) {
            fail(std::string(record) + " has fewer than " + std::to_string(model_points) +
                 " finite points");
          }
          model = model_index.emplace(key, static_cast<int>(data.model_clouds.size())).first;
          data.model_clouds.push_back(std::move(cloud));
        }
        const float* scene = t.scene_points.data() + i * stored;
        const float* clean = t.clean_points.data() + i * stored;
        if (!finite(scene, stored) || !finite(clean, stored))
          fail("scene or clean points hold a non-finite value");
        // Normalise: centre on the first N scene points, divide by the scale.
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        for (int p = 0; p < points; ++p)
          c += Eigen::Vector3d(scene[3 * p], scene[3 * p + 1], scene[3 * p + 2]);
        c /= points;
        const auto push = [&](std::vector<float>& out, const Eigen::Vector3d& p) {
          for (int k = 0; k < 3; ++k)
            out.push_back(static_cast<float>((p[k] - c[k]) / kReconstructionScale));
        };
        for (int p = 0; p < points; ++p) {
          push(data.pairs.scene, Eigen::Vector3d(scene[3 * p], scene[3 * p + 1], scene[3 * p + 2]));
          push(data.pairs.clean, Eigen::Vector3d(clean[3 * p], clean[3 * p + 1], clean[3 * p + 2]));
        }
        const Eigen::Isometry3d T_init = pose_at(t.T_cam_object_init, i);
        if (!T_init.matrix().allFinite()) fail("T_cam_object_init is not finite");
        const std::vector<float>& m = data.model_clouds[static_cast<std::size_t>(model->second)];
        for (int p = 0; p < model_points; ++p)
          push(data.pairs.model, T_init * Eigen::Vector3d(m[3 * p], m[3 * p + 1], m[3 * p + 2]));
        for (int k = 0; k < 3; ++k) data.centre.push_back(static_cast<float>(c[k]));
        data.full_scene.insert(data.full_scene.end(), scene, scene + stored);
        data.full_clean.insert(data.full_clean.end(), clean, clean + stored);
        const auto copy_pose = [i](const std::vector<double>& column, std::vector<double>& out) {
          out.insert(out.end(), column.begin() + 16 * i, column.begin() + 16 * (i + 1));
        };
        copy_pose(t.T_cam_object, data.T_cam_object);
        copy_pose(t.T_cam_object_init, data.T_cam_object_init);
        copy_pose(t.T_cam_object_icp, data.T_cam_object_icp);
        data.dataset.push_back(static_cast<int>(d));
        data.sample_index.push_back(t.sample_index[i]);
        data.object.push_back(name->second);
        data.error_case.push_back(t.error_case[i]);
        data.adds.push_back(t.adds[i]);
        data.model_of.push_back(model->second);
      }
    }
  }
  if (data.size() == 0)
    throw core::InputError("--data", "the datasets hold no samples of the cases asked for");
  data.data_hash = io::sha256_hex(identities).substr(0, 16);
  return data;
}

}  // namespace posetriage::experiments::training
