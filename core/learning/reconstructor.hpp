#pragma once

// The learned point-cloud reconstruction of the paper (Sec. III-C-1, its Fig. 4), without
// LibTorch in the header: FPS centres of the distorted scene cloud, kNN groups tokenised by a
// mini-PointNet with an MLP positional encoding, a transformer encoder -> tokens V; the model
// cloud encoded point-wise by a DGCNN, J proxies O picked by FPS; pair weights
// w_ij = Linear(v_i, o_j); fused tokens u_i = Linear(v_i, sum_j w_ij o_j); a transformer decoder
// -> H; a displacement d_c = Linear(p_c, h_c) per centre; every point moved by the
// inverse-distance-weighted displacement of its K nearest centres.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/learning/network.hpp"

namespace posetriage::core::learning {

/// Clouds as the reconstructor sees them: centred on the centroid of the scene cloud's N points
/// and divided by this length (m), so that displacements keep their metric meaning.
constexpr double kReconstructionScale = 0.1;
extern const char* const kReconstructionNormalisation;

/// Pairs of clouds for training: distorted scene clouds, the model cloud placed by the
/// hypothesis, and the clean cloud of the same view, all in the normalised frame.
struct CloudPairs {
  int points = 0;                          ///< N per scene / clean cloud
  int model_points = 0;                    ///< M per model cloud
  std::vector<float> scene, model, clean;  ///< [n, N, 3], [n, M, 3], [n, N, 3]
  std::int64_t size() const;
  CloudPairs subset(const std::vector<std::int64_t>& rows) const;
};

/// The reconstruction network. Architecture fields used: groups (I centres), group_size (kNN
/// group), width, depth (encoder blocks), decoder_depth, heads, knn (DGCNN on the model cloud),
/// proxies (J), propagation (K), drop_path; the input shapes come from `points`/`model_points`.
class Reconstructor {
 public:
  /// Throws core::InputError("architecture...", ...) for sizes it cannot take.
  Reconstructor(const Architecture& architecture, int points, int model_points, std::uint64_t seed);
  ~Reconstructor();
  Reconstructor(Reconstructor&&) noexcept;
  Reconstructor& operator=(Reconstructor&&) noexcept;

  /// Reconstructs n clouds: scene [n, N, 3] and model [n, M, 3], normalised -> [n, N, 3].
  std::vector<float> reconstruct(const float* scene, const float* model, std::int64_t n) const;

  /// One cloud in metres (scene frame). The network sees `network_input` (exactly N points, e.g.
  /// a farthest point sample of `scene`) and the model cloud placed in the scene frame (its first
  /// M points are used); its centre displacements move every point of `scene` (any number).
  std::vector<Eigen::Vector3d> reconstruct(
      const std::vector<Eigen::Vector3d>& scene, const std::vector<Eigen::Vector3d>& network_input,
      const std::vector<Eigen::Vector3d>& model_in_scene) const;

  int points() const;
  int model_points() const;
  std::int64_t parameters() const;
  const Architecture& architecture() const;

  /// Writes weights and `meta` (kind "reconstructor") atomically; see Network::save.
  void save(const std::string& path, const ModelMeta& meta) const;
  /// Reads a reconstructor file; throws core::InputError naming the file for anything else.
  static Reconstructor load(const std::string& path, ModelMeta* meta);

  struct Impl;
  Impl& impl() { return *impl_; }
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// The paper's propagation: point p_n moves by sum_k alpha_nk / sum_k' alpha_nk' * d_k over its
/// K nearest centres, alpha_nk = 1 / ||p_n - p_k||; a point that is a centre moves by its own d.
/// points [P, 3], centres [I, 3], displacements [I, 3] -> moved points [P, 3].
std::vector<float> propagate_displacements(const std::vector<float>& points,
                                           const std::vector<float>& centres,
                                           const std::vector<float>& displacements, int k);

/// Chamfer distance D(A -> B) + D(B -> A) (mean nearest-neighbour distances) of two clouds
/// [n, 3] and [m, 3], in their unit.
double chamfer_distance(const std::vector<float>& a, const std::vector<float>& b);

/// Trains with AdamW and cosine decay on the Chamfer distance to the clean clouds; keeps the
/// epoch with the lowest validation Chamfer (EpochReport::val_loss). Settings: epochs,
/// batch_size, learning_rate, weight_decay, seed, threads, on_batch, on_epoch, epoch_rows;
/// on_epoch is first called with epoch 0: the untrained network (the identity) on validation.
TrainResult train_reconstructor(Reconstructor& network, const CloudPairs& train,
                                const CloudPairs& validation, const TrainSettings& settings);

}  // namespace posetriage::core::learning
