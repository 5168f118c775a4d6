#include "core/io/ply_format.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "core/error.hpp"
#include "core/geometry/mesh.hpp"
#include "core/io/cloud_io.hpp"
#include "core/io/mesh_io.hpp"
#include "core/io/model_io.hpp"
#include "core/io/obj_format.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::core::io {
namespace {

using testing::TempDir;
using testing::write_text;

const std::string kVertexHeader =
    "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float "
    "z\n";
const std::string kFaceHeader =
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
const std::string kVertices = "0 0 0\n1 0 0\n1 2 0\n0 2 0\n";

// The message of the InputError `parse_ply` throws for `bytes`, or "" if it does not throw.
std::string error_of(const std::string& bytes) {
  try {
    parse_ply(bytes, "bad.ply");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(PlyFormat, QuadIsTriangulatedAsAFan) {
  const PlyContents ply =
      parse_ply(kVertexHeader + kFaceHeader + kVertices + "4 0 1 2 3\n", "quad.ply");
  ASSERT_EQ(ply.vertices.size(), 4u);
  ASSERT_EQ(ply.triangles.size(), 2u);
  EXPECT_EQ(ply.triangles[0], Eigen::Vector3i(0, 1, 2));
  EXPECT_EQ(ply.triangles[1], Eigen::Vector3i(0, 2, 3));
  EXPECT_EQ(ply.declared_faces, 1);
}

// The defects a fuzzed or careless file had: each is one InputError naming the file.
TEST(PlyFormat, MalformedFacesAreErrorsNotCrashes) {
  const std::string head = kVertexHeader + kFaceHeader + kVertices;
  const std::pair<std::string, std::string> cases[] = {
      {head + "3 0 1 4\n", "outside [0, 4)"},              // index equal to the vertex count
      {head + "3 0 1 -1\n", "outside [0, 4)"},             // negative index
      {head + "3 0 1 2000000000\n", "outside [0, 4)"},     // far out of range
      {head + "9 0 1 2\n", "more than the record holds"},  // list count larger than the line
      {head + "2 0 1\n", "at least 3"},
      {head + "3 0 1 2 3\n", "more values on the line"},
      {head + "3 0 1 x\n", "not a value"},
      {head, "ends before this record"},
  };
  for (const auto& [bytes, expected] : cases) {
    const std::string message = error_of(bytes);
    EXPECT_NE(message.find("bad.ply"), std::string::npos) << bytes;
    EXPECT_NE(message.find(expected), std::string::npos) << message;
  }
}

TEST(PlyFormat, DeclaredCountsAreCheckedAgainstTheFileSize) {
  // 2^32 + 1 vertices does not fit the index type; 10^8 vertices do not fit a 1.3 KB file.
  const std::string huge =
      "ply\nformat binary_little_endian 1.0\nelement vertex 4294967297\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  EXPECT_NE(error_of(huge).find("count in [0,"), std::string::npos) << error_of(huge);
  std::string big =
      "ply\nformat binary_little_endian 1.0\nelement vertex 100000000\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  big.resize(1300, '\0');
  EXPECT_NE(error_of(big).find("more than the file"), std::string::npos) << error_of(big);
  std::string ascii =
      "ply\nformat ascii 1.0\nelement vertex 100000000\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  ascii.resize(1300, ' ');
  EXPECT_NE(error_of(ascii).find("more than the file"), std::string::npos) << error_of(ascii);
  // A face list claiming more indices than the binary body holds.
  std::string faces =
      "ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uint int vertex_indices\nend_header\n";
  const std::uint32_t count = 0xffffffffu;
  faces.append(reinterpret_cast<const char*>(&count), 4);
  EXPECT_NE(error_of(faces).find("more than the record holds"), std::string::npos)
      << error_of(faces);
}

TEST(PlyFormat, MalformedHeadersAreErrors) {
  const std::pair<std::string, std::string> cases[] = {
      {"", "no 'ply' magic"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", "no end_header"},
      {"ply\nelement vertex 0\nend_header\n", "no format line"},
      {"ply\nformat ascii 2.0\nend_header\n", "format <encoding> 1.0"},
      {"ply\nformat ascii 1.0\nproperty float x\nend_header\n", "before any element"},
      {"ply\nformat ascii 1.0\nelement vertex -3\nend_header\n", "count in [0,"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n", "unknown type"},
      {"ply\nformat ascii 1.0\nelement face 1\nproperty list float int "
       "vertex_indices\nend_header\n",
       "integer type"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nend_header\n1\n", "no properties"},
      {"ply\nformat ascii 1.0\nbogus\nend_header\n", "unknown keyword"},
  };
  for (const auto& [bytes, expected] : cases) {
    const std::string message = error_of(bytes);
    EXPECT_NE(message.find(expected), std::string::npos) << bytes << " -> " << message;
  }
}

// The same mesh written by hand in all three encodings, with types beyond float and an extra
// element before the vertices, reads back to the same numbers.
TEST(PlyFormat, BinaryEncodingsAndTypesMatchAscii) {
  const double xs[3][3] = {{0.5, -1.25, 2.0}, {1.0, 0.0, -0.125}, {3.0, 4.0, 5.5}};
  auto binary = [&](bool little) {
    std::string s = std::string("ply\nformat ") +
                    (little ? "binary_little_endian" : "binary_big_endian") +
                    " 1.0\ncomment made by hand\nelement camera 1\nproperty uchar id\n"
                    "element vertex 3\nproperty double x\nproperty float y\nproperty short nx\n"
                    "property double z\nelement face 1\nproperty uchar flags\n"
                    "property list ushort uint vertex_indices\nend_header\n";
    auto put = [&](const void* p, std::size_t n) {
      std::string raw(static_cast<const char*>(p), n);
      const std::uint16_t one = 1;
      const bool host_little = *reinterpret_cast<const unsigned char*>(&one) == 1;
      if (host_little != little) std::reverse(raw.begin(), raw.end());
      s += raw;
    };
    const unsigned char id = 7;
    put(&id, 1);
    for (const auto& v : xs) {
      const double x = v[0], z = v[2];
      const float y = static_cast<float>(v[1]);
      const std::int16_t nx = -3;
      put(&x, 8), put(&y, 4), put(&nx, 2), put(&z, 8);
    }
    const unsigned char flags = 1;
    const std::uint16_t n = 3;
    put(&flags, 1), put(&n, 2);
    for (std::uint32_t i : {2u, 1u, 0u}) put(&i, 4);
    return s;
  };
  const std::string ascii =
      "ply\nformat ascii 1.0\nelement camera 1\nproperty uchar id\nelement vertex 3\nproperty "
      "double x\n"
      "property float y\nproperty short nx\nproperty double z\nelement face 1\nproperty uchar "
      "flags\n"
      "property list ushort uint vertex_indices\nend_header\n7\r\n0.5 -1.25 -3 2.0\n1 0 -3 -0.125\n"
      "3 4 -3 5.5\n1 3 2 1 0\n";
  for (const std::string& bytes : {ascii, binary(true), binary(false)}) {
    const PlyContents ply = parse_ply(bytes, "hand.ply");
    ASSERT_EQ(ply.vertices.size(), 3u);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(ply.vertices[i], Eigen::Vector3d(xs[i][0], xs[i][1], xs[i][2]));
    }
    ASSERT_EQ(ply.triangles.size(), 1u);
    EXPECT_EQ(ply.triangles[0], Eigen::Vector3i(2, 1, 0));
  }
  // Cut anywhere inside the body, the binary files are an error, never a crash.
  const std::string whole = binary(true);
  const std::size_t body = whole.find("end_header\n") + 11;
  for (std::size_t n = body; n < whole.size(); ++n) {
    EXPECT_NE(error_of(whole.substr(0, n)), "") << n;
  }
}

// A face element before the vertices is read; its indices are checked against all vertices.
TEST(PlyFormat, FacesBeforeVertices) {
  const std::string bytes =
      "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_index\n"
      "element vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
      "3 0 1 2\n0 0 0\n1 0 0\n0 1 0\n";
  EXPECT_EQ(parse_ply(bytes, "f.ply").triangles.size(), 1u);
}

// Through the public readers, as `register --model` calls them: the malformed mesh is one
// InputError naming the file, from load_mesh and from load_model_points alike.
TEST(PlyFormat, ModelReadersRefuseMalformedMeshes) {
  TempDir dir;
  const std::string path = dir.file("model.ply");
  write_text(path, kVertexHeader + kFaceHeader + kVertices + "3 0 1 4\n");
  for (int reader = 0; reader < 2; ++reader) {
    try {
      if (reader == 0) load_mesh(path);
      if (reader == 1) load_model_points(path, 100, 1);
      FAIL() << reader;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("outside [0, 4)"), std::string::npos) << e.what();
    }
  }
  // A valid file through the same path.
  write_text(path, kVertexHeader + kFaceHeader + kVertices + "4 0 1 2 3\n");
  EXPECT_NEAR(load_mesh(path).area(), 2.0, 1e-9);
}

TEST(ObjFormat, GroupsFacesAndReferences) {
  const std::string text =
      "# two parts\nmtllib x.mtl\nv 0 0 0\nv 1 0 0\nv 1 2 0\nv 0 2 0 1.0\nvt 0 0\nvn 0 0 1\n"
      "o first\nf 1/1/1 2/1/1 3/1/1\ng second part\ns 1\nf -4//1 -2//1 -1//1\nf 1 2 3 4\n";
  const ObjContents obj = parse_obj(text, "two.obj");
  ASSERT_EQ(obj.mesh.vertices.size(), 4u);
  ASSERT_EQ(obj.mesh.triangles.size(), 4u);
  EXPECT_EQ(obj.mesh.triangles[1], Eigen::Vector3i(0, 2, 3));
  EXPECT_EQ(obj.part_names, (std::vector<std::string>{"first", "second part"}));
  EXPECT_EQ(obj.triangle_part, (std::vector<int>{0, 1, 1, 1}));
}

TEST(ObjFormat, BadReferencesAreErrorsNamingTheLine) {
  const std::pair<std::string, std::string> cases[] = {
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "line 4: vertex reference 4 outside"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "vertex reference 0"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 1 2\n", "vertex reference -4"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", "at least 3"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x/1\n", "not a vertex reference"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999\n", "not a vertex reference"},
      {"v 0 zero 0\n", "not a number"},
      {"v 0 0\n", "3 coordinates"},
  };
  for (const auto& [text, expected] : cases) {
    try {
      parse_obj(text, "bad.obj");
      ADD_FAILURE() << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.obj"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace posetriage::core::io
