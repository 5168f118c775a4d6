#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace posetriage::experiments {

/// A subcommand adds its options to `app` and sets `run` to the job it performs once the
/// command line is parsed; the job returns the process exit code.
using AddCommand = void (*)(CLI::App& app, std::function<int()>& run);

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
void add_benchmark_command(CLI::App& app, std::function<int()>& run);
void add_demo_command(CLI::App& app, std::function<int()>& run);

}  // namespace posetriage::experiments
