// posetriage generate / dataset check / dataset merge: schema, determinism across shard splits,
// resume after SIGKILL, BOP units, and every bad-input path.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "core/error.hpp"
#include "core/geometry/kdtree.hpp"
#include "experiments/config/scene_config.hpp"
#include "experiments/dataset/dataset_check.hpp"
#include "experiments/dataset/generator.hpp"
#include "experiments/dataset/h5_file.hpp"
#include "experiments/dataset/sample_table.hpp"
#include "experiments/io/sha256.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::experiments {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;
using testing::write_text;

// A small, fast dataset: 320 x 240 images, N = 256, chunks of 4, two box-shaped targets.
constexpr const char* kConfig = R"(
scene:
  width: 320
  height: 240
model:
  points: 256
dataset:
  num_samples: 12
  points: 256
  chunk_size: 4
  objects: [cracker_box, sugar_box]
)";

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

nlohmann::json read_json_file(const fs::path& path) {
  return nlohmann::json::parse(read_bytes(path));
}

dataset::SampleTable read_table(const fs::path& file) {
  return dataset::SampleTable::read(dataset::H5File::open(file.string()));
}

void generate(const std::string& out, int shard = 0, int shards = 1, std::uint64_t seed = 7,
              int workers = 1) {
  dataset::GenerateOptions o;
  o.out = out;
  o.shard = shard;
  o.shards = shards;
  o.seed = seed;
  o.workers = workers;
  o.progress = false;
  std::ostringstream report;
  dataset::generate_dataset(config::parse_scene_config(kConfig, "test config"), o, report);
}

// Every column but the BOP location, which depends on the split by design.
void expect_same_samples(const dataset::SampleTable& a, const dataset::SampleTable& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.sample_index, b.sample_index);
  EXPECT_EQ(a.sample_seed, b.sample_seed);
  EXPECT_EQ(a.error_case, b.error_case);
  EXPECT_EQ(a.object_id, b.object_id);
  EXPECT_EQ(a.scene_points, b.scene_points);
  EXPECT_EQ(a.clean_points, b.clean_points);
  EXPECT_EQ(a.T_cam_object, b.T_cam_object);
  EXPECT_EQ(a.T_cam_object_init, b.T_cam_object_init);
  EXPECT_EQ(a.T_cam_object_icp, b.T_cam_object_icp);
  EXPECT_EQ(a.fitness_1, b.fitness_1);
  EXPECT_EQ(a.rmse_inlier, b.rmse_inlier);
  EXPECT_EQ(a.d_scene_model, b.d_scene_model);
  EXPECT_EQ(a.adds, b.adds);
  EXPECT_EQ(a.visible_fraction, b.visible_fraction);
  EXPECT_EQ(a.icp_iterations, b.icp_iterations);
  EXPECT_EQ(a.rejected_index, b.rejected_index);
  EXPECT_EQ(a.rejected_reason, b.rejected_reason);
}

// Starts `posetriage generate --config config --out out --seed 7 --quiet` as a child process
// and waits (up to 120 s) until `file` appears; returns the child's pid.
pid_t spawn_generate_until(const std::string& config, const std::string& out,
                           const fs::path& file) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl(POSETRIAGE_BINARY, POSETRIAGE_BINARY, "generate", "--config", config.c_str(), "--out",
            out.c_str(), "--seed", "7", "--quiet", static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (pid > 0 && !fs::exists(file) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return pid;
}

// The reference: the 12 samples generated in one shard, one worker, once for the suite.
class Dataset : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    generate((dir_->path() / "one").string());
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path reference() { return dir_->path() / "one"; }
  static fs::path reference_file() { return reference() / "samples" / "shard-0000-of-0001.h5"; }

  static TempDir* dir_;
};
TempDir* Dataset::dir_ = nullptr;

