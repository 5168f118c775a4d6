#include "core/geometry/sampling.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <set>

#include "core/geometry/region_crop.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::core::geometry {
namespace {

// Pearson's chi-square statistic of observed counts against expected probabilities.
double chi_square(const std::vector<double>& observed, const std::vector<double>& probability) {
  double total = 0.0;
  for (double o : observed) total += o;
  double chi2 = 0.0;
  for (std::size_t i = 0; i < observed.size(); ++i) {
    const double expected = total * probability[i];
    chi2 += (observed[i] - expected) * (observed[i] - expected) / expected;
  }
  return chi2;
}

TEST(SurfaceSampling, FacesReceivePointsInProportionToArea) {
  // A box with three different face areas; two triangles per face, so per-triangle sampling
  // would give every face the same share and fail.
  const Eigen::Vector3d e(0.06, 0.158, 0.21);
  const TriangleMesh box = make_box(e);
  const double areas[3] = {e.y() * e.z(), e.x() * e.z(), e.x() * e.y()};  // faces normal to x, y, z
  const double total = 2.0 * (areas[0] + areas[1] + areas[2]);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const PointCloud cloud = sample_surface(box, 20000, seed);
    ASSERT_TRUE(cloud.has_normals());
    std::vector<double> counts(6, 0.0);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Eigen::Vector3d& n = cloud.normals[i];
      int axis;
      n.cwiseAbs().maxCoeff(&axis);
      counts[2 * axis + (n[axis] > 0 ? 1 : 0)] += 1.0;
      // Every point lies on the face its normal names.
      EXPECT_NEAR(std::abs(cloud.points[i][axis]), e[axis] / 2, 1e-12);
    }
    std::vector<double> p;
    for (int axis = 0; axis < 3; ++axis) p.insert(p.end(), 2, areas[axis] / total);
    // 5 degrees of freedom, p = 0.001.
    EXPECT_LT(chi_square(counts, p), 20.52) << "seed " << seed;
  }
}

TEST(SurfaceSampling, UniformWithinATriangle) {
  // The four midpoint sub-triangles of one triangle have equal areas: equal shares expected.
  TriangleMesh tri;
  tri.vertices = {{0, 0, 0}, {1, 0, 0}, {0.2, 0.7, 0}};
  tri.triangles = {{0, 1, 2}};
  const PointCloud cloud = sample_surface(tri, 40000, 7);
  const Eigen::Vector2d a(0, 0), b(1, 0), c(0.2, 0.7);
  std::vector<double> counts(4, 0.0);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p3 : cloud.points) {
    // Barycentric coordinates; the corner sub-triangles are where one coordinate exceeds 1/2.
    const Eigen::Vector2d p = p3.head<2>();
    Eigen::Matrix2d M;
    M << b - a, c - a;
    const Eigen::Vector2d uv = M.inverse() * (p - a);
    const double w[3] = {1 - uv.x() - uv.y(), uv.x(), uv.y()};
    int bin = 3;
    for (int k = 0; k < 3; ++k) {
      if (w[k] > 0.5) bin = k;
      ASSERT_GE(w[k], -1e-12);
    }
    counts[bin] += 1.0;
    mean += p3;
  }
  EXPECT_LT(chi_square(counts, {0.25, 0.25, 0.25, 0.25}), 16.27);  // 3 dof, p = 0.001
  // The mean converges to the centroid (sigma of the mean is about 0.0015 here).
  mean /= static_cast<double>(cloud.size());
  EXPECT_LT((mean - Eigen::Vector3d(0.4, 0.7 / 3, 0)).norm(), 0.01);
}

TEST(SurfaceSampling, SameSeedSamePoints) {
  const TriangleMesh can = make_cylinder(0.05, 0.1);
  const PointCloud a = sample_surface(can, 500, 42), b = sample_surface(can, 500, 42);
  const PointCloud c = sample_surface(can, 500, 43);
  ASSERT_EQ(a.size(), 500u);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a.points[i], b.points[i]);
  EXPECT_NE(a.points[0], c.points[0]);
}

