#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/learning/network.hpp"
#include "core/pipeline/features.hpp"

namespace posetriage::experiments::dataset {
class H5File;
}

namespace posetriage::experiments::training {

/// The samples of one or more generated datasets, as the learned models see them.
struct LearningData {
  std::vector<std::string> dirs;  ///< the dataset folders, in --data order
  std::vector<int> dataset;       ///< per sample: index into dirs
  std::vector<std::uint64_t> sample_index;
  std::vector<std::string> object;  ///< target name
  std::vector<int> error_case;      ///< sim::ErrorCase
  std::vector<int> grasp_outcome;   ///< -1 not run, else robot::GraspOutcome
  std::vector<double> adds;         ///< m
  std::vector<float> features;      ///< [n, kDetectorFeatures]
  int points = 0;                   ///< N per cloud kept
  /// What each point of `clouds` carries; channels = attributor_channels(input) floats.
  core::pipeline::AttributorInput input = core::pipeline::AttributorInput::cloud;
  int channels = 3;
  std::vector<float> clouds;  ///< [n, N, channels] attributor inputs (empty if not loaded)
  std::vector<float> up;      ///< [n, 3] the table normal in the camera frame (with clouds)
  std::string data_hash;      ///< of the datasets' identities

  std::size_t size() const { return object.size(); }
};

// The detector's features and the attributor's cloud normalisation are the live loop's
// (core/pipeline/features.hpp): training sees what the pipeline computes.
using core::pipeline::kCloudNormalisation;
using core::pipeline::kDetectorFeatureNames;
using core::pipeline::kDetectorFeatures;
using core::pipeline::normalise_cloud;

/// Reads every shard of every folder. `cloud_points` > 0 also keeps the first cloud_points of
/// each stored scene cloud (the stored order is farthest-point order, so a prefix is itself a
/// farthest point sample) as the attributor's input of kind `input`
/// (core::pipeline::attributor_features, as the live loop; cloud_residual from the sample's stored
/// ICP pose and its object's stored model cloud). Throws core::InputError naming the file and
/// dataset for a missing folder, a missing or misshapen dataset, or non-finite values.
LearningData load_learning_data(
    const std::vector<std::string>& dirs, int cloud_points,
    core::pipeline::AttributorInput input = core::pipeline::AttributorInput::cloud);

/// Pose i of a stored column of row-major 4 x 4 matrices ([n, 16]).
Eigen::Isometry3d pose_at(const std::vector<double>& column, std::size_t i);

/// The shard files of dataset folder `dir`, sorted; appends its dataset.json to `identities`.
/// Throws core::InputError naming the folder if it is not a dataset or holds no shards.
std::vector<std::filesystem::path> dataset_shards(const std::string& dir, std::string& identities);

/// obj_id -> object name of the /models records of a shard file.
std::map<int, std::string> model_names(const dataset::H5File& file);

}  // namespace posetriage::experiments::training
