#pragma once

// Reading a dataset in the BOP layout (Hodan et al., bop.felk.cvut.cz): object models, and per
// split the scenes' cameras, depth images, ground truth and visible masks. Every file is checked
// where it is read; a bad one is a core::InputError naming it.

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/geometry/camera.hpp"

namespace posetriage::experiments::bop {

/// One object model, in metres.
struct BopObject {
  int obj_id = 0;
  std::vector<Eigen::Vector3d> vertices;  ///< the model's vertices (or points), for MSSD / MSPD
  std::vector<Eigen::Vector3d> points;    ///< the model cloud P_M for ICP and ADD(-S)
  bool is_mesh = false;                   ///< a mesh (sampled) rather than a point cloud
  double diameter = 0.0;                  ///< m, from models_info.json (else the vertices')
  /// Symmetry transformations (identity first), continuous ones discretised (BOP's step).
  std::vector<Eigen::Isometry3d> symmetries;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< bounding-box centre, model frame
};

/// One annotated object instance of an image.
struct BopGroundTruth {
  int gt_index = 0;  ///< position in scene_gt.json's list (the mask's _XXXXXX suffix)
  int obj_id = 0;
  Eigen::Isometry3d T_cam_object = Eigen::Isometry3d::Identity();
  double visible_fraction = -1.0;  ///< scene_gt_info.json's visib_fract, -1 if absent
};

/// One image of a scene.
struct BopImage {
  int scene_id = 0;
  int im_id = 0;
  core::geometry::PinholeCamera camera;
  double depth_scale = 1.0;  ///< mm per depth unit
  std::filesystem::path depth_file;
  std::filesystem::path scene_dir;
  std::vector<BopGroundTruth> truth;  ///< empty without scene_gt.json
};

/// Which part of a split to read.
struct BopSelection {
  std::set<int> scenes;   ///< empty: all
  std::set<int> objects;  ///< empty: all
};

class BopDataset {
 public:
  /// Opens DIR/models and DIR/SPLIT, reading every scene's scene_camera.json and, where present,
  /// scene_gt.json and scene_gt_info.json. Models are read when first asked for.
  BopDataset(const std::string& dir, const std::string& split, const BopSelection& selection,
             int model_points);

  const std::vector<BopImage>& images() const { return images_; }
  bool has_truth() const { return has_truth_; }
  /// The model of `obj_id` (models/obj_XXXXXX.ply, millimetres). Throws if it has none.
  const BopObject& object(int obj_id);
  /// The depth image in metres (0: no measurement). Throws if it is not a 16-bit gray PNG.
  core::geometry::DepthImage depth(const BopImage& image) const;
  /// mask_visib/IMAGE_GTINDEX.png as 0/1 per pixel, the depth's size. Throws if missing.
  std::vector<std::uint8_t> visible_mask(const BopImage& image, int gt_index, int width,
                                         int height) const;
  /// The dataset's folder name ("ycbv").
  std::string name() const;

 private:
  std::filesystem::path root_;
  std::string split_;
  int model_points_;
  bool has_truth_ = false;
  std::vector<BopImage> images_;
  std::map<int, BopObject> objects_;
  std::map<int, std::string> info_;  // obj_id -> its models_info.json entry (JSON text)
};

/// Reads a BOP results CSV (scene_id,im_id,obj_id,score,R,t,time; R row-major, t in mm).
struct BopEstimate {
  int scene_id = 0, im_id = 0, obj_id = 0;
  double score = 1.0;
  Eigen::Isometry3d T_cam_object = Eigen::Isometry3d::Identity();  ///< m
  double time = -1.0;                                              ///< s per image, -1 if unknown
};

/// Throws core::InputError naming the file and line for a wrong header, a wrong column count, a
/// number that does not parse or is not finite, or R that is not a rotation.
std::vector<BopEstimate> read_bop_results(const std::string& path);

/// Writes estimates in the same format (loadable by bop_toolkit's inout.load_bop_results).
std::string bop_results_csv(const std::vector<BopEstimate>& estimates);

}  // namespace posetriage::experiments::bop
