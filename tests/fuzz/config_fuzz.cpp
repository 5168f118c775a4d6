// The YAML config readers (experiments/config): any bytes as the text of a run config through
// the render, register and robot sections' readers (what `render`, `register`, `run` and
// `robot-server` read). Properties: no crash or sanitizer report; a bad config is a
// core::InputError; an accepted one prints as YAML. (Text, not a file: the readers' file entry
// point adds only the read; parse_scene_config is left out because it opens the catalog file
// a config names. Object catalogs: catalog_fuzz.cpp.)

#include "core/error.hpp"
#include "experiments/config/register_config.hpp"
#include "experiments/config/render_config.hpp"
#include "experiments/config/robot_config.hpp"
#include "experiments/config/yaml_reader.hpp"
#include "tests/fuzz/fuzz_input.hpp"

using namespace posetriage;
using namespace posetriage::experiments;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string yaml = fuzz::text(data, size);
  try {
    config::YamlReader root = config::YamlReader::load_text(yaml, "fuzz.yaml");
    config::RenderConfig render;
    config::read_render_sections(root, render);
    config::RegisterConfig registration;
    config::read_register_sections(root, registration);
    config::RobotSettings robot;
    config::read_robot_section(root.section("robot"), robot);
    root.finish();
    config::to_yaml(render);
    config::to_yaml(registration);
    config::to_yaml(robot);
  } catch (const core::InputError&) {
  }
  return 0;
}
