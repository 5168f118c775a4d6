// The pose file reader (experiments/config/pose_file): any bytes as a file through
// load_pose_file, and as YAML text through read_pose. Properties: no crash or sanitizer report;
// a bad file is a core::InputError; an accepted pose is finite with a proper rotation.

#include <cstdlib>

#include "core/error.hpp"
#include "core/geometry/pose.hpp"
#include "experiments/config/pose_file.hpp"
#include "experiments/config/yaml_reader.hpp"
#include "tests/fuzz/fuzz_input.hpp"

using namespace posetriage;

namespace {

void check(const Eigen::Isometry3d& T) {
  if (!T.matrix().allFinite() || !core::geometry::is_rotation(T.linear(), 1e-6)) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    check(experiments::config::load_pose_file(fuzz::write_input(data, size, ".yaml")));
  } catch (const core::InputError&) {
  }
  try {
    experiments::config::YamlReader root =
        experiments::config::YamlReader::load_text(fuzz::text(data, size), "fuzz.yaml");
    check(experiments::config::read_pose(root));
    root.finish();
  } catch (const core::InputError&) {
  }
  return 0;
}
