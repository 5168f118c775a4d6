#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <functional>
#include <iostream>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "experiments/commands/commands.hpp"
#include "robot/remote/remote_robot.hpp"
#include "sim/mujoco_error.hpp"

namespace {

// The subcommand table: every job of the binary, in the order --help lists them.
struct CommandEntry {
  const char* name;
  const char* description;
  posetriage::experiments::commands::AddCommand add;
};

constexpr CommandEntry kCommands[] = {
    {"register", "Estimate an object's pose in a scene cloud with point-to-point ICP",
     &posetriage::experiments::commands::add_register_command},
    {"render", "Render one simulated scene of an error case to images, clouds and labels",
     &posetriage::experiments::commands::add_render_command},
    {"icp-baseline", "Measure plain ICP on simulated scenes of every error case",
     &posetriage::experiments::commands::add_icp_baseline_command},
    {"preview", "Write ideal, parametric and stereo depth of one scene side by side (PNG)",
     &posetriage::experiments::commands::add_preview_command},
    {"generate", "Generate a training dataset: BOP images and HDF5 samples, sharded and resumable",
     &posetriage::experiments::commands::add_generate_command},
    {"dataset", "Check a dataset folder or merge the shards of one",
     &posetriage::experiments::commands::add_dataset_command},
    {"run",
     "Pick one object (--backend sim|remote): capture, estimate with ICP, grasp; prints the trace",
     &posetriage::experiments::commands::add_run_command},
    {"train",
     "Train the failure detector, the error-source attributor or the reconstructor on generated "
     "datasets",
     &posetriage::experiments::commands::add_train_command},
    {"eval",
     "Evaluate a trained detector, attributor or reconstructor: accuracy or Chamfer, latency, "
     "report folder",
     &posetriage::experiments::commands::add_eval_command},
    {"mitigate",
     "Run one error case's mitigation on recorded samples: ADD-S success before/after, cost",
     &posetriage::experiments::commands::add_mitigate_command},
    {"refine",
     "Refine and triage pose hypotheses on recorded depth in the BOP layout (another estimator's "
     "CSV or perturbed truth)",
     &posetriage::experiments::commands::add_refine_command},
    {"grasps",
     "Compute an object's grasp set, validate it in physics and write it (YAML + PNG) to edit "
     "and reuse",
     &posetriage::experiments::commands::add_grasps_command},
    {"benchmark",
     "Run every method on the same simulated scenes per error case, grasp, and report Table III",
     &posetriage::experiments::commands::add_benchmark_command},
    {"demo",
     "A short benchmark (a few scenes per case, built-in objects, shipped models) that prints the "
     "table",
     &posetriage::experiments::commands::add_demo_command},
    {"robot-server", "Serve the simulated robot over the robot protocol (ZeroMQ + protobuf)",
     &posetriage::experiments::commands::add_robot_server_command},
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"posetriage: pose estimation that triages its own failures"};
  app.require_subcommand(1);
  std::function<int()> run;
  for (const CommandEntry& entry : kCommands) {
    entry.add(*app.add_subcommand(entry.name, entry.description), run);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help prints and succeeds; every other parse error is bad input, one line, exit 2.
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    std::cerr << "posetriage: error: " << e.what() << "\n";
    return 2;
  }
  // Bad input is reported once, naming what and where; nothing is half written. Exit codes:
  // 2 bad input, 4 the robot server failed or did not answer (scripts may retry), 3 a bug.
  const auto fail = [](const std::exception& e, int code) {
    std::cerr << "posetriage: " << (code == 3 ? "internal error: " : "error: ") << e.what() << "\n";
    return code;
  };
  try {
    // POSETRIAGE_THREADS is read, or refused, before any work.
    posetriage::core::parallel_threads();
    return run();
  } catch (const posetriage::core::InputError& e) {
    return fail(e, 2);
  } catch (const posetriage::sim::MujocoError& e) {
    return fail(e, 2);
  } catch (const posetriage::robot::UnsupportedError& e) {
    return fail(e, 2);
  } catch (const posetriage::robot::ConnectionError& e) {
    return fail(e, 4);
  } catch (const posetriage::robot::RemoteCallError& e) {
    return fail(e, 4);
  } catch (const std::exception& e) {
    return fail(e, 3);
  }
}