TEST_F(Dataset, WritesTheDocumentedSchemaAndPassesCheck) {
  const dataset::H5File h5 = dataset::H5File::open(reference_file().string());
  const dataset::SampleTable t = dataset::SampleTable::read(h5);
  ASSERT_EQ(t.size() + t.rejected_index.size(), 12u);
  ASSERT_GE(t.size(), 10u);
  EXPECT_EQ(t.points, 256);
  for (const dataset::ColumnSpec& c : dataset::sample_columns())
    EXPECT_EQ(h5.type("/samples/" + std::string(c.name)), c.type) << c.name;
  EXPECT_EQ(h5.shape("/samples/scene_points"), (std::vector<std::size_t>{t.size(), 256, 3}));
  EXPECT_EQ(h5.shape("/samples/T_cam_object_icp"), (std::vector<std::size_t>{t.size(), 4, 4}));
  EXPECT_EQ(h5.members("/models"),
            (std::vector<std::string>{"obj_000002", "obj_000003"}));  // catalog order
  EXPECT_EQ(h5.shape("/models/obj_000002"), (std::vector<std::size_t>{256, 3}));
  // Known answer for seed 7: every error case and both objects occur.
  for (int c = 0; c < 4; ++c)
    EXPECT_NE(std::count(t.error_case.begin(), t.error_case.end(), c), 0) << "case " << c;
  EXPECT_NE(std::count(t.object_id.begin(), t.object_id.end(), 2), 0);
  EXPECT_NE(std::count(t.object_id.begin(), t.object_id.end(), 3), 0);
  // Scene and clean clouds differ but share the surface: after isolated points are removed,
  // most scene points lie within 1 cm of the clean cloud (seed 7: 90-100 %; 46-48 % without the
  // removal, as farthest point sampling favours flying pixels), except in the noise case, whose
  // reflective patches displace most of the target by 2.5-4.5 cm (1-29 % near).
  for (std::size_t n = 0; n < t.size(); ++n) {
    std::vector<Eigen::Vector3d> scene, clean;
    for (int q = 0; q < 256; ++q) {
      const std::size_t o = (n * 256 + q) * 3;
      scene.emplace_back(t.scene_points[o], t.scene_points[o + 1], t.scene_points[o + 2]);
      clean.emplace_back(t.clean_points[o], t.clean_points[o + 1], t.clean_points[o + 2]);
    }
    const core::geometry::KdTree tree(clean);
    int near = 0;
    for (const auto& p : scene) near += tree.nearest(p).squared_distance < 0.01 * 0.01;
    EXPECT_GT(clean.front().z(), 0.3);
    if (t.error_case[n] == 1) {
      EXPECT_LT(near, 128) << "sample " << t.sample_index[n];
    } else {
      EXPECT_GT(near, 200) << "sample " << t.sample_index[n] << ", case " << int(t.error_case[n]);
    }
    // ICP from a nominal start lands near the truth on clean scenes (N = 256, 320 x 240).
    if (t.error_case[n] == 0) {
      EXPECT_LT(t.adds[n], 0.02);
    }
  }
  const nlohmann::json manifest = read_json_file(reference() / "manifest.json");
  EXPECT_TRUE(manifest["complete"].get<bool>());
  EXPECT_EQ(manifest["counts"]["samples"].get<std::size_t>(), t.size());
  EXPECT_FALSE(fs::exists(reference() / ".chunks"));
  EXPECT_TRUE(fs::exists(reference() / "README.md"));
  std::ostringstream report;
  EXPECT_EQ(dataset::check_dataset(reference().string(), report), 0) << report.str();
}

// Over a shape distribution of 40 objects, 5 samples build the model index of no more objects
// than they draw (it is made when a sample first needs it, not for every object at the start).
TEST(DatasetObjects, ModelIndicesAreBuiltForTheDrawnObjectsOnly) {
  TempDir dir;
  const std::string config = std::string(kConfig) + "objects:\n  procedural:\n    count: 40\n" +
                             "    cache_dir: " + dir.file("objects") + "\n";
  std::string text = config;
  const auto set = [&text](const std::string& from, const std::string& to) {
    text.replace(text.find(from), from.size(), to);
  };
  set("num_samples: 12", "num_samples: 5");
  set("objects: [cracker_box, sugar_box]", "objects: [procedural]");
  dataset::GenerateOptions o;
  o.out = dir.file("data");
  o.progress = false;
  std::ostringstream report;
  dataset::generate_dataset(config::parse_scene_config(text, "test config"), o, report);
  const std::string r = report.str();
  const std::size_t at = r.find(" built for 40 objects)");
  ASSERT_NE(at, std::string::npos) << r;
  const std::size_t from = r.rfind('(', at);
  const int built = std::stoi(r.substr(from + 1, at - from - 1));
  const dataset::SampleTable table =
      read_table(fs::path(o.out) / "samples" / "shard-0000-of-0001.h5");
  std::set<std::int32_t> drawn(table.object_id.begin(), table.object_id.end());
  EXPECT_GE(built, 1) << r;
  EXPECT_EQ(static_cast<std::size_t>(built), drawn.size()) << r;
}

