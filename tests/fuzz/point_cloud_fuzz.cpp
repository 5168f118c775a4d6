// core::io::read_point_cloud on any bytes written as a .ply or .pcd file (by the first bytes: "ply"
// makes a PLY file, anything else a PCD file). Properties: no crash or sanitizer report; a bad
// file is a core::InputError.

#include "core/error.hpp"
#include "core/io/cloud_io.hpp"
#include "tests/fuzz/fuzz_input.hpp"

using namespace posetriage;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string extension = fuzz::text(data, size).rfind("ply", 0) == 0 ? ".ply" : ".pcd";
  try {
    core::io::read_point_cloud(fuzz::write_input(data, size, extension));
  } catch (const core::InputError&) {
  }
  return 0;
}