double min_pair_distance(const std::vector<Eigen::Vector3d>& points) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (std::size_t j = i + 1; j < points.size(); ++j)
      best = std::min(best, (points[i] - points[j]).norm());
  }
  return best;
}

TEST(FarthestPointSampling, SpreadsPointsAndCoversTheSet) {
  const PointCloud cloud = sample_surface(make_box({0.06, 0.158, 0.21}), 3000, 5);
  for (std::size_t k : {16u, 64u, 256u}) {
    const std::vector<std::size_t> idx = farthest_point_sampling(cloud.points, k);
    ASSERT_EQ(idx.size(), k);
    ASSERT_EQ(std::set<std::size_t>(idx.begin(), idx.end()).size(), k) << "indices repeat";
    std::vector<Eigen::Vector3d> chosen;
    for (std::size_t i : idx) chosen.push_back(cloud.points[i]);
    const double separation = min_pair_distance(chosen);
    // Covering radius: the farthest any point is from the chosen set. FPS guarantees the chosen
    // points are at least that far apart.
    double covering = 0.0;
    for (const auto& p : cloud.points) {
      double d = std::numeric_limits<double>::infinity();
      for (const auto& c : chosen) d = std::min(d, (p - c).norm());
      covering = std::max(covering, d);
    }
    EXPECT_GE(separation, covering - 1e-12) << k;
    // And far better separated than the first k points of a random sample.
    const std::vector<Eigen::Vector3d> random(cloud.points.begin(), cloud.points.begin() + k);
    EXPECT_GT(separation, 2.0 * min_pair_distance(random)) << k;
  }
}

TEST(FarthestPointSampling, KnownAnswerOnALine) {
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i <= 10; ++i) line.emplace_back(i, 0, 0);
  const std::vector<std::size_t> idx = farthest_point_sampling(line, 3, 0);
  EXPECT_EQ(idx, (std::vector<std::size_t>{0, 10, 5}));
  EXPECT_EQ(farthest_point_sampling(line, 50).size(), line.size());
  EXPECT_TRUE(farthest_point_sampling({}, 5).empty());
}

// The plain O(n k) algorithm with the documented arithmetic: float32 squared distances of
// coordinates relative to the first point, ties to the lowest index.
std::vector<std::size_t> plain_fps(const std::vector<Eigen::Vector3d>& points, std::size_t count,
                                   std::size_t first) {
  const std::size_t n = points.size();
  std::vector<float> x(n), y(n), z(n), nearest(n, std::numeric_limits<float>::infinity());
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = points[i] - points[first];
    x[i] = static_cast<float>(p.x()), y[i] = static_cast<float>(p.y()),
    z[i] = static_cast<float>(p.z());
  }
  std::vector<std::size_t> chosen;
  std::size_t next = first;
  while (chosen.size() < std::min(count, n)) {
    chosen.push_back(next);
    const float cx = x[next], cy = y[next], cz = z[next];
    float best = -1.0f;
    for (std::size_t i = 0; i < n; ++i) {
      const float dx = x[i] - cx, dy = y[i] - cy, dz = z[i] - cz;
      nearest[i] = std::min(nearest[i], (dx * dx + dy * dy) + dz * dz);
      if (nearest[i] > best) best = nearest[i], next = i;
    }
  }
  return chosen;
}