TEST_F(Dataset, BopFilesAgreeWithTheSamplesInMillimetres) {
  const dataset::SampleTable t = read_table(reference_file());
  const nlohmann::json camera = read_json_file(reference() / "bop" / "camera.json");
  EXPECT_EQ(camera["width"], 320);
  EXPECT_DOUBLE_EQ(camera["depth_scale"].get<double>(), 0.1);
  const nlohmann::json info = read_json_file(reference() / "bop" / "models" / "models_info.json");
  // The cracker box (obj 2) is 60 x 158 x 210 mm: size and diameter in millimetres.
  EXPECT_NEAR(info["2"]["size_z"].get<double>(), 210.0, 1e-6);
  EXPECT_NEAR(info["2"]["diameter"].get<double>(), std::sqrt(60.0 * 60 + 158 * 158 + 210 * 210),
              1e-3);
  EXPECT_EQ(info["2"]["symmetries_discrete"].size(), 3u);
  for (std::size_t n = 0; n < t.size(); ++n) {
    const fs::path scene = reference() / "bop" / "train" / ([&] {
                             char b[16];
                             std::snprintf(b, sizeof(b), "%06d", t.bop_scene_id[n]);
                             return std::string(b);
                           })();
    const std::string im = std::to_string(t.bop_im_id[n]);
    const nlohmann::json gt = read_json_file(scene / "scene_gt.json")[im][0];
    const nlohmann::json gi = read_json_file(scene / "scene_gt_info.json")[im][0];
    const nlohmann::json cam = read_json_file(scene / "scene_camera.json")[im];
    EXPECT_EQ(gt["obj_id"].get<int>(), t.object_id[n]);
    for (int r = 0; r < 3; ++r) {
      EXPECT_NEAR(gt["cam_t_m2c"][r].get<double>(), 1000.0 * t.T_cam_object[n * 16 + 4 * r + 3],
                  1e-9);
    }
    EXPECT_NEAR(gi["visib_fract"].get<double>(), t.visible_fraction[n], 1e-12);
    EXPECT_LE(gi["px_count_visib"].get<int>(), gi["px_count_all"].get<int>());
    EXPECT_LE(gi["px_count_valid"].get<int>(), gi["px_count_all"].get<int>());
    EXPECT_EQ(cam["depth_scale"].get<double>(), 0.1);
    // cam_t_w2c in mm: the camera sits 0.55-0.75 m from the target.
    const Eigen::Vector3d t_w2c(cam["cam_t_w2c"][0], cam["cam_t_w2c"][1], cam["cam_t_w2c"][2]);
    EXPECT_GT(t_w2c.norm(), 400.0);
    EXPECT_LT(t_w2c.norm(), 2000.0);
  }
}

TEST_F(Dataset, ThreeShardsWithTwoWorkersMergeToTheSameSamples) {
  // Through the binary: its worker processes start before anything renders. Chunks of 2 give
  // each shard two chunks, so both workers run.
  TempDir dir;
  const std::string split = (dir.path() / "split").string();
  std::string config = kConfig;
  config.replace(config.find("chunk_size: 4"), 13, "chunk_size: 2");
  write_text(dir.file("chunk2.yaml"), config);
  for (int k = 0; k < 3; ++k) {
    const std::string command = std::string(POSETRIAGE_BINARY) +
                                " generate --quiet --seed 7 --workers 2 --config " +
                                dir.file("chunk2.yaml") + " --out " + split + " --shard " +
                                std::to_string(k) + "/3 > " + dir.file("log") + " 2>&1";
    ASSERT_EQ(std::system(command.c_str()), 0) << read_bytes(dir.file("log"));
    EXPECT_NE(read_bytes(dir.file("log")).find("2 worker(s)"), std::string::npos)
        << read_bytes(dir.file("log"));
  }
  const std::string merged = (dir.path() / "merged").string();
  std::ostringstream report;
  dataset::merge_datasets({split}, merged, report);
  const dataset::SampleTable a = read_table(reference_file());
  const dataset::SampleTable b = read_table(fs::path(merged) / "samples" / "shard-0000-of-0001.h5");
  expect_same_samples(a, b);
  // The BOP images the pointers name hold the same bytes.
  for (std::size_t n = 0; n < a.size(); ++n) {
    char sa[64], sb[64];
    std::snprintf(sa, sizeof(sa), "%06d/depth/%06d.png", a.bop_scene_id[n], a.bop_im_id[n]);
    std::snprintf(sb, sizeof(sb), "%06d/depth/%06d.png", b.bop_scene_id[n], b.bop_im_id[n]);
    const std::string da = read_bytes(reference() / "bop" / "train" / sa);
    EXPECT_FALSE(da.empty());
    EXPECT_EQ(da, read_bytes(fs::path(merged) / "bop" / "train" / sb))
        << "sample " << a.sample_index[n];
  }
  EXPECT_EQ(dataset::check_dataset(merged, report), 0) << report.str();
  // The split folder itself checks too, and merging into an existing folder is refused.
  EXPECT_EQ(dataset::check_dataset(split, report), 0) << report.str();
  EXPECT_THROW(dataset::merge_datasets({split}, merged, report), core::InputError);
}

