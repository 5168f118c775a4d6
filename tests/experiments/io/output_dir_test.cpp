#include "experiments/io/output_dir.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "core/error.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::experiments::io {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;
using testing::write_text;

// Names in `dir` other than `keep` (siblings a run might have left behind).
std::vector<std::string> others(const TempDir& dir, const std::vector<std::string>& keep) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir.path())) {
    const std::string name = e.path().filename().string();
    if (std::find(keep.begin(), keep.end(), name) == keep.end()) out.push_back(name);
  }
  return out;
}

TEST(OutputDir, ANewFolderAppearsOnlyOnCommit) {
  TempDir dir;
  {
    OutputDir out(dir.file("report/"), false);
    EXPECT_EQ(out.target(), fs::path(dir.file("report")));
    write_text((out.dir() / "a.txt").string(), "a");
    EXPECT_FALSE(fs::exists(dir.file("report")));
    out.commit();
  }
  EXPECT_TRUE(fs::is_regular_file(dir.file("report/a.txt")));
  EXPECT_TRUE(others(dir, {"report"}).empty());
}

TEST(OutputDir, WithoutCommitNothingIsLeft) {
  TempDir dir;
  {
    OutputDir out(dir.file("report"), false);
    write_text((out.dir() / "a.txt").string(), "a");
  }
  EXPECT_TRUE(others(dir, {}).empty());
}

TEST(OutputDir, AnExistingEmptyFolderIsTaken) {
  TempDir dir;
  fs::create_directory(dir.file("empty"));
  OutputDir out(dir.file("empty"), false);
  write_text((out.dir() / "a.txt").string(), "a");
  out.commit();
  EXPECT_TRUE(fs::is_regular_file(dir.file("empty/a.txt")));
}

// A folder with contents, or a file, is never replaced without --force (and a file not even then).
TEST(OutputDir, OthersFilesAreKept) {
  TempDir dir;
  fs::create_directories(dir.file("full/sub"));
  write_text(dir.file("full/precious"), "keep me");
  write_text(dir.file("plain"), "a file");
  try {
    OutputDir out(dir.file("full"), false);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("already exists and is not empty"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("--force"), std::string::npos) << e.what();
  }
  for (const bool force : {false, true}) {
    try {
      OutputDir out(dir.file("plain"), force);
      FAIL();
    } catch (const core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("is not a folder"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(OutputDir("", false), core::InputError);
  EXPECT_TRUE(fs::is_regular_file(dir.file("full/precious")));
  EXPECT_TRUE(fs::is_directory(dir.file("full/sub")));
  EXPECT_TRUE(fs::is_regular_file(dir.file("plain")));
  EXPECT_TRUE(others(dir, {"full", "plain"}).empty());
}

TEST(OutputDir, ForceReplacesOnlyOnCommit) {
  TempDir dir;
  fs::create_directory(dir.file("full"));
  write_text(dir.file("full/precious"), "old");
  {
    OutputDir out(dir.file("full"), true);
    write_text((out.dir() / "new").string(), "new");
    EXPECT_TRUE(fs::exists(dir.file("full/precious")));  // a failure before commit keeps the old
  }
  EXPECT_TRUE(fs::exists(dir.file("full/precious")));
  {
    OutputDir out(dir.file("full"), true);
    write_text((out.dir() / "new").string(), "new");
    out.commit();
  }
  EXPECT_FALSE(fs::exists(dir.file("full/precious")));
  EXPECT_TRUE(fs::exists(dir.file("full/new")));
  EXPECT_TRUE(others(dir, {"full"}).empty());
}

TEST(OutputFile, AFolderIsNotAFile) {
  TempDir dir;
  fs::create_directory(dir.file("d"));
  EXPECT_THROW(check_output_file(dir.file("d")), core::InputError);
  EXPECT_THROW(check_output_file(dir.file("d/")), core::InputError);
  EXPECT_THROW(check_output_file(""), core::InputError);
  EXPECT_NO_THROW(check_output_file(dir.file("new/model.pt")));
  EXPECT_TRUE(fs::is_directory(dir.file("new")));
}

}  // namespace
}  // namespace posetriage::experiments::io
