#include "core/parallel.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "core/error.hpp"
#include "core/geometry/mesh.hpp"
#include "core/geometry/pose.hpp"
#include "core/geometry/region_crop.hpp"
#include "core/geometry/sampling.hpp"
#include "core/metrics/alignment.hpp"
#include "core/registration/icp.hpp"
#include "core/registration/icp_pairs.hpp"
#include "core/registration/icp_scene.hpp"
#include "core/registration/model_index.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::core {
namespace {

// Runs `f` with parallel_threads() set to `threads`, and restores the setting.
template <class F>
auto with_threads(int threads, F&& f) {
  const int before = parallel_threads();
  set_parallel_threads(threads);
  auto result = f();
  set_parallel_threads(before);
  return result;
}

TEST(ParallelFor, RunsEveryTaskExactlyOnceWithEitherThreadCount) {
  for (int threads : {1, 2}) {
    for (std::size_t count : {0u, 1u, 2u, 3u, 17u, 1000u}) {
      for (int round = 0; round < 20; ++round) {
        const std::vector<int> hits = with_threads(threads, [&] {
          std::vector<std::atomic<int>> seen(count);
          parallel_for(count, [&](std::size_t k) { seen[k].fetch_add(1); });
          std::vector<int> out;
          for (const auto& s : seen) out.push_back(s.load());
          return out;
        });
        EXPECT_EQ(hits, std::vector<int>(count, 1))
            << threads << " threads, " << count << " tasks, round " << round;
      }
    }
  }
}

TEST(ParallelFor, TheHelperThreadTakesTasksWithTwoThreads) {
  // Tasks long enough (0.2 ms) for a sleeping helper to wake: one of many sections must have
  // run a task elsewhere, or there is no parallelism at all.
  const bool elsewhere = with_threads(2, [] {
    const std::thread::id caller = std::this_thread::get_id();
    std::atomic<bool> other{false};
    for (int section = 0; section < 50 && !other; ++section) {
      parallel_for(8, [&](std::size_t) {
        if (std::this_thread::get_id() != caller) other = true;
        const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(200);
        while (std::chrono::steady_clock::now() < until) {
        }
      });
    }
    return other.load();
  });
  EXPECT_TRUE(elsewhere);
  // With one thread, every task runs on the caller.
  const bool stayed = with_threads(1, [] {
    const std::thread::id caller = std::this_thread::get_id();
    bool all_here = true;
    parallel_for(64,
                 [&](std::size_t) { all_here = all_here && std::this_thread::get_id() == caller; });
    return all_here;
  });
  EXPECT_TRUE(stayed);
}

TEST(ParallelFor, NestedAndConcurrentSectionsRunEveryTask) {
  const int total = with_threads(2, [] {
    std::atomic<int> inner{0};
    parallel_for(4, [&](std::size_t) { parallel_for(25, [&](std::size_t) { ++inner; }); });
    return inner.load();
  });
  EXPECT_EQ(total, 100);
  // Two threads of the caller's own opening sections at once: one holds the helper, the other
  // runs its tasks alone; neither loses a task.
  set_parallel_threads(2);
  std::vector<long> sums(2, 0);
  std::vector<std::thread> callers;
  for (int c = 0; c < 2; ++c) {
    callers.emplace_back([&sums, c] {
      for (int round = 0; round < 300; ++round) {
        std::vector<long> part(16, 0);
        parallel_for(16, [&](std::size_t k) { part[k] = static_cast<long>(k) + 1; });
        for (long v : part) sums[c] += v;
      }
    });
  }
  for (std::thread& t : callers) t.join();
  EXPECT_EQ(sums[0], 300L * 136);
  EXPECT_EQ(sums[1], 300L * 136);
}

TEST(ParallelThreads, EnvironmentAndSettingAreValidated) {
  EXPECT_EQ(parallel_threads_from_environment(nullptr, 2), 2);
  EXPECT_EQ(parallel_threads_from_environment("", 1), 1);
  EXPECT_EQ(parallel_threads_from_environment("1", 2), 1);
  EXPECT_EQ(parallel_threads_from_environment("2", 1), 2);
  for (const char* bad : {"0", "3", "two", " 2", "2 ", "-1", "1.0"}) {
    try {
      parallel_threads_from_environment(bad, 2);
      ADD_FAILURE() << "accepted POSETRIAGE_THREADS=\"" << bad << "\"";
    } catch (const InputError& e) {
      EXPECT_EQ(e.where(), "POSETRIAGE_THREADS");
      EXPECT_NE(std::string(e.what()).find(std::string("\"") + bad + "\""), std::string::npos)
          << e.what();
    }
  }
  const int before = parallel_threads();
  EXPECT_THROW(set_parallel_threads(0), InputError);
  EXPECT_THROW(set_parallel_threads(3), InputError);
  EXPECT_EQ(parallel_threads(), before);
}

// The estimate's parallel sections give the serial result to the bit.

TEST(ParallelSections, TheCropAndItsIsolatedPointsDoNotDependOnTheThreadCount) {
  geometry::PinholeCamera camera;  // 640 x 480: many bands of rows and tasks of points
  geometry::CropRegion region;
  region.radius = 0.25, region.z_min = 0.002, region.z_max = 0.4;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 6; ++trial) {
    const Eigen::Isometry3d T_world_cam =
        testing::looking_at({0.0, 0.0, 0.05}, 0.35 + 0.3 * unit(rng), 0.6 * unit(rng),
                            6.3 * unit(rng), 6.3 * unit(rng));
    const geometry::DepthImage depth = testing::table_frame(camera, T_world_cam, 80 + trial);
    const auto crop = [&] {
      return geometry::crop_depth_to_region(depth, camera, T_world_cam, region);
    };
    const geometry::DepthCrop one = with_threads(1, crop), two = with_threads(2, crop);
    ASSERT_GT(one.pixel.size(), 3000u) << "trial " << trial;
    EXPECT_EQ(one.cloud.points, two.cloud.points) << "trial " << trial;
    EXPECT_EQ(one.pixel, two.pixel) << "trial " << trial;
    const auto kept = [&] {
      return geometry::remove_isolated_points(one.cloud, one.pixel, camera, 0.005, 6);
    };
    const geometry::PointCloud a = with_threads(1, kept), b = with_threads(2, kept);
    EXPECT_LT(a.size(), one.cloud.size()) << "trial " << trial << " drops nothing";
    EXPECT_EQ(a.points, b.points) << "trial " << trial;
    // Sampling while the other thread tests points: the picks of filtering first.
    const auto picks = [&] {
      return geometry::farthest_non_isolated_points(one.cloud, one.pixel, camera, 0.005, 6, 2048);
    };
    const auto p1 = with_threads(1, picks), p2 = with_threads(2, picks);
    ASSERT_TRUE(p1 && p2) << "trial " << trial;
    EXPECT_EQ(geometry::select(one.cloud, *p1).points,
              geometry::select(a, geometry::farthest_point_sampling(a.points, 2048)).points)
        << "trial " << trial;
    EXPECT_EQ(*p1, *p2) << "trial " << trial;
  }
}