TEST_F(Dataset, ResumesAfterSigkillWithoutLostOrDuplicatedSamples) {
  TempDir dir;
  const std::string out = (dir.path() / "killed").string();
  const std::string config = dir.file("dataset.yaml");
  write_text(config, kConfig);
  // Kill it as soon as its first chunk is committed.
  const fs::path first = fs::path(out) / ".chunks" / "shard-0000-of-0001" / "chunk-000000.h5";
  const pid_t pid = spawn_generate_until(config, out, first);
  ASSERT_GT(pid, 0);
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(fs::exists(first)) << "the run committed no chunk within 120 s";
  ASSERT_FALSE(fs::exists(fs::path(out) / "samples" / "shard-0000-of-0001.h5"))
      << "the run finished before it was killed: nothing was resumed";
  // The same command again continues from the committed chunks.
  const std::string command = std::string(POSETRIAGE_BINARY) + " generate --config " + config +
                              " --out " + out + " --seed 7 --quiet > " + dir.file("log") + " 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << read_bytes(dir.file("log"));
  EXPECT_NE(read_bytes(dir.file("log")).find("generated now"), std::string::npos);
  expect_same_samples(read_table(reference_file()),
                      read_table(fs::path(out) / "samples" / "shard-0000-of-0001.h5"));
  std::ostringstream report;
  EXPECT_EQ(dataset::check_dataset(out, report), 0) << report.str();
}

// Killed at random moments, twice per seed, then resumed: the shard file is byte-identical to
// the uninterrupted run of the same seed, and the folder passes its check. A kill that comes after
// the run has finished interrupts nothing, so that seed starts again from an empty folder with an
// earlier window: every one of the six kills lands inside a run, however fast the machine is.
TEST_F(Dataset, KilledAtRandomMomentsOverSeedsResumesToTheSameBytes) {
  TempDir dir;
  const std::string config = dir.file("dataset.yaml");
  write_text(config, kConfig);
  std::mt19937 rng(20261217);
  int latest_ms = 3500;  // a run takes about 2-4 s on a loaded machine
  int interrupted = 0;
  for (const int seed : {7, 8, 9}) {
    const fs::path uninterrupted =
        seed == 7 ? reference() : dir.path() / ("ref" + std::to_string(seed));
    if (seed != 7) generate(uninterrupted.string(), 0, 1, seed);
    const std::string out = (dir.path() / ("killed" + std::to_string(seed))).string();
    const fs::path shard = fs::path(out) / "samples" / "shard-0000-of-0001.h5";
    const std::string args = " generate --quiet --config " + config + " --out " + out + " --seed " +
                             std::to_string(seed);
    for (int kill = 0, draws = 0; kill < 2 && draws < 12; ++draws) {
      const int moment =
          std::uniform_int_distribution<int>(std::min(300, latest_ms / 2), latest_ms)(rng);
      const pid_t pid = ::fork();
      if (pid == 0) {
        ::execl("/bin/sh", "sh", "-c",
                ("exec " + std::string(POSETRIAGE_BINARY) + args + " >/dev/null 2>&1").c_str(),
                static_cast<char*>(nullptr));
        std::_Exit(127);
      }
      ASSERT_GT(pid, 0);
      std::this_thread::sleep_for(std::chrono::milliseconds(moment));
      ::kill(pid, SIGKILL);
      int status = 0;
      ::waitpid(pid, &status, 0);
      if (WIFSIGNALED(status)) {
        ++interrupted;
        ++kill;
      } else {
        // It had finished: start that seed again from nothing, and kill earlier.
        fs::remove_all(out);
        latest_ms = std::max(20, moment * 2 / 3);
      }
    }
    const std::string command =
        std::string(POSETRIAGE_BINARY) + args + " > " + dir.file("log") + " 2>&1";
    ASSERT_EQ(std::system(command.c_str()), 0) << read_bytes(dir.file("log"));
    EXPECT_EQ(read_bytes(shard), read_bytes(uninterrupted / "samples" / "shard-0000-of-0001.h5"))
        << "seed " << seed;
    std::ostringstream report;
    EXPECT_EQ(dataset::check_dataset(out, report), 0) << report.str();
  }
  EXPECT_EQ(interrupted, 6);
}

