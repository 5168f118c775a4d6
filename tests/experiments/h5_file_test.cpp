// H5File: typed round trips, attributes, shapes, and the errors of missing or foreign data.

#include "experiments/dataset/h5_file.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::experiments {
namespace {

using testing::TempDir;

TEST(H5File, RoundTripsEveryTypeShapeAndAttribute) {
  TempDir dir;
  const std::string path = dir.file("t.h5");
  {
    dataset::H5File f = dataset::H5File::create(path);
    f.write<float>("/a/points", {1.5f, -2.0f, 3.25f, 4.0f, 5.0f, 6.0f}, {1, 2, 3});
    f.write<double>("/a/b/pose", {0.1, 0.2}, {2});
    f.write<std::int8_t>("/labels", {-1, 3}, {2});
    f.write<std::int32_t>("/ids", {7}, {1});
    f.write<std::uint8_t>("/flags", {255}, {1});
    f.write<std::uint64_t>("/big", {~0ull}, {1});
    f.write<double>("/empty", {}, {0, 3});
    f.set_attribute("/", "format", std::string("x y"));
    f.set_attribute("/a/points", "n", std::int64_t{-42});
    f.set_attribute("/", "blank", std::string());
    f.close();
  }
  const dataset::H5File f = dataset::H5File::open(path);
  std::vector<std::size_t> dims;
  EXPECT_EQ(f.read<float>("/a/points", &dims),
            (std::vector<float>{1.5f, -2.0f, 3.25f, 4.0f, 5.0f, 6.0f}));
  EXPECT_EQ(dims, (std::vector<std::size_t>{1, 2, 3}));
  EXPECT_EQ(f.read<double>("/a/b/pose"), (std::vector<double>{0.1, 0.2}));
  EXPECT_EQ(f.read<std::int8_t>("/labels"), (std::vector<std::int8_t>{-1, 3}));
  EXPECT_EQ(f.read<std::uint64_t>("/big"), (std::vector<std::uint64_t>{~0ull}));
  EXPECT_EQ(f.shape("/empty"), (std::vector<std::size_t>{0, 3}));
  EXPECT_TRUE(f.read<double>("/empty").empty());
  EXPECT_EQ(f.type("/a/points"), "float32");
  EXPECT_EQ(f.type("/labels"), "int8");
  EXPECT_EQ(f.type("/flags"), "uint8");
  EXPECT_EQ(f.type("/big"), "uint64");
  EXPECT_EQ(f.members("/"),
            (std::vector<std::string>{"a", "big", "empty", "flags", "ids", "labels"}));
  EXPECT_EQ(f.members("/a"), (std::vector<std::string>{"b", "points"}));
  EXPECT_EQ(f.string_attribute("/", "format"), "x y");
  EXPECT_EQ(f.string_attribute("/", "blank"), "");
  EXPECT_EQ(f.int_attribute("/a/points", "n"), -42);
  EXPECT_TRUE(f.exists("/a/b/pose"));
  EXPECT_FALSE(f.exists("/a/c/pose"));
}

TEST(H5File, ErrorsNameTheFileAndObject) {
  TempDir dir;
  const std::string path = dir.file("t.h5");
  {
    dataset::H5File f = dataset::H5File::create(path);
    f.write<double>("/x", {1, 2, 3}, {3});
    EXPECT_THROW(f.write<double>("/y", {1, 2}, {3}), core::InputError);  // size does not match
    EXPECT_THROW(f.write<double>("/x", {1}, {1}), core::InputError);     // exists already
    f.close();
  }
  const dataset::H5File f = dataset::H5File::open(path);
  try {
    f.read<double>("/nope");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": has no dataset '/nope'");
  }
  EXPECT_THROW(f.int_attribute("/x", "missing"), core::InputError);
  EXPECT_THROW(f.string_attribute("/x", "missing"), core::InputError);
  testing::write_text(dir.file("text.h5"), "not hdf5");
  try {
    dataset::H5File::open(dir.file("text.h5"));
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open as HDF5"), std::string::npos) << e.what();
  }
  EXPECT_THROW(dataset::H5File::create(dir.file("no/such/dir/x.h5")), core::InputError);
}

}  // namespace
}  // namespace posetriage::experiments