TEST(FarthestPointSampling, EqualsThePlainAlgorithmIncludingTies) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  for (int trial = 0; trial < 12; ++trial) {
    std::vector<Eigen::Vector3d> points;
    const std::size_t n = 50 + 400 * static_cast<std::size_t>(trial);
    for (std::size_t i = 0; i < n; ++i) {
      if (trial % 3 == 0) {
        // A coarse lattice: many equal distances, so the tie rule decides.
        points.emplace_back(0.01 * static_cast<int>(rng() % 12), 0.01 * static_cast<int>(rng() % 7),
                            0.02 * static_cast<int>(rng() % 3));
      } else {
        points.emplace_back(u(rng), u(rng), 0.3 * u(rng));
      }
    }
    const std::size_t first = rng() % n;
    for (const std::size_t count : {std::size_t{1}, n / 7, n / 2, n}) {
      const std::vector<std::size_t> expected = plain_fps(points, count, first);
      EXPECT_EQ(farthest_point_sampling(points, count, first), expected)
          << "trial " << trial << ", " << count << " of " << n;
      // 4 points at a time (SSE2), 8 (AVX2) and 16 (AVX-512) where this processor has them.
      for (const int lanes : {4, 8}) {
        EXPECT_EQ(farthest_point_sampling(points, count, first, lanes), expected)
            << "trial " << trial << ", " << count << " of " << n << ", " << lanes << " lanes";
      }
    }
  }
}

TEST(FarthestPointSampling, PointsThatAreNotFiniteStayInTheirCells) {
  // NaN and infinite coordinates must not index outside the sort's cells (the sanitize job
  // would see it): the call returns `count` indices of the cloud.
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 300; ++i) points.emplace_back(0.001 * i, 0.002 * (i % 17), 0.5);
  points[5].x() = std::numeric_limits<double>::quiet_NaN();
  points[9].y() = std::numeric_limits<double>::infinity();
  points[11].z() = -std::numeric_limits<double>::infinity();
  for (const int lanes : {4, 8, 16}) {
    const std::vector<std::size_t> picks = farthest_point_sampling(points, 40, 0, lanes);
    ASSERT_EQ(picks.size(), 40u);
    for (const std::size_t i : picks) EXPECT_LT(i, points.size());
  }
}

TEST(FarthestPointSampling, MoreThanSixtyFourGroupsOfBoxes) {
  // 40,000 points make more than 64 groups of boxes, so the group tests span two mask words.
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(-0.15, 0.15);
  std::vector<Eigen::Vector3d> points;
  for (std::size_t i = 0; i < 40000; ++i) points.emplace_back(u(rng), u(rng), 0.2 * u(rng));
  const std::vector<std::size_t> expected = plain_fps(points, 600, 17);
  for (const int lanes : {4, 8, 16})
    EXPECT_EQ(farthest_point_sampling(points, 600, 17, lanes), expected) << lanes << " lanes";
}

TEST(FarthestPointSampling, OfKeptPointsEqualsSamplingTheKeptPointsAlone) {
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  for (int trial = 0; trial < 8; ++trial) {
    const std::size_t n = 500 + 900 * static_cast<std::size_t>(trial);
    std::vector<Eigen::Vector3d> points;
    std::vector<bool> keep(n);
    std::vector<std::size_t> kept;
    for (std::size_t i = 0; i < n; ++i) {
      points.emplace_back(u(rng), u(rng), 0.3 * u(rng));
      // Some of the first points and about one in six of the others are refused.
      keep[i] = i >= static_cast<std::size_t>(trial) && rng() % 6 != 0;
      if (keep[i]) kept.push_back(i);
    }
    std::vector<Eigen::Vector3d> kept_points;
    for (const std::size_t i : kept) kept_points.push_back(points[i]);
    const std::size_t count = std::min<std::size_t>(kept.size(), 64 + 80 * trial);
    std::vector<std::size_t> expected;
    for (const std::size_t k : farthest_point_sampling(kept_points, count))
      expected.push_back(kept[k]);
    std::size_t asked = 0;
    const std::optional<std::vector<std::size_t>> picks =
        farthest_point_sampling_of_kept(points, count, [&](std::size_t i) {
          ++asked;
          return static_cast<bool>(keep[i]);
        });
    ASSERT_TRUE(picks.has_value()) << "trial " << trial;
    EXPECT_EQ(*picks, expected) << "trial " << trial;
    EXPECT_LT(asked, n) << "trial " << trial << ": every point was tested";
  }
  // What it cannot answer: fewer kept points than picks, repeated points, a point that is not
  // finite, nothing kept; no picks at all is an empty answer.
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 100; ++i) line.emplace_back(0.01 * i, 0.0, 0.5);
  const auto every_other = [](std::size_t i) { return i % 2 == 0; };
  const auto all = [](std::size_t) { return true; };
  EXPECT_FALSE(farthest_point_sampling_of_kept(line, 60, every_other).has_value());
  EXPECT_EQ(farthest_point_sampling_of_kept(line, 50, every_other)->size(), 50u);
  std::vector<Eigen::Vector3d> repeated(line.begin(), line.begin() + 10);
  repeated.insert(repeated.end(), line.begin(), line.begin() + 10);
  EXPECT_FALSE(farthest_point_sampling_of_kept(repeated, 15, all).has_value());
  std::vector<Eigen::Vector3d> with_nan = line;
  with_nan[40].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(farthest_point_sampling_of_kept(with_nan, 10, all).has_value());
  EXPECT_FALSE(farthest_point_sampling_of_kept(line, 10, [](std::size_t) { return false; }));
  EXPECT_TRUE(farthest_point_sampling_of_kept(line, 0, all)->empty());
}

