#include "experiments/config/yaml_reader.hpp"

#include <filesystem>
#include <utility>

namespace posetriage::experiments::config {

namespace {

// Parses with `load` (a file or a string) and checks that the root is a mapping or empty.
template <class Load>
YAML::Node load_root(const std::string& where, Load&& load) {
  YAML::Node root;
  try {
    root = load();
  } catch (const YAML::Exception& e) {
    throw core::InputError(
        where, "invalid YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (root && !root.IsNull() && !root.IsMap())
    throw core::InputError(where, "top level must be a mapping");
  return root.IsMap() ? root : YAML::Node();
}

}  // namespace

YamlReader YamlReader::load_file(const std::string& file) {
  if (!std::filesystem::is_regular_file(file)) throw core::InputError(file, "no such config file");
  return YamlReader(load_root(file, [&] { return YAML::LoadFile(file); }), file, "");
}

YamlReader YamlReader::load_text(const std::string& yaml, const std::string& where) {
  return YamlReader(load_root(where, [&] { return YAML::Load(yaml); }), where, "");
}

YamlReader::YamlReader(const YAML::Node& node, std::string file, std::string prefix)
    : node_(node), file_(std::move(file)), prefix_(std::move(prefix)) {}

YAML::Node YamlReader::take(const std::string& key) {
  used_.insert(key);
  if (!node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  // Lookup through a const handle: yaml-cpp's non-const operator[] would insert the key.
  const YAML::Node value = std::as_const(node_)[key];
  if (value && value.IsNull()) fail(key, "has no value");
  return value;
}

YamlReader YamlReader::section(const std::string& key) {
  const YAML::Node node = take(key);
  if (node && !node.IsMap()) fail(key, "must be a mapping of keys");
  return YamlReader(node ? node : YAML::Node(), file_, prefix_ + key + ".");
}

void YamlReader::finish() const {
  if (!node_.IsMap()) return;
  for (const auto& entry : node_) {
    // A key that is a list or a mapping names nothing a config has.
    if (!entry.first.IsScalar()) fail("", "holds a key that is not a plain name");
    const std::string key = entry.first.Scalar();
    if (!used_.count(key)) fail(key, "unknown key");
  }
}

void YamlReader::fail(const std::string& key, const std::string& message) const {
  throw core::InputError(file_, prefix_ + key + " " + message);
}

}  // namespace posetriage::experiments::config