// A disk that fills up (a tmpfs of 600 KiB in a private mount namespace, for a dataset of about
// 1 MiB): one clear error, nothing committed is corrupt, and once space is freed the same command
// resumes to the bytes of the uninterrupted run.
TEST_F(Dataset, AFullDiskFailsCleanlyAndResumesOnceSpaceIsFreed) {
  TempDir dir;
  write_text(dir.file("d.yaml"), kConfig);
  fs::create_directory(dir.path() / "mnt");
  const std::string generate_command = std::string(POSETRIAGE_BINARY) +
                                       " generate --quiet --seed 7 --config " + dir.file("d.yaml") +
                                       " --out \"$M/out\"";
  const std::string script =
      "set -u; M=" + dir.file("mnt") + "; D=" + dir.path().string() + "; " +
      "mount -t tmpfs -o size=600k tmpfs \"$M\" || exit 90; " + generate_command +
      " > \"$D/out1\" 2> \"$D/err1\"; echo $? > \"$D/rc1\"; cp -a \"$M/out\" \"$D/full\"; " +
      "mount -o remount,size=64m \"$M\" || exit 91; " + generate_command +
      " > \"$D/out2\" 2> \"$D/err2\"; echo $? > \"$D/rc2\"; cp -a \"$M/out\" \"$D/resumed\"";
  write_text(dir.file("full_disk.sh"), script);
  // Root mounts in a private namespace; otherwise an unprivileged user namespace is tried.
  int status =
      std::system(("unshare -m bash " + dir.file("full_disk.sh") + " 2>/dev/null").c_str());
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    status = std::system(("unshare -rm bash " + dir.file("full_disk.sh")).c_str());
  }
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
      << "this test needs a tmpfs mount in a private mount namespace (unshare -m as root, or "
         "unshare -rm)";
  // The full disk: exit 2, one message saying so.
  EXPECT_EQ(testing::read_text(dir.file("rc1")), "2\n") << testing::read_text(dir.file("err1"));
  const std::string err = testing::read_text(dir.file("err1"));
  EXPECT_EQ(err.rfind("posetriage: error: ", 0), 0u) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_TRUE(err.find("disk full") != std::string::npos ||
              err.find("No space left") != std::string::npos)
      << err;
  // What the full disk holds: no shard, and every committed chunk reads whole.
  EXPECT_FALSE(fs::exists(dir.path() / "full" / "samples" / "shard-0000-of-0001.h5"));
  std::size_t chunks = 0;
  for (const auto& entry : fs::recursive_directory_iterator(dir.path() / "full")) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file() || name.rfind("chunk-", 0) != 0 ||
        entry.path().extension() != ".h5")
      continue;
    EXPECT_NO_THROW(dataset::SampleTable::read(dataset::H5File::open(entry.path().string())))
        << entry.path();
    ++chunks;
  }
  EXPECT_LT(chunks, 3u);  // the disk filled before the run could finish
  // Space freed: the same command finishes, byte-identical to the uninterrupted run.
  EXPECT_EQ(testing::read_text(dir.file("rc2")), "0\n") << testing::read_text(dir.file("err2"));
  EXPECT_EQ(read_bytes(dir.path() / "resumed" / "samples" / "shard-0000-of-0001.h5"),
            read_bytes(reference_file()));
  std::ostringstream report;
  EXPECT_EQ(dataset::check_dataset((dir.path() / "resumed").string(), report), 0) << report.str();
}

TEST_F(Dataset, ASecondRunOfTheSameShardIsRefusedWhileTheFirstWrites) {
  TempDir dir;
  const std::string out = (dir.path() / "busy").string();
  const std::string config = dir.file("dataset.yaml");
  write_text(config, kConfig);
  const pid_t pid =
      spawn_generate_until(config, out, fs::path(out) / ".chunks" / "shard-0000-of-0001" / ".lock");
  ASSERT_GT(pid, 0);
  const std::string second = std::string(POSETRIAGE_BINARY) +
                             " generate --quiet --seed 7 --config " + config + " --out " + out +
                             " > /dev/null 2> " + dir.file("err");
  const int status = std::system(second.c_str());
  int first = 0;
  ::waitpid(pid, &first, 0);
  ASSERT_TRUE(WIFEXITED(first) && WEXITSTATUS(first) == 0);
  if (fs::exists(fs::path(out) / "samples" / "shard-0000-of-0001.h5") && WEXITSTATUS(status) == 0) {
    // The first run finished before the second started: then the second found the shard done.
    SUCCEED();
  } else {
    EXPECT_EQ(WEXITSTATUS(status), 2);
    EXPECT_NE(read_bytes(dir.file("err")).find("another run of shard-0000-of-0001"),
              std::string::npos)
        << read_bytes(dir.file("err"));
  }
  std::ostringstream report;
  EXPECT_EQ(dataset::check_dataset(out, report), 0) << report.str();
}

TEST_F(Dataset, RefusesAFolderHoldingAnotherDataset) {
  TempDir dir;
  const std::string out = (dir.path() / "copy").string();
  fs::copy(reference(), out, fs::copy_options::recursive);
  try {
    generate(out, 0, 1, 6);  // another seed
    FAIL() << "mixed two datasets";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("holds a different dataset (seed 7, this run 6)"),
              std::string::npos)
        << e.what();
  }
  // A non-empty folder that is no dataset is refused too.
  fs::create_directories(dir.path() / "other");
  write_text(dir.file("other/notes.txt"), "x");
  EXPECT_THROW(generate(dir.file("other")), core::InputError);
  // A finished shard is not generated again.
  generate(out);
  EXPECT_EQ(read_bytes(reference_file()),
            read_bytes(fs::path(out) / "samples" / "shard-0000-of-0001.h5"));
}