TEST(VoxelDownsample, OneMeanPointPerOccupiedVoxel) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  PointCloud cloud;
  for (int i = 0; i < 5000; ++i) cloud.points.emplace_back(u(rng), u(rng), u(rng));
  const double voxel = 0.01;
  // Brute force: group by voxel key.
  std::map<std::tuple<int, int, int>, std::pair<Eigen::Vector3d, int>> groups;
  for (const auto& p : cloud.points) {
    auto& g = groups[{int(std::floor(p.x() / voxel)), int(std::floor(p.y() / voxel)),
                      int(std::floor(p.z() / voxel))}];
    if (g.second == 0) g.first.setZero();
    g.first += p;
    ++g.second;
  }
  const PointCloud down = voxel_downsample(cloud, voxel);
  ASSERT_EQ(down.size(), groups.size());
  for (const auto& p : down.points) {
    // A voxel mean lies in its voxel; find it and compare.
    bool found = false;
    for (const auto& [key, g] : groups) {
      if ((g.first / g.second - p).norm() < 1e-12) found = true;
    }
    EXPECT_TRUE(found);
  }
  EXPECT_EQ(voxel_downsample(cloud, 0.0).size(), cloud.size());
}

TEST(VoxelDownsample, FarAwayAndNegativeCoordinatesGroupLikeNearOnes) {
  // Voxel coordinates beyond +-2^20 take the general (hash map) path, the rest the packed one;
  // both must group points by floor(p / voxel), negative coordinates included, and keep the
  // order of first occupancy.
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (const Eigen::Vector3d& offset :
       {Eigen::Vector3d(-0.02, 0.0, 0.03), Eigen::Vector3d(3e4, -2e4, 5e3)}) {
    PointCloud cloud;
    for (int i = 0; i < 3000; ++i)
      cloud.points.push_back(offset + Eigen::Vector3d(u(rng), u(rng), u(rng)));
    const double voxel = 0.01;
    std::map<std::tuple<long, long, long>, int> first;  // voxel -> its order of first occupancy
    std::vector<std::pair<Eigen::Vector3d, int>> groups;
    for (const auto& p : cloud.points) {
      const Eigen::Vector3d f = (p * (1.0 / voxel)).array().floor();
      const auto [it, fresh] = first.try_emplace({long(f.x()), long(f.y()), long(f.z())},
                                                 static_cast<int>(groups.size()));
      if (fresh) groups.push_back({Eigen::Vector3d::Zero(), 0});
      groups[static_cast<std::size_t>(it->second)].first += p;
      ++groups[static_cast<std::size_t>(it->second)].second;
    }
    const PointCloud down = voxel_downsample(cloud, voxel);
    ASSERT_EQ(down.size(), groups.size());
    for (std::size_t k = 0; k < groups.size(); ++k) {
      EXPECT_EQ(down.points[k], groups[k].first / groups[k].second)
          << "offset " << offset.transpose();
    }
  }
}

}  // namespace
}  // namespace posetriage::core::geometry

