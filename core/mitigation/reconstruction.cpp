#include "core/mitigation/reconstruction.hpp"

#include <chrono>

#include "core/error.hpp"
#include "core/geometry/sampling.hpp"
#include "core/timing.hpp"

namespace posetriage::core::mitigation {

namespace {}  // namespace

Reconstruction::Reconstruction(std::shared_ptr<const learning::Reconstructor> network,
                               const ReconstructionConfig& config)
    : network_(std::move(network)), config_(config) {
  if (!network_)
    throw InputError("reconstruction", "needs a trained reconstructor (reconstruction.model)");
}

Result Reconstruction::run(const Input& input,
                           const Budget& /*budget: one pass is the least it can do*/) {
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

  // The network's inputs: N farthest points of the scene, M model points (evenly strided, so the
  // model's stored order does not matter) placed by the initial hypothesis.
  auto step_start = std::chrono::steady_clock::now();
  std::vector<Eigen::Vector3d> sample;
  sample.reserve(N);
  for (const std::size_t i : farthest_point_sampling(input.scene.points, N))
    sample.push_back(input.scene.points[i]);
  std::vector<Eigen::Vector3d> placed;
  placed.reserve(M);
  for (std::size_t k = 0; k < M; ++k)
    placed.push_back(input.T_scene_model_init * model[k * model.size() / M]);
  r.scene.points = network_->reconstruct(input.scene.points, sample, placed);
  r.scene.normals.clear();
  r.evaluations = 1;
  r.trace.push_back({"reconstruct", 0.0, ms_since(step_start), input.T_scene_model});

  // ICP again, on the reconstruction.
  step_start = std::chrono::steady_clock::now();
  const Eigen::Isometry3d T_start = config_.start == ReconstructionStart::hypothesis
                                        ? input.T_scene_model_init
                                        : input.T_scene_model;
  r.icp = icp(*input.model, r.scene, T_start, input.icp);
  r.metrics =
      alignment_metrics(input.model->tree(), r.scene.points, r.icp.T_scene_model, input.metrics);
  r.score = overlap_score(r.metrics, model, r.scene.points, r.icp.T_scene_model);
  r.T_scene_model = r.icp.T_scene_model;
  if (config_.keep_better) {
    const AlignmentMetrics before =
        alignment_metrics(input.model->tree(), r.scene.points, input.T_scene_model, input.metrics);
    const double before_score = overlap_score(before, model, r.scene.points, input.T_scene_model);
    if (before_score > r.score) {
      r.T_scene_model = input.T_scene_model;
      r.metrics = before;
      r.score = before_score;
    }
  }
  r.trace.push_back({"icp", r.score, ms_since(step_start), r.T_scene_model});
  return stop(StopReason::finished, "reconstructed " + std::to_string(r.scene.size()) +
                                        " points, ICP " + std::string(to_string(r.icp.status)));
}

}  // namespace posetriage::core::mitigation
