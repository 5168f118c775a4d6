#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace posetriage::experiments::dataset {

class H5File;

/// Why a sample index produced no sample.
enum class RejectReason : std::int8_t {
  not_in_view = 1,       ///< the camera does not see the target
  occlusion_failed = 2,  ///< no occluder placement reached the configured visible fraction
  few_points = 3,        ///< the target crop has fewer than N measured points
  few_clean_points = 4,  ///< the crop of the ideal depth has fewer than N points
};
std::string to_string(RejectReason reason);
constexpr int kRejectReasons = 4;

/// The training samples of one chunk or shard, column by column, as they are stored under
/// /samples in the HDF5 files (layout in the dataset README the generator writes). Points are
/// float32 [n, N, 3], poses float64 [n, 4, 4] row-major.
struct SampleTable {
  int points = 0;  ///< N
  std::vector<std::uint64_t> sample_index, sample_seed;
  std::vector<std::int8_t> error_case;
  std::vector<std::int32_t> object_id;
  std::vector<float> scene_points, clean_points;
  std::vector<double> T_cam_object, T_cam_object_init, T_cam_object_icp;
  std::vector<double> fitness_1, fitness_2, rmse_inlier, d_model_scene, d_scene_model, chamfer;
  std::vector<double> add, adds, visible_fraction;
  std::vector<double> adds_hypothesis;  ///< ADD-S of the initial hypothesis itself, m
  std::vector<std::uint8_t> icp_converged;
  std::vector<std::int32_t> icp_iterations, crop_points, artifact_pixels;
  std::vector<std::int32_t> bop_scene_id, bop_im_id;
  std::vector<std::int8_t>
      grasp_outcome;               ///< -1 not run, else robot::GraspOutcome (0 success, 1 no label)
  std::vector<double> grasp_lift;  ///< m the object rose in that grasp (0 if not run)
  std::vector<std::uint64_t> rejected_index;
  std::vector<std::int8_t> rejected_reason;

  std::size_t size() const { return sample_index.size(); }
  /// Appends every row (samples and rejections) of `other`; N must match.
  void append(const SampleTable& other);
  /// Reorders samples and rejections by sample index.
  void sort_by_index();

  /// Writes the table under /samples and /rejected.
  void write(H5File& file) const;
  /// Reads a table written by write(); throws core::InputError naming the file and dataset for
  /// a missing dataset or a shape that does not fit.
  static SampleTable read(const H5File& file);
};

/// Names of the /samples datasets, with their element type and per-sample shape (after n; N is
/// written as 0 and stands for the point count). The schema `dataset check` verifies.
struct ColumnSpec {
  const char* name;
  const char* type;
  std::vector<int> shape;
};
const std::vector<ColumnSpec>& sample_columns();

}  // namespace posetriage::experiments::dataset