namespace posetriage::core::geometry {
namespace {

// The definition, by brute force: kept if at least min_neighbours others lie within radius.
std::vector<Eigen::Vector3d> isolated_removed_brute_force(
    const std::vector<Eigen::Vector3d>& points, double radius, int min_neighbours) {
  std::vector<Eigen::Vector3d> kept;
  for (std::size_t i = 0; i < points.size(); ++i) {
    int found = 0;
    for (std::size_t j = 0; j < points.size(); ++j)
      found += j != i && (points[j] - points[i]).squaredNorm() <= radius * radius;
    if (found >= min_neighbours) kept.push_back(points[i]);
  }
  return kept;
}

TEST(RemoveIsolatedPoints, EqualsTheDefinitionOverDensitiesRadiiAndSpreads) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int trial = 0; trial < 16; ++trial) {
    // Clusters of different spread and a few strays, once with points kilometres apart (the
    // grid's coordinates wrap there) and once with non-finite points.
    PointCloud cloud;
    const double spread = trial == 7 ? 2000.0 : 0.2;
    for (int c = 0; c < 6; ++c) {
      const Eigen::Vector3d centre(spread * gauss(rng), spread * gauss(rng), spread * gauss(rng));
      const double sigma = 0.001 * (1 + trial % 5) * (1 + c);
      for (int k = 0; k < 150; ++k)
        cloud.points.push_back(centre +
                               sigma * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)));
    }
    for (int k = 0; k < 10; ++k)
      cloud.points.emplace_back(3 * spread * gauss(rng), 3 * spread * gauss(rng), spread + k);
    if (trial == 9) {
      cloud.points[3] = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
      cloud.points[4] = Eigen::Vector3d(std::numeric_limits<double>::infinity(), 0, 0);
    }
    const double radius = 0.002 * (1 + trial % 4);
    const int min_neighbours = 1 + trial % 8;
    const PointCloud kept = remove_isolated_points(cloud, radius, min_neighbours);
    const std::vector<Eigen::Vector3d> expected =
        isolated_removed_brute_force(cloud.points, radius, min_neighbours);
    ASSERT_EQ(kept.size(), expected.size()) << "trial " << trial;
    for (std::size_t i = 0; i < expected.size(); ++i)
      ASSERT_EQ(kept.points[i], expected[i]) << "trial " << trial << ", point " << i;
    EXPECT_GT(kept.size(), 0u) << "trial " << trial;
    EXPECT_LT(kept.size(), cloud.size()) << "trial " << trial << " removes nothing";
  }
}

