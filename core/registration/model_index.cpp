#include "core/registration/model_index.hpp"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>

#include "core/geometry/point_cloud.hpp"

namespace posetriage::core {

ModelIndex::ModelIndex(std::vector<Eigen::Vector3d> model_points, const ModelIndexConfig& config)
    : tree_(std::move(model_points)) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<Eigen::Vector3d>& points = tree_.points();
  assert(!points.empty() && "ModelIndex over an empty model");
  assert(config.grid_resolution > 0.0 && config.max_grid_cells > 0);

  // Grid over the padded bounds, coarsened until it fits the cell budget.
  const Eigen::AlignedBox3d box = bounds(points);
  const Eigen::Vector3d size = box.sizes().array() + 2.0 * config.grid_margin;
  origin_ = box.min().array() - config.grid_margin;
  resolution_ = config.grid_resolution;
  for (;;) {
    dims_ = (size / resolution_).array().ceil().cast<int>().max(1);
    const double cells = static_cast<double>(dims_.x()) * dims_.y() * dims_.z();
    if (cells <= static_cast<double>(config.max_grid_cells)) break;
    resolution_ *= std::cbrt(cells / static_cast<double>(config.max_grid_cells)) * 1.01;
  }
  inv_resolution_ = 1.0 / resolution_;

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
        const Eigen::Vector3d p = origin_ + resolution_ * Eigen::Vector3d(x, y, z);
        corner_nearest[corner_id(x, y, z)] = static_cast<std::uint32_t>(tree_.nearest(p).index);
      }
    }
  }

  // Each cell's candidates: the distinct nearest points of its corners and of its centre.
  const std::size_t cell_count = static_cast<std::size_t>(dims_.x()) * dims_.y() * dims_.z();
  offsets_.reserve(cell_count + 1);
  candidates_.reserve(cell_count * 3);
  offsets_.push_back(0);
  for (int z = 0; z < dims_.z(); ++z) {
    for (int y = 0; y < dims_.y(); ++y) {
      for (int x = 0; x < dims_.x(); ++x) {
        std::uint32_t ids[9];
        int n = 0;
        const auto add = [&](std::uint32_t id) {
          if (std::find(ids, ids + n, id) == ids + n) ids[n++] = id;
        };
        for (int k = 0; k < 8; ++k) {
          add(corner_nearest[corner_id(x + (k & 1), y + ((k >> 1) & 1), z + ((k >> 2) & 1))]);
        }
        const Eigen::Vector3d centre = origin_ + resolution_ * Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5);
        add(static_cast<std::uint32_t>(tree_.nearest(centre).index));
        for (int i = 0; i < n; ++i) {
          const Eigen::Vector3f p = points[ids[i]].cast<float>();
          candidates_.push_back({p.x(), p.y(), p.z(), ids[i]});
        }
        offsets_.push_back(static_cast<std::uint32_t>(candidates_.size()));
      }
    }
  }
  build_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace posetriage::core
