#include "core/error_case.hpp"

namespace posetriage::core {

std::string to_string(ErrorCase error_case) {
  switch (error_case) {
    case ErrorCase::none:
      return "none";
    case ErrorCase::noise:
      return "noise";
    case ErrorCase::bad_init:
      return "bad_init";
    case ErrorCase::occlusion:
      return "occlusion";
  }
  return "unknown";
}

std::optional<ErrorCase> error_case_from_string(const std::string& text) {
  for (ErrorCase c :
       {ErrorCase::none, ErrorCase::noise, ErrorCase::bad_init, ErrorCase::occlusion}) {
    if (text == to_string(c)) return c;
  }
  return std::nullopt;
}

}  // namespace posetriage::core