// Depth frames of a table scene (holes, speckle, NaN and +Inf pixels) from 0.3-0.9 m: the pixel
// window form keeps exactly the points the general form keeps, over radii and neighbour counts,
// and falls back to it (same result) for repeated pixels, a point closer to the camera's plane
// than the radius, or a pixel list of the wrong size.
TEST(RemoveIsolatedPoints, ThePixelWindowFormEqualsTheGeneralForm) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  PinholeCamera camera;
  camera.width = 320, camera.height = 240, camera.fx = camera.fy = 262.5;
  camera.cx = 159.5, camera.cy = 119.5;
  CropRegion everything;  // reaches behind the camera: the whole image
  everything.radius = 10.0, everything.z_min = -10.0, everything.z_max = 10.0;
  std::size_t dropped = 0;
  for (int trial = 0; trial < 24; ++trial) {
    const Eigen::Isometry3d T_world_cam = testing::looking_at(
        {0.0, 0.0, 0.05}, 0.3 + 0.6 * unit(rng), 0.7 * unit(rng), 6.3 * unit(rng), 6.3 * unit(rng));
    const DepthImage depth = testing::table_frame(camera, T_world_cam, 500 + trial);
    DepthCrop crop = crop_depth_to_region(depth, camera, T_world_cam, everything);
    const double radius = 0.004 + 0.001 * (trial % 9);
    const int min_neighbours = 1 + trial % 9;
    if (trial == 20) {  // a repeated pixel
      crop.cloud.points.push_back(crop.cloud.points[7]);
      crop.pixel.push_back(crop.pixel[7]);
    }
    if (trial == 21) crop.cloud.points[9].z() = 0.5 * radius;  // nearer than the radius
    if (trial == 22) crop.pixel.pop_back();                    // one pixel short
    const PointCloud general = remove_isolated_points(crop.cloud, radius, min_neighbours);
    const PointCloud windowed =
        remove_isolated_points(crop.cloud, crop.pixel, camera, radius, min_neighbours);
    ASSERT_EQ(windowed.points, general.points) << "trial " << trial;
    // Point by point, the test keeps exactly those points; it refuses the inputs above.
    const IsolatedPointTest test(crop.cloud, crop.pixel, camera, radius, min_neighbours);
    EXPECT_EQ(test.usable(), trial < 20 || trial > 22) << "trial " << trial;
    if (test.usable()) {
      std::vector<std::size_t> kept;
      for (std::size_t i = 0; i < crop.cloud.size(); ++i) {
        if (test.keeps(i)) kept.push_back(i);
      }
      EXPECT_EQ(select(crop.cloud, kept).points, general.points) << "trial " << trial;
    }
    EXPECT_LT(general.size(), crop.cloud.size()) << "trial " << trial << " drops nothing";
    EXPECT_GT(general.size(), 0u) << "trial " << trial;
    dropped += crop.cloud.size() - general.size();
  }
  EXPECT_GT(dropped, 1000u);
  // The degenerate inputs of the general form.
  EXPECT_EQ(remove_isolated_points(PointCloud{}, {}, camera, 0.005, 6).size(), 0u);
  PointCloud two;
  two.points = {{0.0, 0.0, 0.5}, {0.001, 0.0, 0.5}};
  EXPECT_EQ(remove_isolated_points(two, {0, 1}, camera, 0.0, 6).size(), 2u);
  EXPECT_EQ(remove_isolated_points(two, {0, 1}, camera, 0.005, 6).size(), 0u);
}

TEST(RemoveIsolatedPoints, KeepsDenseSurfacesAndDropsStrayPoints) {
  PointCloud cloud;
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 40; ++j)
      cloud.points.emplace_back(0.002 * i, 0.002 * j, 0.5);  // a 2 mm grid
  }
  for (int k = 0; k < 10; ++k)
    cloud.points.emplace_back(0.03 * k, 0.2, 0.5 + 0.02 * k);  // stray points
  const PointCloud kept = remove_isolated_points(cloud, 0.005, 6);
  EXPECT_EQ(kept.size(), 1600u);
  for (const auto& p : kept.points) EXPECT_LT(p.y(), 0.1);
  // Off, and degenerate inputs.
  EXPECT_EQ(remove_isolated_points(cloud, 0.0, 6).size(), cloud.size());
  EXPECT_EQ(remove_isolated_points(PointCloud{}, 0.005, 6).size(), 0u);
  PointCloud few;
  few.points.assign(3, Eigen::Vector3d::Zero());
  EXPECT_EQ(remove_isolated_points(few, 0.005, 6).size(), 0u);  // nobody has 6 neighbours
}

}  // namespace
}  // namespace posetriage::core::geometry

