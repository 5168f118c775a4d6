#include "experiments/io/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <string>

namespace posetriage::experiments::io {

Progress::Progress(int total, int done, bool enabled, std::string unit)
    : total_(total),
      done_(done),
      start_done_(done),
      enabled_(enabled),
      tty_(::isatty(2) != 0),
      unit_(std::move(unit)) {}

double Progress::seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

double Progress::rate() const { return (done_ - start_done_) / std::max(1e-9, seconds()); }

void Progress::tick(bool accepted) {
  ++done_;
  rejected_ += !accepted;
  const double now = seconds();
  if (done_ == total_ || now - last_ >= (tty_ ? 0.25 : 10.0)) {
    last_ = now;
    draw(now);
  }
}

void Progress::finish() {
  if (enabled_ && tty_ && drawn_) std::fprintf(stderr, "\n");
}

void Progress::clear() {
  if (enabled_ && tty_ && drawn_) std::fprintf(stderr, "\r%*s\r", 110, "");
  drawn_ = false;
}

void Progress::draw(double now) {
  if (!enabled_) return;
  drawn_ = true;
  const double rate = (done_ - start_done_) / std::max(1e-9, now);
  const double eta = rate > 0 ? (total_ - done_) / rate : 0.0;
  const int width = 30, filled = total_ > 0 ? width * done_ / total_ : width;
  const std::string rejected =
      rejected_ > 0 ? " (" + std::to_string(rejected_) + " rejected)" : std::string();
  std::fprintf(stderr, "%s[%s%s] %d/%d %s%s  %.2f/s  ETA %dm%02ds%s%s%s", tty_ ? "\r" : "",
               std::string(static_cast<std::size_t>(filled), '#').c_str(),
               std::string(static_cast<std::size_t>(width - filled), '.').c_str(), done_, total_,
               unit_.c_str(), rejected.c_str(), rate, static_cast<int>(eta) / 60,
               static_cast<int>(eta) % 60, note_.empty() ? "" : "  ", note_.c_str(),
               tty_ ? "" : "\n");
  std::fflush(stderr);
}

}  // namespace posetriage::experiments::io
