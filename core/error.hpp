#pragma once

#include <cstdio>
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

/// A number as messages show it: 6 significant digits, with an exponent where that is shorter
/// ("1e-12", "0.25", "1e+09"), so a tiny or huge value is never printed as 0.000000.
inline std::string format_number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.6g", value);
  return text;
}

}  // namespace posetriage::core
