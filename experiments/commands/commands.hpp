#pragma once

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdlib>
#include <functional>
#include <string>

namespace posetriage::experiments::commands {

/// A subcommand adds its options to `app` and sets `run` to the job it performs once the
/// command line is parsed; the job returns the process exit code.
using AddCommand = void (*)(CLI::App& app, std::function<int()>& run);

/// A command-line check: a whole decimal number >= `min` that fits 64 bits (counts from 1,
/// seeds and indices from 0). Zero and negative values are refused, never taken as "default"
/// or wrapped round; the message names the option and the value.
inline CLI::Validator whole_number(long long min) {
  return CLI::Validator(
      [min](std::string& text) -> std::string {
        const bool digits =
            !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
        errno = 0;
        const unsigned long long v = digits ? std::strtoull(text.c_str(), nullptr, 10) : 0;
        if (!digits || errno == ERANGE || v < static_cast<unsigned long long>(min)) {
          return "must be a whole number >= " + std::to_string(min) + ", got '" +
                 text.substr(0, 40) + "'";
        }
        return "";
      },
      "INT>=" + std::to_string(min));
}

/// A command-line check: a finite number > 0.
inline CLI::Validator positive_number() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || end != text.c_str() + text.size() || !(v > 0.0 && v < 1e300)) {
          return "must be a finite number > 0, got '" + text.substr(0, 40) + "'";
        }
        return "";
      },
      "NUMBER>0");
}

void add_register_command(CLI::App& app, std::function<int()>& run);
void add_render_command(CLI::App& app, std::function<int()>& run);
void add_icp_baseline_command(CLI::App& app, std::function<int()>& run);
void add_preview_command(CLI::App& app, std::function<int()>& run);
void add_generate_command(CLI::App& app, std::function<int()>& run);
void add_dataset_command(CLI::App& app, std::function<int()>& run);
void add_run_command(CLI::App& app, std::function<int()>& run);
void add_robot_server_command(CLI::App& app, std::function<int()>& run);
void add_train_command(CLI::App& app, std::function<int()>& run);
void add_eval_command(CLI::App& app, std::function<int()>& run);
void add_mitigate_command(CLI::App& app, std::function<int()>& run);
void add_grasps_command(CLI::App& app, std::function<int()>& run);
void add_benchmark_command(CLI::App& app, std::function<int()>& run);
void add_demo_command(CLI::App& app, std::function<int()>& run);
void add_refine_command(CLI::App& app, std::function<int()>& run);

}  // namespace posetriage::experiments::commands