namespace posetriage::core::geometry {
namespace {

// Every pick of the pruned FPS is the point farthest from the picks before it, checked by brute
// force over clouds of several shapes and sizes (including block-size edge cases).
TEST(FarthestPointSampling, EveryPickIsTheFarthestPoint) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 0.1);
  for (std::size_t n : {1u, 63u, 64u, 65u, 1000u, 5000u}) {
    std::vector<Eigen::Vector3d> cloud;
    for (std::size_t i = 0; i < n; ++i)
      cloud.emplace_back(g(rng), 0.3 * g(rng), i % 2 ? g(rng) : 0.0);
    const std::size_t first = n / 3;
    const std::vector<std::size_t> idx =
        farthest_point_sampling(cloud, std::min<std::size_t>(n, 200), first);
    ASSERT_EQ(idx.size(), std::min<std::size_t>(n, 200));
    EXPECT_EQ(idx.front(), first);
    std::vector<double> nearest(n, std::numeric_limits<double>::infinity());
    for (std::size_t k = 0; k < idx.size(); ++k) {
      if (k > 0) {
        const double best = *std::max_element(nearest.begin(), nearest.end());
        EXPECT_NEAR(nearest[idx[k]], best, 1e-6 * best + 1e-12) << "n " << n << " pick " << k;
      }
      for (std::size_t i = 0; i < n; ++i)
        nearest[i] = std::min(nearest[i], (cloud[i] - cloud[idx[k]]).squaredNorm());
    }
    EXPECT_EQ(std::set<std::size_t>(idx.begin(), idx.end()).size(), idx.size());
  }
}

}  // namespace
}  // namespace posetriage::core::geometry

namespace posetriage::core::geometry {
namespace {

TEST(RemoveIsolatedPoints, MatchesABruteForceCount) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  PointCloud cloud;
  for (int i = 0; i < 1500; ++i)
    cloud.points.emplace_back(u(rng), u(rng), 0.4 * u(rng) - 0.01);  // crosses 0
  for (int k : {1, 3, 6}) {
    const PointCloud kept = remove_isolated_points(cloud, 0.006, k);
    std::vector<Eigen::Vector3d> expected;
    for (const auto& p : cloud.points) {
      int near = -1;  // itself
      for (const auto& q : cloud.points) near += (p - q).squaredNorm() <= 0.006 * 0.006;
      if (near >= k) expected.push_back(p);
    }
    ASSERT_EQ(kept.points.size(), expected.size()) << "k " << k;
    for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(kept.points[i], expected[i]);
    EXPECT_GT(expected.size(), 0u);
    EXPECT_LT(expected.size(), cloud.size());
  }
}

}  // namespace
}  // namespace posetriage::core::geometry

