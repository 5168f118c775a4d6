#include "core/registration/model_index.hpp"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>

#include "core/geometry/point_cloud.hpp"

namespace posetriage::core::registration {

ModelIndex::ModelIndex(std::vector<Eigen::Vector3d> model_points, const ModelIndexConfig& config)
    : tree_(std::move(model_points)), blocks_(tree_.points()) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<Eigen::Vector3d>& points = tree_.points();
  assert(!points.empty() && "ModelIndex over an empty model");
  assert(config.grid_resolution > 0.0 && config.max_grid_cells > 0);
  diameter_ = geometry::point_set_diameter(points);

  // Grid over the padded bounds, coarsened until it fits the cell budget.
  const Eigen::AlignedBox3d box = geometry::bounds(points);
  const Eigen::Vector3d size = box.sizes().array() + 2.0 * config.grid_margin;
  const Eigen::Vector3d origin = box.min().array() - config.grid_margin;
  origin_ << origin.cast<float>(), 0.0f;
  resolution_ = config.grid_resolution;
  // Cell counts in floating point, so that a tiny resolution coarsens instead of overflowing.
  for (;;) {
    const Eigen::Vector3d counts = (size / resolution_).array().ceil().max(1.0);
    const double cells = counts.prod();
    if (cells <= static_cast<double>(config.max_grid_cells)) {
      dims_ = counts.cast<int>();
      break;
    }
    resolution_ *= std::cbrt(cells / static_cast<double>(config.max_grid_cells)) * 1.01;
  }
  inv_resolution_ = Eigen::Vector4f(1.0f, 1.0f, 1.0f, 0.0f) / static_cast<float>(resolution_);

  // Exact nearest model point of every lattice corner.
  const Eigen::Vector3i corners = dims_.array() + 1;
  const auto corner_id = [&](int x, int y, int z) {
    return (static_cast<std::size_t>(z) * corners.y() + y) * corners.x() + x;
  };
  std::vector<std::uint32_t> corner_nearest(static_cast<std::size_t>(corners.x()) * corners.y() *
                                            corners.z());
  for (int z = 0; z < corners.z(); ++z) {
    for (int y = 0; y < corners.y(); ++y) {
      for (int x = 0; x < corners.x(); ++x) {
        const Eigen::Vector3d p = origin + resolution_ * Eigen::Vector3d(x, y, z);
        corner_nearest[corner_id(x, y, z)] = static_cast<std::uint32_t>(tree_.nearest(p).index);
      }
    }
  }

  // Each cell's candidates: the centre's nearest point, then the corners' distinct nearest
  // points by distance to the centre, truncated to kCandidates and padded with the first.
  packed_.reserve(points.size());
  for (const auto& p : points) packed_.emplace_back(p.x(), p.y(), p.z(), 0.0);
  bricks_ = (dims_.array() + kBrickMask) / (kBrickMask + 1);
  cells_.resize(static_cast<std::size_t>(bricks_.x()) * bricks_.y() * bricks_.z()
                << (3 * kBrickBits));
  for (int z = 0; z < dims_.z(); ++z) {
    for (int y = 0; y < dims_.y(); ++y) {
      for (int x = 0; x < dims_.x(); ++x) {
        Cell& cell = cells_[cell_id(x, y, z)];
        const Eigen::Vector3d centre =
            origin + resolution_ * Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5);
        std::uint32_t ids[9];
        ids[0] = static_cast<std::uint32_t>(tree_.nearest(centre).index);
        int n = 1;
        for (int k = 0; k < 8; ++k) {
          const std::uint32_t id =
              corner_nearest[corner_id(x + (k & 1), y + ((k >> 1) & 1), z + ((k >> 2) & 1))];
          if (std::find(ids, ids + n, id) == ids + n) ids[n++] = id;
        }
        // Insertion sort of the (at most eight) corner answers by distance to the centre.
        for (int i = 2; i < n; ++i) {
          for (int j = i; j > 1 && (points[ids[j]] - centre).squaredNorm() <
                                       (points[ids[j - 1]] - centre).squaredNorm();
               --j) {
            std::swap(ids[j], ids[j - 1]);
          }
        }
        for (int k = 0; k < kCandidates; ++k) cell[k] = k < n ? ids[k] : ids[0];
      }
    }
  }
  // The local frame: centred on the bounds, so that single-precision coordinates keep their
  // resolution; and the cell index split into one table per axis (brick and in-brick bits).
  centre_ = box.center();
  local_.reserve(points.size());
  for (const auto& p : points) {
    const Eigen::Vector3d q = p - centre_;
    local_.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()),
                        static_cast<float>(q.z()), 0.0f);
  }
  for (int a = 0; a < 3; ++a) {
    axis_offset_[a].resize(static_cast<std::size_t>(dims_[a]));
    std::size_t stride = 1;  // bricks per step along this axis
    for (int b = 0; b < a; ++b) stride *= static_cast<std::size_t>(bricks_[b]);
    for (int i = 0; i < dims_[a]; ++i) {
      axis_offset_[a][static_cast<std::size_t>(i)] = static_cast<std::uint32_t>(
          ((static_cast<std::size_t>(i >> kBrickBits) * stride) << (3 * kBrickBits)) |
          (static_cast<std::size_t>(i & kBrickMask) << (a * kBrickBits)));
    }
  }
  build_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

ModelIndex::LocalGrid ModelIndex::local_grid() const {
  LocalGrid g;
  g.centre = centre_;
  g.points = local_.data()->data();
  g.cells = cells_.data();
  const Eigen::Vector3d origin = origin_.head<3>().cast<double>() - centre_;
  for (int a = 0; a < 3; ++a) {
    g.axis_offset[a] = axis_offset_[a].data();
    g.origin[a] = static_cast<float>(origin[a]);
    g.last[a] = static_cast<float>(dims_[a] - 1);
  }
  g.inv_resolution = inv_resolution_.x();
  return g;
}

}  // namespace posetriage::core::registration
