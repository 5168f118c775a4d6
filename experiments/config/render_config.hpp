#pragma once

#include <array>
#include <string>

#include "scenes/object_spec.hpp"
#include "scenes/procedural.hpp"
#include "sim/sample.hpp"

namespace posetriage::experiments::config {

/// Everything `posetriage render` is configured with (configs/render.yaml).
struct RenderConfig {
  sim::SampleConfig sample;
  std::string catalog;   ///< extra object catalog (YAML); empty: the built-in scenes/objects.yaml
  std::string mesh_dir;  ///< folder of mesh objects (one sub-folder each); relative to the working
                         ///< directory
  scenes::ProceduralConfig
      procedural;  ///< procedural objects the catalog lists (objects.procedural)
};

/// Reads and validates a render config; absent keys keep their defaults. Throws core::InputError
/// naming the file and key.
RenderConfig load_render_config(const std::string& file);

class YamlReader;
/// Reads the sections scene, sensor, stereo, cases, objects and simulation of an open config
/// (for configs that hold more sections); the caller finishes `root`.
void read_render_sections(YamlReader& root, RenderConfig& config);

/// Reads a hypothesis section (`none`, `noise`, `bad_init`, `occlusion`, each with `translation`
/// and `rotation` as [min, max] in m and rad; absent cases and keys keep `offsets`' values) and
/// validates every range; the caller finishes `section`. Bad values fail naming the key.
void read_hypothesis_offsets(YamlReader& section, std::array<sim::HypothesisOffset, 4>& offsets);

/// The offsets as the YAML lines of a hypothesis section, each line starting with `indent`.
std::string hypothesis_offsets_yaml(const std::array<sim::HypothesisOffset, 4>& offsets,
                                    const std::string& indent);

/// The object catalog: the built-in one (scenes/objects.yaml, compiled in) plus `config.catalog`.
/// Mesh entries resolve against config.mesh_dir; one whose files are missing stays listed but
/// fails with a clear message when used.
scenes::ObjectCatalog load_catalog(const RenderConfig& config);

/// `names` (dataset.objects and the like) with the entry `procedural` replaced by every
/// procedural object the catalog lists, in seed order; `where` names the list in errors (the
/// entry with no configured procedural objects is an error).
std::vector<std::string> expand_object_names(const std::vector<std::string>& names,
                                             const scenes::ObjectCatalog& catalog,
                                             const std::string& where);

/// Parses catalog YAML text (`where` names it in errors).
scenes::ObjectCatalog parse_catalog(const std::string& yaml, const std::string& where,
                                    const std::string& mesh_dir);

/// The --case option: none, noise, bad_init or occlusion; throws core::InputError("--case", ...).
sim::ErrorCase parse_case_option(const std::string& text);

/// The --sensor option: "parametric" or "stereo" set the depth model, "" keeps the config's;
/// anything else throws core::InputError("--sensor", ...).
void apply_sensor_option(const std::string& text, sim::SampleConfig& sample);

/// The effective config as YAML text.
std::string to_yaml(const RenderConfig& config);

}  // namespace posetriage::experiments::config
