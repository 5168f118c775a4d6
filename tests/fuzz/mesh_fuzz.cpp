// core::io::load_mesh on any bytes written as an .obj, .ply or .stl file (by the first bytes, see
// fuzz::sniff_extension). Properties: no crash or sanitizer report; a bad file is a
// core::InputError; every triangle of an accepted mesh indexes its vertices.

#include <cstdlib>

#include "core/error.hpp"
#include "core/geometry/mesh.hpp"
#include "core/io/mesh_io.hpp"
#include "tests/fuzz/fuzz_input.hpp"

using namespace posetriage;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string extension = fuzz::sniff_extension(fuzz::text(data, size));
  if (extension == ".pcd") extension = ".obj";
  try {
    const core::geometry::TriangleMesh mesh =
        core::io::load_mesh(fuzz::write_input(data, size, extension));
    const int n = static_cast<int>(mesh.vertices.size());
    for (const Eigen::Vector3i& t : mesh.triangles) {
      if ((t.array() < 0).any() || (t.array() >= n).any()) std::abort();
    }
  } catch (const core::InputError&) {
  }
  return 0;
}
