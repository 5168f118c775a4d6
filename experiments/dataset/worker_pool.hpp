#pragma once

// The worker processes of `generate --workers N`: forked before any MuJoCo data or GL context
// exists, taking work items from a counter in shared memory and reporting each finished sample
// on a pipe, so the parent draws one progress display.

#include <atomic>
#include <functional>
#include <string>

namespace posetriage::experiments::dataset {

/// Reports one finished sample (accepted or rejected).
using SampleTick = std::function<void(bool accepted)>;

/// Runs `work(next, tick)` in `workers` forked processes that share the counter `next` (starting
/// at 0: each takes `next++` until it runs out); every tick in a worker reaches `on_tick` in this
/// process. With one worker, `work` runs here. Throws core::InputError(where, ...) when a process
/// cannot be started or any worker fails (each failure is printed by the worker itself).
void run_workers(int workers, const std::function<void(std::atomic<int>&, const SampleTick&)>& work,
                 const SampleTick& on_tick, const std::string& where);

}  // namespace posetriage::experiments::dataset
