#include "core/mitigation/reconstruction.hpp"

#include <chrono>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "core/geometry/sampling.hpp"
#include "core/timing.hpp"

namespace posetriage::core::mitigation {

namespace {

// The ICP starts on one reconstruction: the round's prior first, then (with data starts) the
// model centroid on the cloud's centroid under the prior's rotation turned about the table
// normal, and the input's estimate and hypothesis.
std::vector<Eigen::Isometry3d> icp_starts(const Input& input, const ReconstructionConfig& config,
                                          const Eigen::Isometry3d& prior,
                                          const std::vector<Eigen::Vector3d>& cloud,
                                          const Eigen::Vector3d& model_centroid) {
  std::vector<Eigen::Isometry3d> starts{prior};
  if (!config.data_starts) return starts;
  for (const Eigen::Isometry3d& T :
       centroid_starts(model_centroid, cloud, prior.linear(), input.up_scene, config.yaw_starts))
    starts.push_back(T);
  // The estimate and the hypothesis, unless one is the prior (an ICP run from it is already in).
  for (const Eigen::Isometry3d& T : {input.T_scene_model, input.T_scene_model_init}) {
    if (!T.isApprox(prior, 1e-12)) starts.push_back(T);
  }
  return starts;
}

double rotation_angle(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle(); }

}  // namespace

Reconstruction::Reconstruction(std::shared_ptr<const learning::Reconstructor> network,
                               const ReconstructionConfig& config)
    : network_(std::move(network)), config_(config) {
  if (!network_)
    throw InputError("reconstruction", "needs a trained reconstructor (reconstruction.model)");
  if (config_.rounds < 1) throw InputError("reconstruction.rounds", "must be >= 1");
}

Result Reconstruction::run(const Input& input, const Budget& budget) {
  if (input.model == nullptr) throw InputError("reconstruction", "the input has no model");
  const auto start = std::chrono::steady_clock::now();
  Result r;
  r.T_scene_model = input.T_scene_model;
  r.scene = input.scene;
  const std::size_t N = static_cast<std::size_t>(network_->points()),
                    M = static_cast<std::size_t>(network_->model_points());
  const std::vector<Eigen::Vector3d>& model = input.model->points();
  const auto stop = [&](StopReason reason, const std::string& message) {
    r.stop = reason;
    r.message = message;
    r.ms = ms_since(start);
    return r;
  };
  if (input.scene.size() < N) {
    return stop(StopReason::not_applicable, "the scene cloud has " +
                                                std::to_string(input.scene.size()) +
                                                " points, the network takes " + std::to_string(N));
  }
  if (model.size() < M)
    return stop(StopReason::not_applicable,
                "the model cloud has fewer than " + std::to_string(M) + " points");

  // The network's inputs: N farthest points of the scene (the same every round) and M model
  // points (evenly strided, so the model's stored order does not matter) placed by the prior.
  std::vector<Eigen::Vector3d> sample;
  sample.reserve(N);
  for (const std::size_t i : geometry::farthest_point_sampling(input.scene.points, N))
    sample.push_back(input.scene.points[i]);
  std::vector<Eigen::Vector3d> model_sample;
  model_sample.reserve(M);
  for (std::size_t k = 0; k < M; ++k) model_sample.push_back(model[k * model.size() / M]);
  const Eigen::Vector3d model_centroid = config_.data_starts
                                             ? geometry::centroid(model)
                                             : Eigen::Vector3d::Zero();  // only data starts use it

  Eigen::Isometry3d prior = config_.start == ReconstructionStart::hypothesis
                                ? input.T_scene_model_init
                                : input.T_scene_model;
  StopReason reason = StopReason::finished;
  int rounds = 0;
  for (int round = 0; round < config_.rounds; ++round) {
    if (round > 0) {
      if (const std::optional<StopReason> spent = budget_spent(budget, r.evaluations, start)) {
        reason = *spent;
        break;
      }
    }
    auto step_start = std::chrono::steady_clock::now();
    std::vector<Eigen::Vector3d> placed;
    placed.reserve(M);
    for (const Eigen::Vector3d& p : model_sample) placed.push_back(prior * p);
    geometry::PointCloud cloud;
    cloud.points = network_->reconstruct(input.scene.points, sample, placed);
    ++r.evaluations;
    ++rounds;
    r.trace.push_back(
        {"reconstruct " + std::to_string(round + 1), 0.0, ms_since(step_start), prior});

    // ICP on the reconstruction from every start; the best by the overlap objective.
    step_start = std::chrono::steady_clock::now();
    double best = -std::numeric_limits<double>::infinity();
    registration::IcpResult best_icp;
    metrics::AlignmentMetrics best_metrics;
    for (const Eigen::Isometry3d& T :
         icp_starts(input, config_, prior, cloud.points, model_centroid)) {
      const registration::IcpResult fit = icp(*input.model, cloud, T, input.icp);
      const metrics::AlignmentMetrics m = metrics::alignment_metrics(
          input.model->tree(), cloud.points, fit.T_scene_model, input.metrics);
      const double score = overlap_score(m, model, cloud.points, fit.T_scene_model);
      if (score > best) {
        best = score;
        best_icp = fit;
        best_metrics = m;
      }
    }
    r.icp = best_icp;
    r.metrics = best_metrics;
    r.score = best;
    r.scene = std::move(cloud);
    r.trace.push_back(
        {"icp " + std::to_string(round + 1), best, ms_since(step_start), best_icp.T_scene_model});
    const Eigen::Isometry3d moved = prior.inverse() * best_icp.T_scene_model;
    prior = best_icp.T_scene_model;
    if (round > 0 && moved.translation().norm() < config_.converged_translation &&
        rotation_angle(moved.linear()) < config_.converged_rotation)
      break;
  }
  r.T_scene_model = r.icp.T_scene_model;
  if (config_.keep_better) {
    const metrics::AlignmentMetrics before = metrics::alignment_metrics(
        input.model->tree(), r.scene.points, input.T_scene_model, input.metrics);
    const double before_score = overlap_score(before, model, r.scene.points, input.T_scene_model);
    if (before_score > r.score) {
      r.T_scene_model = input.T_scene_model;
      r.metrics = before;
      r.score = before_score;
    }
  }
  r.scene.normals.clear();
  if (config_.max_scene_distance > 0.0 && r.metrics.d_scene_model > config_.max_scene_distance) {
    r.T_scene_model = input.T_scene_model;
    return stop(StopReason::failed,
                "after " + std::to_string(rounds) + " rounds the reconstruction lies " +
                    std::to_string(1000.0 * r.metrics.d_scene_model) +
                    " mm from the model on average (max_scene_distance " +
                    std::to_string(1000.0 * config_.max_scene_distance) + " mm)");
  }
  return stop(reason, "reconstructed " + std::to_string(r.scene.size()) + " points in " +
                          std::to_string(rounds) + " rounds, ICP " +
                          std::string(to_string(r.icp.status)));
}

}  // namespace posetriage::core::mitigation
