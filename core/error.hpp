#pragma once

#include <stdexcept>
#include <string>

namespace posetriage::core {

/// Bad input at a boundary (a file, a config value, a message): the message names where
/// (a path, a key) and what is wrong, so a user can act on it.
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& where, const std::string& what)
      : std::runtime_error(where + ": " + what), where_(where) {}

  /// The file, key or argument the error is about.
  const std::string& where() const { return where_; }

 private:
  std::string where_;
};

}  // namespace posetriage::core
