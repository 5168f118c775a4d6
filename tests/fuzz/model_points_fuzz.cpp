// core::io::load_model_points (register --model) on any bytes written as an .obj, .ply, .pcd or
// .stl file (by the first bytes, see fuzz::sniff_extension). Properties: no crash or sanitizer
// report; a bad file is a core::InputError; an accepted model has at least 3 finite points.

#include <cstdlib>

#include "core/error.hpp"
#include "core/io/model_io.hpp"
#include "tests/fuzz/fuzz_input.hpp"

using namespace posetriage;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const core::geometry::PointCloud model = core::io::load_model_points(
        fuzz::write_input(data, size, fuzz::sniff_extension(fuzz::text(data, size))), 64, 1);
    if (model.points.size() < 3) std::abort();
    for (const Eigen::Vector3d& p : model.points) {
      if (!p.allFinite()) std::abort();
    }
  } catch (const core::InputError&) {
  }
  return 0;
}
