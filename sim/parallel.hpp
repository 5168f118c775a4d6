#pragma once

#include <algorithm>
#include <exception>
#include <thread>
#include <vector>

namespace posetriage::sim {

/// Splits [0, n) into at most `threads` contiguous bands of near-equal size and runs
/// fn(begin, end, band) for each, band 0 on the calling thread and the others on their own
/// std::thread; returns when all are done and rethrows the first exception of a band. The
/// bands depend only on n and `threads`, so a deterministic fn gives a deterministic result.
template <typename Fn>
void parallel_bands(int threads, int n, Fn&& fn) {
  const int bands = std::max(1, std::min(threads, n));
  if (bands == 1) {
    fn(0, n, 0);
    return;
  }
  const auto begin = [&](int band) {
    return static_cast<int>(static_cast<long long>(n) * band / bands);
  };
  std::vector<std::exception_ptr> errors(bands);
  std::vector<std::thread> workers;
  workers.reserve(bands - 1);
  for (int band = 1; band < bands; ++band) {
    workers.emplace_back([&, band] {
      try {
        fn(begin(band), begin(band + 1), band);
      } catch (...) {
        errors[band] = std::current_exception();
      }
    });
  }
  try {
    fn(begin(0), begin(1), 0);
  } catch (...) {
    errors[0] = std::current_exception();
  }
  for (std::thread& worker : workers) worker.join();
  for (const std::exception_ptr& error : errors) {
    if (error) std::rethrow_exception(error);
  }
}

}  // namespace posetriage::sim
