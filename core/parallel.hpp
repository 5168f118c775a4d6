#pragma once

// Fork-join for the short, hot sections of one estimate (the crop, ICP's correspondence passes,
// the alignment metrics): the calling thread and one helper thread take the tasks of a section
// in turn, so a section costs about half its serial time on two cores. A caller that splits its
// work into tasks with results of their own, combined in task order, gets the serial result to
// the bit whatever the thread count.
//
// The helper spins for a moment after each section (the next one is usually microseconds away)
// and then sleeps. The calling thread never waits for a helper that has not started: it takes
// every task nobody has taken, so a busy or slow second core costs parallelism, not time.

#include <cstddef>
#include <type_traits>

namespace posetriage::core {

/// Threads that parallel sections use: 1 (the calling thread alone) or 2. The default is 2 on a
/// machine with at least two hardware threads, else 1; the environment variable
/// POSETRIAGE_THREADS (1 or 2) overrides it.
int parallel_threads();

/// Sets parallel_threads() to `threads` (1 or 2; anything else throws InputError naming it).
void set_parallel_threads(int threads);

/// The value POSETRIAGE_THREADS asks for (nullptr or empty: `fallback`); anything but 1 or 2
/// throws InputError naming the variable.
int parallel_threads_from_environment(const char* value, int fallback);

/// Has the helper thread wake up (if it sleeps) and spin for a while, starting it on the first
/// call: called shortly before an estimate's sections, so that the helper takes their first
/// tasks too. Cheap when the helper is awake; nothing with one thread.
void parallel_wake();

namespace detail {
void run_tasks(std::size_t count, void (*call)(void*, std::size_t), void* task);
}  // namespace detail

/// Runs task(k) for every k in [0, count), each exactly once, on the calling thread and the
/// helper thread; returns when all have run. Tasks must not throw and may run in any order and
/// concurrently. A call made from inside a task, or while another thread's section is running,
/// runs its tasks on its own thread.
template <class Task>
void parallel_for(std::size_t count, Task&& task) {
  detail::run_tasks(
      count, [](void* t, std::size_t k) { (*static_cast<std::remove_reference_t<Task>*>(t))(k); },
      const_cast<void*>(static_cast<const void*>(&task)));
}

}  // namespace posetriage::core
