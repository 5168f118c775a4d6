#pragma once

#include <chrono>
#include <memory>
#include <string>

namespace posetriage::experiments::io {

/// The one progress display of the program (generate, benchmark, refine, mitigate, train): items
/// done / total with rate and ETA on stderr, redrawn in place on a terminal, one line every 10 s
/// otherwise (batch logs). Silent when not enabled.
class Progress {
 public:
  /// `unit` names what is counted ("samples", "scenes", "batches").
  Progress(int total, int done, bool enabled, std::string unit = "samples");

  /// One more item finished (accepted or rejected; rejections are counted once there are any).
  void tick(bool accepted = true);
  /// A short running figure shown after the count (e.g. a success rate so far).
  void set_note(std::string note) { note_ = std::move(note); }
  /// Ends the line on a terminal.
  void finish();
  /// Erases the drawn line on a terminal, for a summary line in its place.
  void clear();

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

/// The batches of each training epoch as a Progress, for a trainer's on_batch callback (batch
/// `done` of `total`, from 1); the epoch's summary line replaces it (clear()).
class EpochBatches {
 public:
  explicit EpochBatches(bool enabled) : enabled_(enabled) {}
  void batch(int done, int total, std::string note) {
    if (!enabled_) return;
    if (!epoch_ || done == 1) epoch_ = std::make_unique<Progress>(total, done - 1, true, "batches");
    epoch_->set_note(std::move(note));
    epoch_->tick();
  }
  void clear() {
    if (epoch_) epoch_->clear();
    epoch_.reset();
  }

 private:
  bool enabled_;
  std::unique_ptr<Progress> epoch_;
};

}  // namespace posetriage::experiments::io
