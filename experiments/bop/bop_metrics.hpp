#pragma once

// The pose metrics of a run on recorded frames: ADD and ADD-S (Hinterstoisser et al.), their AUC
// (PoseCNN's 10 cm), and BOP's MSSD and MSPD recalls (Hodan et al. 2020) with the models'
// symmetries; per object and overall, per method.

#include <Eigen/Geometry>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/geometry/camera.hpp"
#include "experiments/bop/bop_dataset.hpp"

namespace posetriage::experiments::bop {

/// The errors of one estimate against its ground truth (m; MSPD in pixels).
struct PoseErrors {
  double add = 0.0, adds = 0.0, mssd = 0.0, mspd = 0.0;
};

/// MSSD and MSPD take the minimum over the object's symmetries of the largest vertex distance
/// (3-D, or after projection with `camera`).
PoseErrors pose_errors(const BopObject& object, const core::geometry::PinholeCamera& camera,
                       const Eigen::Isometry3d& T_estimate, const Eigen::Isometry3d& T_truth);

/// BOP's recalls: the share of errors below each threshold, averaged over the thresholds
/// (MSSD: 0.05 to 0.5 of the diameter; MSPD: 5 to 50 px at 640 px image width).
double mssd_recall(const std::vector<double>& errors, const std::vector<double>& diameters);
double mspd_recall(const std::vector<double>& errors, const std::vector<double>& widths);

class MetricsTable {
 public:
  /// Adds one estimate of `method` for `object`; `width` is the image's in pixels.
  void add(const BopObject& object, const BopImage& image, int width, const std::string& method,
           const Eigen::Isometry3d& T_estimate, const Eigen::Isometry3d& T_truth);
  /// The detector's first verdict on an ICP estimate, against that estimate's ADD-S < 1 cm.
  void add_detection(bool accepted, bool icp_within_1cm);
  /// The first attribution of a rejected estimate ("accepted" when the detector took it).
  void add_attribution(const std::string& source);

  nlohmann::json json_summary() const;
  std::string markdown(const std::string& title) const;

 private:
  struct Errors {
    std::vector<double> add, adds, mssd, mspd, diameter, width;
  };
  nlohmann::json summary(const Errors& e) const;
  std::vector<std::string> methods_;                               // in the order first added
  std::map<std::string, std::map<int, Errors>> by_method_object_;  // method -> obj_id -> errors
  int detector_[2][2] = {{0, 0}, {0, 0}};                          // [accepted][icp ok]
  std::map<std::string, int> attributions_;
};

}  // namespace posetriage::experiments::bop