namespace posetriage::core::geometry {
namespace {

// The farthest point sampling as it was before the groups of blocks (one level of blocks, every
// block tested per pick): the reference the faster one must reproduce index for index.
std::vector<std::size_t> reference_fps(const std::vector<Eigen::Vector3d>& points,
                                       std::size_t count, std::size_t first) {
  const std::size_t n = points.size();
  std::vector<std::size_t> chosen;
  if (n == 0) return chosen;
  count = std::min(count, n);
  assert(first < n && "FPS start index out of range");
  chosen.reserve(count);
  // Farthest point sampling (exact up to float32 distances), pruned: the points are grouped into
  // spatially compact blocks (Morton order of a coarse grid, 64 points each) that keep their
  // bounding box and the largest squared distance of their points to the chosen set. A new pick
  // cannot bring a block's points closer if the block's box is at least that far from it, so the
  // block is skipped; after the first picks most blocks are. Ties go to the lowest input index, as
  // in the plain algorithm.
  const Eigen::AlignedBox3d box = bounds(points);
  const double extent = std::max(box.sizes().maxCoeff(), 1e-9);
  std::vector<std::pair<std::uint64_t, std::uint32_t>> order(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d q = (points[i] - box.min()) / extent * 1023.0;
    std::uint64_t key = 0;
    for (int bit = 9; bit >= 0; --bit) {
      for (int axis = 0; axis < 3; ++axis) {
        key = (key << 1) |
              ((static_cast<std::uint64_t>(std::clamp(q[axis], 0.0, 1023.0)) >> bit) & 1u);
      }
    }
    order[i] = {key, static_cast<std::uint32_t>(i)};
  }
  std::sort(order.begin(), order.end());
  constexpr std::size_t kBlock = 64;
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<float> x(n), y(n), z(n), nearest(n, std::numeric_limits<float>::infinity());
  std::vector<std::uint32_t> index(n);
  const Eigen::Vector3d origin = points[first];
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d p = points[order[k].second] - origin;
    x[k] = static_cast<float>(p.x()), y[k] = static_cast<float>(p.y()),
    z[k] = static_cast<float>(p.z());
    index[k] = order[k].second;
  }
  std::vector<Eigen::Array3f> lo(blocks), hi(blocks);
  std::vector<float> block_max(blocks, std::numeric_limits<float>::infinity());
  std::vector<std::size_t> block_arg(
      blocks);  // position (in `order`) of the block's farthest point
  for (std::size_t b = 0; b < blocks; ++b) {
    lo[b] = Eigen::Array3f::Constant(std::numeric_limits<float>::max());
    hi[b] = -lo[b];
    for (std::size_t k = b * kBlock; k < std::min(n, (b + 1) * kBlock); ++k) {
      const Eigen::Array3f p(x[k], y[k], z[k]);
      lo[b] = lo[b].min(p), hi[b] = hi[b].max(p);
    }
    block_arg[b] = b * kBlock;
  }
  std::size_t next = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (index[k] == first) next = k;
  }
  while (chosen.size() < count) {
    chosen.push_back(index[next]);
    const Eigen::Array3f c(x[next], y[next], z[next]);
    for (std::size_t b = 0; b < blocks; ++b) {
      const float gap = (lo[b] - c).max(c - hi[b]).max(0.0f).matrix().squaredNorm();
      if (gap >= block_max[b]) continue;  // no point of the block comes closer
      const std::size_t end = std::min(n, (b + 1) * kBlock);
      float best = -1.0f;
      std::size_t arg = b * kBlock;
      for (std::size_t k = b * kBlock; k < end; ++k) {
        const float dx = x[k] - c.x(), dy = y[k] - c.y(), dz = z[k] - c.z();
        const float d = std::min(nearest[k], dx * dx + dy * dy + dz * dz);
        nearest[k] = d;
        if (d > best || (d == best && index[k] < index[arg])) best = d, arg = k;
      }
      block_max[b] = best;
      block_arg[b] = arg;
    }
    float best = -1.0f;
    for (std::size_t b = 0; b < blocks; ++b) {
      const std::size_t k = block_arg[b];
      if (block_max[b] > best || (block_max[b] == best && index[k] < index[next]))
        best = block_max[b], next = k;
    }
  }
  return chosen;
}

TEST(FarthestPointSampling, SameIndicesAsTheOneLevelReference) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 0.1);
  for (std::size_t n : {1u, 64u, 511u, 512u, 513u, 3000u, 16384u}) {
    std::vector<Eigen::Vector3d> cloud;
    for (std::size_t i = 0; i < n; ++i)
      cloud.emplace_back(g(rng), 0.3 * g(rng), i % 3 ? g(rng) : 0.0);
    // Exact duplicates: ties must go the same way.
    for (std::size_t i = 0; i + 7 < n; i += 7) cloud[i + 1] = cloud[i];
    for (std::size_t count : {std::size_t{1}, std::size_t{100}, std::size_t{2048}}) {
      EXPECT_EQ(farthest_point_sampling(cloud, count, n / 2), reference_fps(cloud, count, n / 2))
          << "n " << n << " count " << count;
    }
  }
  const std::vector<Eigen::Vector3d> box =
      sample_surface(make_box({0.06, 0.158, 0.21}), 16000, 3).points;
  EXPECT_EQ(farthest_point_sampling(box, 2048), reference_fps(box, 2048, 0));
}

}  // namespace
}  // namespace posetriage::core::geometry