TEST_F(Dataset, WorkersCannotForkFromAProcessThatRendered) {
  TempDir dir;  // the suite's fixture has rendered in this process already
  try {
    dataset::GenerateOptions o;
    o.out = (dir.path() / "w").string();
    o.workers = 2;
    o.progress = false;
    std::ostringstream report;
    dataset::generate_dataset(config::parse_scene_config(kConfig, "test config"), o, report);
    FAIL() << "forked workers after rendering";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("worker processes must be started before"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(dir.path() / "w"));
}

TEST_F(Dataset, CheckFindsCorruption) {
  TempDir dir;
  const fs::path copy = dir.path() / "copy";
  fs::copy(reference(), copy, fs::copy_options::recursive);
  // A BOP pose that no longer matches the samples.
  const fs::path gt_file = copy / "bop" / "train" / "000000" / "scene_gt.json";
  nlohmann::json gt = read_json_file(gt_file);
  gt["0"][0]["cam_t_m2c"][0] = gt["0"][0]["cam_t_m2c"][0].get<double>() + 5.0;
  write_text(gt_file.string(), gt.dump());
  std::ostringstream report;
  EXPECT_GE(dataset::check_dataset(copy.string(), report), 1);
  EXPECT_NE(report.str().find("differ from T_cam_object"), std::string::npos) << report.str();
  // A shard file whose bytes changed.
  fs::copy(reference() / "bop", copy / "bop",
           fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  std::string bytes = read_bytes(copy / "samples" / "shard-0000-of-0001.h5");
  bytes[bytes.size() / 2] ^= 0x5a;
  write_text((copy / "samples" / "shard-0000-of-0001.h5").string(), bytes);
  std::ostringstream second;
  EXPECT_GE(dataset::check_dataset(copy.string(), second), 1);
  EXPECT_NE(second.str().find("sha256 differs"), std::string::npos) << second.str();
  // Not a dataset at all.
  EXPECT_THROW(dataset::check_dataset(dir.file("nowhere"), report), core::InputError);
}

// Every image a sample names is decoded: random bytes, a truncated file or an 8-bit image where
// 16-bit depth belongs are found (before, a depth PNG of random bytes passed the check).
TEST_F(Dataset, CheckDecodesEveryImage) {
  TempDir dir;
  const fs::path copy = dir.path() / "copy";
  fs::copy(reference(), copy, fs::copy_options::recursive);
  const fs::path depth = copy / "bop" / "train" / "000000" / "depth" / "000000.png";
  const fs::path rgb = copy / "bop" / "train" / "000000" / "rgb" / "000000.png";
  std::mt19937 rng(3);
  std::string noise(read_bytes(depth).size(), '\0');
  for (char& c : noise) c = static_cast<char>(rng());
  write_text(depth.string(), noise);
  std::ostringstream report;
  EXPECT_GE(dataset::check_dataset(copy.string(), report), 1);
  EXPECT_NE(report.str().find(depth.string() + ": is not a PNG image"), std::string::npos)
      << report.str();
  // The PNG signature kept, the data cut: found when the rows are read.
  const std::string original =
      read_bytes(reference() / "bop" / "train" / "000000" / "depth" / "000000.png");
  write_text(depth.string(), original.substr(0, original.size() / 2));
  std::ostringstream cut;
  EXPECT_GE(dataset::check_dataset(copy.string(), cut), 1);
  EXPECT_NE(cut.str().find("cannot decode the PNG image"), std::string::npos) << cut.str();
  // An RGB image where the depth belongs: a PNG, but not 16-bit single-channel.
  fs::copy_file(rgb, depth, fs::copy_options::overwrite_existing);
  std::ostringstream kind;
  EXPECT_GE(dataset::check_dataset(copy.string(), kind), 1);
  EXPECT_NE(kind.str().find("expected 1 of 16"), std::string::npos) << kind.str();
}

// merge verifies every input shard against its folder's manifest and refuses two different
// copies of one shard; before, a corrupt shard was merged and the result then passed its check.
TEST_F(Dataset, MergeRefusesCorruptAndConflictingShards) {
  TempDir dir;
  const fs::path copy = dir.path() / "copy";
  fs::copy(reference(), copy, fs::copy_options::recursive);
  const fs::path shard = copy / "samples" / "shard-0000-of-0001.h5";
  std::string bytes = read_bytes(shard);
  bytes[bytes.size() / 2] ^= 0x5a;
  write_text(shard.string(), bytes);
  std::ostringstream report;
  try {
    dataset::merge_datasets({copy.string()}, dir.file("merged"), report);
    FAIL() << "merged a corrupt shard";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(shard.string() + ": sha256 differs"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(dir.file("merged")));
  // The same shard, both copies matching their own manifests, but different: refused.
  const fs::path other = dir.path() / "other";
  fs::copy(reference(), other, fs::copy_options::recursive);
  fs::copy_file(reference_file(), shard, fs::copy_options::overwrite_existing);
  nlohmann::json manifest = read_json_file(other / "manifest.json");
  const fs::path other_shard = other / "samples" / "shard-0000-of-0001.h5";
  write_text(other_shard.string(), bytes);  // another file, recorded as if it were the right one
  manifest["shard_files"][0]["sha256"] = io::sha256_file(other_shard.string());
  write_text((other / "manifest.json").string(), manifest.dump(2));
  try {
    dataset::merge_datasets({copy.string(), other.string()}, dir.file("merged"), report);
    FAIL() << "took one of two different copies of a shard";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("conflicts with shard 0"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir.file("merged")));
  // A copy identical to the first is fine.
  dataset::merge_datasets({copy.string(), reference().string()}, dir.file("merged"), report);
  EXPECT_EQ(dataset::check_dataset(dir.file("merged"), report), 0) << report.str();
  // A corrupt image in an input is found by the check of the merged result, and nothing is kept.
  const fs::path depth = copy / "bop" / "train" / "000000" / "depth" / "000000.png";
  write_text(depth.string(), "not a png");
  try {
    dataset::merge_datasets({copy.string()}, dir.file("merged2"), report);
    FAIL() << "merged a corrupt image";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fails its check"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir.file("merged2")));
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path().string().find(".partial"), std::string::npos) << entry.path();
  }
}

TEST(GenerateStereo, TheActiveStereoSensorFillsADatasetThatChecks) {
  TempDir dir;
  std::string config = kConfig;
  config += "sensor: {model: stereo}\n";
  config.replace(config.find("num_samples: 12"), 15, "num_samples: 2");
  dataset::GenerateOptions o;
  o.out = (dir.path() / "stereo").string();
  o.progress = false;
  std::ostringstream report;
  dataset::generate_dataset(config::parse_scene_config(config, "stereo config"), o, report);
  const dataset::SampleTable t =
      read_table(dir.path() / "stereo" / "samples" / "shard-0000-of-0001.h5");
  EXPECT_EQ(t.size(), 2u) << report.str();
  EXPECT_NE(read_bytes(dir.path() / "stereo" / "config.yaml").find("model: stereo"),
            std::string::npos);
  EXPECT_EQ(dataset::check_dataset(o.out, report), 0) << report.str();
}

TEST(GenerateGraspLabels, EverySampleGetsTheOutcomeOfAGraspWithItsIcpEstimate) {
  TempDir dir;
  std::string config = kConfig;
  config.replace(config.find("num_samples: 12"), 15, "num_samples: 8");
  config += "  grasp_labels: true\n";
  // Clean scenes start near the truth (the near protocol): the assertion below is about labels
  // of estimates that converged, not about ICP's basin from the default protocol's far starts.
  config += "cases:\n  hypothesis:\n    none: {translation: [0, 0.01], rotation: [0, 0.1745]}\n";
  dataset::GenerateOptions o;
  o.out = (dir.path() / "grasp").string();
  o.seed = 7;
  o.progress = false;
  std::ostringstream report;
  dataset::generate_dataset(config::parse_scene_config(config, "grasp config"), o, report);
  const dataset::SampleTable t =
      read_table(dir.path() / "grasp" / "samples" / "shard-0000-of-0001.h5");
  ASSERT_EQ(t.size(), 8u);
  int none = 0;
  for (std::size_t n = 0; n < t.size(); ++n) {
    // Both targets are boxes the gripper fits, so every sample has a label.
    EXPECT_TRUE(t.grasp_outcome[n] == 0 || t.grasp_outcome[n] >= 2) << int(t.grasp_outcome[n]);
    if (t.error_case[n] == 0) {
      ++none;
      EXPECT_EQ(t.grasp_outcome[n], 0) << "a clean scene's ICP estimate must pick the object";
      EXPECT_GT(t.grasp_lift[n], 0.05);
    }
    if (t.grasp_outcome[n] == 0) {
      EXPECT_GT(t.grasp_lift[n], 0.05);
    }
  }
  EXPECT_GT(none, 0);  // seed 7 draws clean scenes among the first 8
  EXPECT_EQ(dataset::check_dataset(o.out, report), 0) << report.str();
  EXPECT_NE(report.str().find("grasp success"), std::string::npos) << report.str();
}

TEST(SceneConfig, BadInputNamesTheKey) {
  const auto error_of = [](const std::string& yaml) {
    try {
      config::parse_scene_config(yaml, "cfg.yaml");
    } catch (const core::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error_of("dataset: {colour: 3}"), "cfg.yaml: dataset.colour unknown key");
  EXPECT_EQ(error_of("dataset: {objects: []}"),
            "cfg.yaml: dataset.objects is empty: name at least one object (or leave the key out)");
  EXPECT_EQ(
      error_of("dataset: {case_weights: {none: 0, noise: 0, bad_init: 0, occlusion: 0}}"),
      "cfg.yaml: dataset.case_weights sum to 0: give at least one error case a positive weight");
  EXPECT_EQ(error_of("dataset: {case_weights: {noise: -1}}"),
            "cfg.yaml: dataset.case_weights.noise must be a finite weight >= 0");
  EXPECT_EQ(error_of("dataset: {points: 8}"),
            "cfg.yaml: dataset.points must be in [16, 1000000], got 8");
  EXPECT_EQ(error_of("dataset: {chunk_size: 0}"),
            "cfg.yaml: dataset.chunk_size must be in [1, 100000], got 0");
  EXPECT_NE(error_of("dataset: {objects: [teapot]}").find("dataset.objects: object"),
            std::string::npos);
  EXPECT_EQ(error_of("scene: {width: 2}"), "cfg.yaml: scene.width must be in [16, 4096]");
  EXPECT_EQ(error_of("icp: {max_iterations: -1}"),
            "cfg.yaml: icp.max_iterations must be >= 0, got -1");
}

TEST(SceneConfig, ShippedConfigRoundTripsThroughItsYaml) {
  const config::SceneConfig a =
      config::load_scene_config(std::string(POSETRIAGE_SOURCE_DIR) + "/configs/dataset.yaml");
  const config::SceneConfig b = config::parse_scene_config(config::to_yaml(a), "round trip");
  EXPECT_EQ(config::to_yaml(a), config::to_yaml(b));
  EXPECT_EQ(config::config_hash(a), config::config_hash(b));
  EXPECT_EQ(a.dataset.objects.size(), 6u);
  config::SceneConfig c = a;
  c.dataset.case_weights[2] = 2.0;
  EXPECT_NE(config::config_hash(a), config::config_hash(c));
}

}  // namespace
}  // namespace posetriage::experiments

namespace posetriage::experiments {
namespace {

// The binary with shell words `args`; exit code and stderr.
std::pair<int, std::string> run_binary(const std::string& args, const TempDir& dir) {
  const std::string err = dir.file("stderr");
  const int status =
      std::system((std::string(POSETRIAGE_BINARY) + " " + args + " > /dev/null 2> " + err).c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_bytes(err)};
}

TEST(GenerateCommand, BadShardsWorkersAndConfigsFailCleanly) {
  TempDir dir;
  write_text(dir.file("d.yaml"), kConfig);
  const std::string base =
      "generate --quiet --config " + dir.file("d.yaml") + " --out " + dir.file("out");
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {" --shard 3/3", "--shard: K/M needs 0 <= K < M, got '3/3'"},
           {" --shard 1", "--shard: must be K/M (e.g. 0/4), got '1'"},
           {" --shard 1/x", "--shard: must be K/M (e.g. 0/4), got '1/x'"},
           {" --workers 0", "--workers: must be in [1, 256]"},
           {" --sensor sonar", "--sensor: must be parametric or stereo, got 'sonar'"}}) {
    const auto [code, err] = run_binary(base + args, dir);
    EXPECT_EQ(code, 2) << args;
    EXPECT_NE(err.find(message), std::string::npos) << args << ": " << err;
    EXPECT_FALSE(fs::exists(dir.file("out"))) << args;
  }
  write_text(dir.file("bad.yaml"), "dataset: {points: 4}\n");
  const auto [code, err] =
      run_binary("generate --config " + dir.file("bad.yaml") + " --out " + dir.file("out"), dir);
  EXPECT_EQ(code, 2);
  EXPECT_NE(err.find("dataset.points must be in [16, 1000000], got 4"), std::string::npos) << err;
  // An output path under a regular file cannot be created.
  write_text(dir.file("file"), "x");
  const auto [code2, err2] =
      run_binary(base.substr(0, base.find(" --out")) + " --out " + dir.file("file") + "/ds", dir);
  EXPECT_EQ(code2, 2);
  EXPECT_NE(err2.find("cannot create"), std::string::npos) << err2;
}

TEST(GenerateCommand, AFullDiskFailsCleanlyAndCommitsNothing) {
  // A file size limit of 16 KiB stands in for a full disk: the first RGB image or chunk file
  // cannot be written completely.
  TempDir dir;
  write_text(dir.file("d.yaml"), kConfig);
  const std::string out = dir.file("out");
  const std::string command = "ulimit -f 16; " + std::string(POSETRIAGE_BINARY) +
                              " generate --quiet --config " + dir.file("d.yaml") + " --out " + out +
                              " > /dev/null 2> " + dir.file("stderr");
  const int status = std::system(("bash -c '" + command + "'").c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2) << read_bytes(dir.file("stderr"));
  const std::string err = read_bytes(dir.file("stderr"));
  EXPECT_EQ(err.rfind("posetriage: error: ", 0), 0u) << err;  // one message, nothing before it
  EXPECT_NE(err.find("write failed (disk full or not writable?)"), std::string::npos) << err;
  // No chunk, no scene folder, no shard file: nothing half written is left as committed.
  std::size_t committed = 0;
  for (const auto& entry : fs::recursive_directory_iterator(out)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = entry.path().filename().string();
    committed += name.rfind("chunk-", 0) == 0 || name.rfind("shard-", 0) == 0 ||
                 name.find("partial") != std::string::npos;
  }
  EXPECT_EQ(committed, 0u);
  EXPECT_TRUE(fs::is_empty(fs::path(out) / "bop" / "train"));
}

}  // namespace
}  // namespace posetriage::experiments
