#pragma once

#include <yaml-cpp/yaml.h>

#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/error.hpp"

namespace posetriage::experiments::config {

/// Strict reader of one YAML mapping: values are read by key into typed fields that keep their
/// defaults when the key is absent; finish() rejects any key that was not read, so a misspelled
/// key is an error naming it and the file. Errors are core::InputError("file", "key.path: ...").
class YamlReader {
 public:
  /// The document of `file` (its root must be a mapping or empty).
  static YamlReader load_file(const std::string& file);
  /// The document in `yaml` (`where` names it in errors); its root must be a mapping or empty.
  static YamlReader load_text(const std::string& yaml, const std::string& where);
  YamlReader(const YAML::Node& node, std::string file, std::string prefix);

  /// Reads an optional scalar; the node must convert to T.
  template <class T>
  YamlReader& read(const std::string& key, T& value) {
    const YAML::Node node = take(key);
    if (!node) return *this;
    if (!node.IsScalar()) fail(key, "must be a single value");
    try {
      value = node.as<T>();
    } catch (const YAML::Exception&) {
      fail(key, "cannot read '" + node.Scalar() + "' as " + type_name<T>());
    }
    return *this;
  }

  /// Reads an optional list of scalars; present, it must be a non-empty list of T.
  template <class T>
  YamlReader& read_list(const std::string& key, std::vector<T>& values) {
    const YAML::Node node = take(key);
    if (!node) return *this;
    if (!node.IsSequence() || node.size() == 0) fail(key, "must be a non-empty list");
    values.clear();
    for (const auto& item : node) values.push_back(convert<T>(item, key));
    return *this;
  }

  /// Reads an optional name into one of the values `choices` pairs with names; any other name is
  /// an error listing them.
  template <class T>
  YamlReader& read_choice(const std::string& key, T& value,
                          const std::vector<std::pair<std::string, T>>& choices) {
    std::string name;
    for (const auto& [n, v] : choices) {
      if (v == value) name = n;
    }
    read(key, name);
    for (const auto& [n, v] : choices) {
      if (n == name) {
        value = v;
        return *this;
      }
    }
    std::string names;
    for (std::size_t k = 0; k < choices.size(); ++k) {
      names += (k == 0 ? "" : k + 1 == choices.size() ? " or " : ", ") + choices[k].first;
    }
    fail(key, "must be " + names + ", got '" + name + "'");
  }

  /// `node` (an element under `key`) as T; a failed conversion is an error naming `key`.
  template <class T>
  T convert(const YAML::Node& node, const std::string& key) const {
    try {
      return node.as<T>();
    } catch (const YAML::Exception&) {
      fail(key, "holds '" + (node.IsScalar() ? node.Scalar() : std::string("a list")) + "', not " +
                    type_name<T>());
    }
  }

  /// Sub-mapping `key` (an empty reader if absent).
  YamlReader section(const std::string& key);
  /// True if the mapping holds `key`.
  bool has(const std::string& key) const { return node_.IsMap() && node_[key]; }
  /// The raw node of `key`, marked as read.
  YAML::Node take(const std::string& key);

  /// Throws for every key that no read() / section() / take() asked for.
  void finish() const;

  /// Throws InputError naming the file and `prefix.key`.
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;
  const std::string& file() const { return file_; }

 private:
  template <class T>
  static const char* type_name() {
    if constexpr (std::is_same_v<T, bool>)
      return "true/false";
    else if constexpr (std::is_integral_v<T>)
      return "an integer";
    else if constexpr (std::is_floating_point_v<T>)
      return "a number";
    else
      return "text";
  }

  YAML::Node node_;
  std::string file_;
  std::string prefix_;
  std::set<std::string> used_;
};

/// Range checks for configs: a value outside the range fails `r` naming `key` and the value.
template <class T>
void require_positive(YamlReader& r, const std::string& key, T value) {
  if (!(value > T(0))) {
    std::ostringstream os;
    os << "must be > 0, got " << value;
    r.fail(key, os.str());
  }
}

template <class T>
void require_non_negative(YamlReader& r, const std::string& key, T value) {
  if (!(value >= T(0))) {
    std::ostringstream os;
    os << "must be >= 0, got " << value;
    r.fail(key, os.str());
  }
}

}  // namespace posetriage::experiments::config
