#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/learning/reconstructor.hpp"

namespace posetriage::experiments::training {

/// The (distorted, clean) cloud pairs of one or more generated datasets, as the reconstructor
/// sees them, with what the reports need to run ICP on them afterwards.
struct ReconstructionData {
  std::vector<std::string> dirs;  ///< the dataset folders, in --data order
  std::vector<int> dataset;       ///< per sample: index into dirs
  std::vector<std::uint64_t> sample_index;
  std::vector<std::string> object;   ///< target name
  std::vector<int> error_case;       ///< core::ErrorCase
  core::learning::CloudPairs pairs;  ///< normalised (core::learning::kReconstructionNormalisation)
  std::vector<float> centre;         ///< [n, 3] m: the normalisation's centre (camera frame)
  std::vector<float> full_scene;     ///< [n, stored N, 3] m, camera frame: every stored scene point
  std::vector<float> full_clean;     ///< [n, stored N, 3] m, camera frame
  int stored_points = 0;             ///< stored N
  std::vector<double> T_cam_object, T_cam_object_init, T_cam_object_icp;  ///< [n, 16] row-major
  std::vector<double> adds;  ///< m, of the stored plain-ICP estimate
  std::vector<std::vector<float>>
      model_clouds;           ///< per sample's object: the whole stored model cloud (object frame)
  std::vector<int> model_of;  ///< per sample: index into model_clouds
  std::string data_hash;

  std::size_t size() const { return object.size(); }
};

/// Reads the samples of the given error cases from every shard of every folder: the first
/// `points` of each stored scene and clean cloud (the stored order is farthest-point order) and
/// the first `model_points` of the target's model cloud placed by the sample's initial
/// hypothesis, normalised. Throws core::InputError naming the file for a missing folder, a
/// misshapen dataset, sizes larger than stored, or non-finite values.
ReconstructionData load_reconstruction_data(const std::vector<std::string>& dirs,
                                            const std::vector<int>& cases, int points,
                                            int model_points);

}  // namespace posetriage::experiments::training
