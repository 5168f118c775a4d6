#include "core/parallel.hpp"

#include <pthread.h>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "core/error.hpp"

namespace posetriage::core {

namespace {

// How long the helper keeps looking for the next section before it sleeps.
constexpr std::chrono::microseconds kSpin{1000};

inline void relax() {
#if defined(__SSE2__)
  _mm_pause();
#else
  std::this_thread::yield();
#endif
}

// True on the helper thread and inside a section's tasks on the calling thread: a nested
// section runs serially there.
thread_local bool in_section = false;

// Set in a child process made by fork(): it has no helper thread, so its sections run serially.
std::atomic<bool> helper_lost{false};

// One helper thread. A section is published as a generation g in `state_` with a phase in its
// low two bits: open (the helper may join), joined, closed (the caller finished before the
// helper joined: it never will), done (the helper has left). The section's fields are written
// before it is opened and read by the helper only after it joined, so a closed section's fields
// are never read and a joined one's are not rewritten until the helper is done.
class Helper {
 public:
  // Never destroyed (see helper()): the thread sleeps until the process ends.
  Helper() {
    std::thread([this] { loop(); }).detach();
  }

  // Runs the section on the calling thread and the helper; false if another thread's section
  // holds the helper (the caller then runs it alone).
  bool run(std::size_t count, void (*call)(void*, std::size_t), void* task) {
    if (busy_.exchange(true, std::memory_order_acquire)) return false;
    call_ = call;
    task_ = task;
    count_ = count;
    next_.store(0, std::memory_order_relaxed);
    const std::uint64_t g = ++generation_;
    state_.store(g << 2 | kOpen);
    if (sleeping_.load()) {
      std::lock_guard<std::mutex> lock(mutex_);
      wake_.notify_one();
    }
    in_section = true;
    work();
    in_section = false;
    std::uint64_t open = g << 2 | kOpen;
    if (!state_.compare_exchange_strong(open, g << 2 | kClosed)) {
      // The helper joined: it finishes the task it holds, then says it is done.
      while (state_.load(std::memory_order_acquire) != (g << 2 | kDone)) relax();
    }
    busy_.store(false, std::memory_order_release);
    return true;
  }

  // Has a sleeping helper spin again for a while, ready for the sections about to come.
  void wake() {
    if (!sleeping_.load()) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      poke_ = true;
    }
    wake_.notify_one();
  }

 private:
  static constexpr std::uint64_t kOpen = 0, kJoined = 1, kClosed = 2, kDone = 3;

  void work() {
    for (std::size_t k; (k = next_.fetch_add(1, std::memory_order_relaxed)) < count_;) {
      call_(task_, k);
    }
  }

  void loop() {
    in_section = true;
    std::uint64_t seen = 0;  // the last generation looked at
    for (;;) {
      auto since = std::chrono::steady_clock::now();
      std::uint64_t s;
      while (((s = state_.load(std::memory_order_acquire)) >> 2) == seen) {
        if (std::chrono::steady_clock::now() - since < kSpin) {
          relax();
          continue;
        }
        std::unique_lock<std::mutex> lock(mutex_);
        sleeping_.store(true);
        wake_.wait(lock, [&] { return (state_.load() >> 2) != seen || poke_; });
        sleeping_.store(false);
        poke_ = false;
        since = std::chrono::steady_clock::now();
      }
      seen = s >> 2;
      std::uint64_t open = seen << 2 | kOpen;
      if (!state_.compare_exchange_strong(open, seen << 2 | kJoined)) continue;  // closed
      work();
      state_.store(seen << 2 | kDone, std::memory_order_release);
    }
  }

  std::atomic<std::uint64_t> state_{0};
  std::atomic<bool> busy_{false}, sleeping_{false};
  std::uint64_t generation_ = 0;  // the caller's (under busy_)
  void (*call_)(void*, std::size_t) = nullptr;
  void* task_ = nullptr;
  std::size_t count_ = 0;
  std::atomic<std::size_t> next_{0};
  std::mutex mutex_;
  bool poke_ = false;  // under mutex_: wake() asked the helper to spin again
  std::condition_variable wake_;
};

int default_threads() {
  const int hardware = std::thread::hardware_concurrency() >= 2 ? 2 : 1;
  return parallel_threads_from_environment(std::getenv("POSETRIAGE_THREADS"), hardware);
}

std::atomic<int>& thread_setting() {
  static std::atomic<int> threads{default_threads()};
  return threads;
}

// Made on first use and kept to the end of the process: no destructor races a section that
// another static's destructor might still run.
Helper& helper() {
  static Helper* h = [] {
    pthread_atfork(nullptr, nullptr, [] { helper_lost.store(true); });
    return new Helper;
  }();
  return *h;
}

}  // namespace

int parallel_threads_from_environment(const char* value, int fallback) {
  if (value == nullptr || *value == '\0') return fallback;
  if (std::strcmp(value, "1") == 0) return 1;
  if (std::strcmp(value, "2") == 0) return 2;
  throw InputError("POSETRIAGE_THREADS", std::string("must be 1 or 2, got \"") + value + "\"");
}

int parallel_threads() { return thread_setting().load(std::memory_order_relaxed); }

void set_parallel_threads(int threads) {
  if (threads != 1 && threads != 2) {
    throw InputError("threads", "must be 1 or 2, got " + std::to_string(threads));
  }
  thread_setting().store(threads, std::memory_order_relaxed);
}

void parallel_wake() {
  // The first call starts the helper thread: a caller that knows sections are coming calls this
  // beforehand, so that the thread's start is not paid inside them.
  if (parallel_threads() > 1 && !helper_lost.load()) helper().wake();
}

namespace detail {

void run_tasks(std::size_t count, void (*call)(void*, std::size_t), void* task) {
  if (count > 1 && !in_section && parallel_threads() > 1 && !helper_lost.load() &&
      helper().run(count, call, task)) {
    return;
  }
  const bool outer = in_section;
  in_section = true;
  for (std::size_t k = 0; k < count; ++k) call(task, k);
  in_section = outer;
}

}  // namespace detail

}  // namespace posetriage::core
