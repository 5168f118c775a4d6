// The object catalog reader (experiments/config/render_config's parse_catalog, what a config's
// `objects.catalog` file goes through): any bytes as catalog YAML. Properties: no crash or
// sanitizer report; a bad catalog is a core::InputError; every object of an accepted one has a
// name and a positive mass.

#include <cstdlib>

#include "core/error.hpp"
#include "experiments/config/render_config.hpp"
#include "tests/fuzz/fuzz_input.hpp"

using namespace posetriage;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const scenes::ObjectCatalog catalog = experiments::config::parse_catalog(
        fuzz::text(data, size), "fuzz.yaml", "/nonexistent-mesh-dir");
    for (const scenes::ObjectSpec& o : catalog.objects) {
      if (o.name.empty() || !(o.mass > 0.0)) std::abort();
    }
  } catch (const core::InputError&) {
  }
  return 0;
}
