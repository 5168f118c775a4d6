#pragma once

#include <chrono>
#include <string>

namespace posetriage::experiments {

/// Samples done / total with rate and ETA on stderr: redrawn in place on a terminal, one line
/// every 10 s otherwise (batch logs). Silent when not enabled.
class Progress {
 public:
  /// `unit` names what is counted ("samples", "scenes").
  Progress(int total, int done, bool enabled, std::string unit = "samples");

  /// One more sample finished (accepted or rejected).
  void tick(bool accepted);
  /// A short running figure shown after the count (e.g. a success rate so far).
  void set_note(std::string note) { note_ = std::move(note); }
  /// Ends the line on a terminal.
  void finish();

  double rate() const;     ///< samples per second of this run
  double seconds() const;  ///< since construction

 private:
  void draw(double now);

  int total_, done_, start_done_, rejected_ = 0;
  bool enabled_, tty_, drawn_ = false;
  std::string unit_, note_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double last_ = -1e9;
};

}  // namespace posetriage::experiments
