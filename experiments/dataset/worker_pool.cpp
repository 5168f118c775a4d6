#include "experiments/dataset/worker_pool.hpp"

#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <iostream>
#include <new>
#include <vector>

#include "core/error.hpp"
#include "core/parallel.hpp"

namespace posetriage::experiments::dataset {

void run_workers(int workers, const std::function<void(std::atomic<int>&, const SampleTick&)>& work,
                 const SampleTick& on_tick, const std::string& where) {
  if (workers <= 1) {
    std::atomic<int> next{0};
    work(next, on_tick);
    return;
  }
  // Each worker reports every finished sample as one byte ('a' accepted, 'r' rejected).
  int fds[2];
  if (::pipe(fds) != 0) throw core::InputError("--workers", "cannot create a pipe for the workers");
  static_assert(std::atomic<int>::is_always_lock_free, "the shared counter must be lock-free");
  void* shared = ::mmap(nullptr, sizeof(std::atomic<int>), PROT_READ | PROT_WRITE,
                        MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  if (shared == MAP_FAILED) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw core::InputError("--workers", "cannot map memory shared with the workers");
  }
  std::atomic<int>* next = new (shared) std::atomic<int>(0);
  std::cout.flush();
  std::fflush(nullptr);
  std::vector<pid_t> children;
  for (int w = 0; w < workers; ++w) {
    const pid_t pid = ::fork();
    if (pid < 0) {
      // The workers already started finish their items; the run then reports the failure.
      std::fprintf(stderr, "\nposetriage: error: cannot start worker process %d\n", w);
      break;
    }
    if (pid == 0) {
      ::close(fds[0]);
      // The workers are the parallel streams: no helper thread competes with the others.
      core::set_parallel_threads(1);
      int code = 0;
      try {
        work(*next, [fd = fds[1]](bool accepted) {
          const char byte = accepted ? 'a' : 'r';
          if (::write(fd, &byte, 1) != 1) std::_Exit(4);
        });
      } catch (const core::InputError& e) {
        std::fprintf(stderr, "\nposetriage: error (worker %d): %s\n", w, e.what());
        code = 2;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "\nposetriage: internal error (worker %d): %s\n", w, e.what());
        code = 3;
      }
      std::fflush(stderr);
      std::_Exit(code);
    }
    children.push_back(pid);
  }
  ::close(fds[1]);
  char bytes[64];
  ssize_t got;
  while ((got = ::read(fds[0], bytes, sizeof(bytes))) > 0 || (got < 0 && errno == EINTR)) {
    for (ssize_t b = 0; b < got; ++b) on_tick(bytes[b] == 'a');
  }
  ::close(fds[0]);
  ::munmap(shared, sizeof(std::atomic<int>));
  int failed = workers - static_cast<int>(children.size());
  for (pid_t pid : children) {
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    failed += !(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  if (failed > 0) {
    throw core::InputError(where, std::to_string(failed) +
                                      " worker process(es) failed (see above); committed chunks "
                                      "are kept, run the same command again to resume");
  }
}

}  // namespace posetriage::experiments::dataset
