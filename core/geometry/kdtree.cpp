#include "core/geometry/kdtree.hpp"

#include <nanoflann.hpp>

#include <cassert>

namespace posetriage::core::geometry {

namespace {

// nanoflann's dataset adaptor over a vector of Eigen points.
struct PointsAdaptor {
  std::vector<Eigen::Vector3d> points;

  std::size_t kdtree_get_point_count() const { return points.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t dim) const { return points[i][dim]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using Tree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointsAdaptor>,
                                        PointsAdaptor, 3, std::size_t>;

}  // namespace

struct KdTree::Impl {
  PointsAdaptor data;
  Tree tree;

  explicit Impl(std::vector<Eigen::Vector3d> points)
      : data{std::move(points)}, tree(3, data, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {}
};

KdTree::KdTree(std::vector<Eigen::Vector3d> points)
    : impl_(std::make_unique<Impl>(std::move(points))) {}
KdTree::~KdTree() = default;
KdTree::KdTree(KdTree&&) noexcept = default;
KdTree& KdTree::operator=(KdTree&&) noexcept = default;

KdTree::Neighbor KdTree::nearest(const Eigen::Vector3d& query) const {
  assert(!impl_->data.points.empty() && "nearest() on an empty kd-tree");
  Neighbor n;
  nanoflann::KNNResultSet<double, std::size_t> result(1);
  result.init(&n.index, &n.squared_distance);
  impl_->tree.findNeighbors(result, query.data(), nanoflann::SearchParams());
  return n;
}

std::vector<KdTree::Neighbor> KdTree::knn(const Eigen::Vector3d& query, std::size_t k) const {
  std::vector<std::size_t> indices(k);
  std::vector<double> sq(k);
  const std::size_t found = impl_->tree.knnSearch(query.data(), k, indices.data(), sq.data());
  std::vector<Neighbor> out(found);
  for (std::size_t i = 0; i < found; ++i) out[i] = {indices[i], sq[i]};
  return out;
}

const std::vector<Eigen::Vector3d>& KdTree::points() const { return impl_->data.points; }

}  // namespace posetriage::core::geometry