TEST(ParallelSections, IcpAndTheMetricsDoNotDependOnTheThreadCount) {
  const geometry::TriangleMesh box = geometry::make_box({0.06, 0.158, 0.21});
  const registration::ModelIndex model(geometry::sample_surface(box, 2048, 1).points);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> noise(0.0, 0.001);
  for (std::size_t count : {100u, 1500u, 5000u}) {
    const Eigen::Isometry3d T_truth =
        geometry::pose_from_xyz_rpy({0.05, -0.02, 0.6}, 0.4, -1.1, 2.0);
    geometry::PointCloud scene;
    for (const auto& q : geometry::sample_surface(box, count, count).points) {
      scene.points.push_back(T_truth * q + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    }
    const Eigen::Isometry3d T_start =
        T_truth * geometry::pose_from_axis_angle({1.0, 2.0, -0.5}, 0.2, {0.01, -0.015, 0.008});
    // One correspondence pass: its sums to the bit.
    const registration::IcpScene prepared(scene, 0.0, false);
    const auto pass = [&] {
      return registration::pair_scene_to_model(model.local_grid(), prepared, T_start, 0.05 * 0.05);
    };
    const registration::PairSums p1 = with_threads(1, pass), p2 = with_threads(2, pass);
    EXPECT_EQ(p1.count, p2.count);
    EXPECT_EQ(p1.sum_m, p2.sum_m);
    EXPECT_EQ(p1.sum_s, p2.sum_s);
    EXPECT_EQ(p1.sum_m_sT, p2.sum_m_sT);
    EXPECT_EQ(p1.sum_squared_distance, p2.sum_squared_distance);
    // A whole registration and the metrics at its estimate.
    const auto run = [&] { return registration::icp(model, scene, T_start, {}); };
    const registration::IcpResult r1 = with_threads(1, run), r2 = with_threads(2, run);
    EXPECT_EQ(r1.iterations, r2.iterations) << count << " points";
    EXPECT_TRUE(r1.T_scene_model.matrix() == r2.T_scene_model.matrix()) << count << " points";
    const auto metrics = [&] {
      return metrics::alignment_metrics(model.blocks(), scene.points, r1.T_scene_model);
    };
    const metrics::AlignmentMetrics m1 = with_threads(1, metrics), m2 = with_threads(2, metrics);
    EXPECT_EQ(m1.fitness_1, m2.fitness_1);
    EXPECT_EQ(m1.fitness_2, m2.fitness_2);
    EXPECT_EQ(m1.rmse_inlier, m2.rmse_inlier);
    EXPECT_EQ(m1.d_model_scene, m2.d_model_scene);
    EXPECT_EQ(m1.d_scene_model, m2.d_scene_model);
    EXPECT_GT(m1.fitness_1, 0.2) << count << " points";  // near the truth, not merely equal
  }
}

}  // namespace
}  // namespace posetriage::core
