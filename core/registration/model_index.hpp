#pragma once

#include <Eigen/Core>
#include <Eigen/StdVector>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/geometry/diameter.hpp"
#include "core/geometry/kdtree.hpp"
#include "core/geometry/point_blocks.hpp"

namespace posetriage::core::registration {

/// How the per-object nearest-point structure is laid out.
struct ModelIndexConfig {
  double grid_resolution = 0.003;  ///< m, edge of a lookup cell
  double grid_margin = 0.03;       ///< m, how far the grid reaches beyond the model's bounds
  std::size_t max_grid_cells = 4'000'000;  ///< resolution is coarsened to stay below this
};

/// Everything ICP needs about one object model, built once before any scene is seen and shared
/// (read-only) by every registration of that object, across frames and threads.
///
/// Nearest-model-point queries run in constant time. A dense grid covers the model's bounds
/// plus a margin; each cell keeps up to four candidates: the exact nearest model point of its
/// centre, then those of its eight corners (closest to the centre first). A query takes the
/// closest of its cell's four. Voronoi regions are convex, so a cell whose corners share one
/// nearest point lies inside that point's region and the answer is exact; elsewhere it is exact
/// for about 98 % of queries near the surface (measured in tests against brute force) and
/// never farther than one cell diagonal beyond the true nearest distance (the centre's nearest
/// point is always kept). Queries outside the grid use the closest boundary cell. blocks() and
/// tree() answer exactly where that matters (metrics).
class ModelIndex {
 public:
  static constexpr int kCandidates = 4;
  using Cell = std::array<std::uint32_t, kCandidates>;

  ModelIndex(std::vector<Eigen::Vector3d> model_points, const ModelIndexConfig& config = {});

  struct Match {
    std::uint32_t index = 0;
    double squared_distance = 0.0;                    ///< m^2 (single-precision arithmetic)
    Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< the model point (float-rounded, m)
  };

  /// The nearest model point (see the class comment) to `q_model`, a point in the model frame.
  Match nearest(const Eigen::Vector3d& q_model) const {
    return nearest(Eigen::Vector4f(static_cast<float>(q_model.x()), static_cast<float>(q_model.y()),
                                   static_cast<float>(q_model.z()), 0.0f));
  }

  /// The same for a query packed as single-precision x, y, z, 0 (the hot path of ICP).
  Match nearest(const Eigen::Vector4f& q) const {
    // Fixed-length, branch-free scan: short lists are padded with their first entry.
    const Cell& cell = cells_[cell_of(q)];
    std::uint32_t best = cell[0];
    float best_sq = (packed_[best] - q).squaredNorm();
    for (int k = 1; k < kCandidates; ++k) {
      const float sq = (packed_[cell[k]] - q).squaredNorm();
      best = sq < best_sq ? cell[k] : best;
      best_sq = sq < best_sq ? sq : best_sq;
    }
    const Eigen::Vector4f& p = packed_[best];
    return {best, best_sq, Eigen::Vector3d(p.x(), p.y(), p.z())};
  }

  const std::vector<Eigen::Vector3d>& points() const { return tree_.points(); }
  /// The model cloud's diameter, geometry::point_set_diameter of points() (m), computed at
  /// construction.
  double diameter() const { return diameter_; }
  /// Exact kd-tree over the model points.
  const geometry::KdTree& tree() const { return tree_; }
  /// Exact nearest-point search over the model points, for the alignment metrics.
  const geometry::PointBlocks& blocks() const { return blocks_; }

  /// The grid as ICP's correspondence pass reads it, in the model's local frame: the model frame
  /// shifted by `centre` (single precision stays accurate near the object). The cell of a local
  /// point q is axis_offset[0][ix] + axis_offset[1][iy] + axis_offset[2][iz] with
  /// i = clamp((q - origin) * inv_resolution, 0, dims - 1), truncated.
  struct LocalGrid {
    Eigen::Vector3d centre;  ///< model frame, m: origin of the local frame
    const float* points;     ///< x, y, z, 0 per model point, local frame, m (16-byte aligned)
    const Cell* cells;       ///< candidates per cell
    const std::uint32_t* axis_offset[3];  ///< per axis: its share of the cell index
    float origin[3];                      ///< grid corner, local frame, m
    float inv_resolution;                 ///< 1 / m
    float last[3];                        ///< dims - 1 per axis, as floats
  };
  LocalGrid local_grid() const;
  /// Wall time spent building the index, ms.
  double build_ms() const { return build_ms_; }
  double resolution() const { return resolution_; }
  std::size_t cell_count() const {
    return static_cast<std::size_t>(dims_.x()) * dims_.y() * dims_.z();
  }

 private:
  // Cells are stored in bricks of 8 x 8 x 8 (8 KiB), so that a neighbourhood of space is a
  // neighbourhood of memory and queries along a surface stay within few pages.
  static constexpr int kBrickBits = 3;
  static constexpr int kBrickMask = (1 << kBrickBits) - 1;

  std::size_t cell_id(int x, int y, int z) const {
    const std::size_t brick =
        (static_cast<std::size_t>(z >> kBrickBits) * bricks_.y() + (y >> kBrickBits)) *
            bricks_.x() +
        (x >> kBrickBits);
    return (brick << (3 * kBrickBits)) |
           static_cast<std::size_t>((((z & kBrickMask) << kBrickBits) | (y & kBrickMask))
                                        << kBrickBits |
                                    (x & kBrickMask));
  }

  // The grid cell of q (clamped into the grid).
  std::size_t cell_of(const Eigen::Vector4f& q) const {
    const Eigen::Vector4f f = (q - origin_).cwiseProduct(inv_resolution_);
    // Clamp in floating point first: casting an out-of-range value to int is undefined.
    const auto clamp = [](float v, int n) {
      return v < static_cast<float>(n) ? (v > 0.0f ? static_cast<int>(v) : 0) : n - 1;
    };
    return cell_id(clamp(f.x(), dims_.x()), clamp(f.y(), dims_.y()), clamp(f.z(), dims_.z()));
  }

  geometry::KdTree tree_;
  geometry::PointBlocks blocks_;
  std::vector<Cell> cells_;
  // The model points as packed floats (w = 0), small enough to stay in cache.
  std::vector<Eigen::Vector4f, Eigen::aligned_allocator<Eigen::Vector4f>> packed_;
  Eigen::Vector4f origin_ = Eigen::Vector4f::Zero();  // grid corner (x, y, z, 0), m
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();    // cells per axis
  Eigen::Vector3i bricks_ = Eigen::Vector3i::Zero();  // bricks per axis
  double resolution_ = 0.0;
  Eigen::Vector4f inv_resolution_ = Eigen::Vector4f::Zero();  // 1 / resolution (w = 0)
  double build_ms_ = 0.0;
  double diameter_ = 0.0;  // m
  // The local frame of local_grid().
  Eigen::Vector3d centre_ = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector4f, Eigen::aligned_allocator<Eigen::Vector4f>> local_;
  std::vector<std::uint32_t> axis_offset_[3];
};

}  // namespace posetriage::core::registration
