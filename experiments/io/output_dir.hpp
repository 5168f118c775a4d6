#pragma once

#include <filesystem>
#include <string>

namespace posetriage::experiments::io {

/// A command's output folder, written whole or not at all, and never over someone else's files.
///
/// The constructor checks `out` before any work is done: a path that is not a folder is refused,
/// and so is a folder that is not empty unless `force`. Everything is written into `dir()`, a
/// sibling `OUT.partial-PID`; `commit()` moves it into place (an existing folder being replaced
/// with `force` is moved aside first and removed only once the new one is there). Without a
/// commit, the destructor removes the partial folder, so a failed run leaves nothing behind.
class OutputDir {
 public:
  /// Throws core::InputError naming `option` or the path if `out` cannot be used.
  OutputDir(const std::string& out, bool force, const std::string& option = "--out");
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  /// The folder to write into until commit().
  const std::filesystem::path& dir() const { return partial_; }
  /// The final folder.
  const std::filesystem::path& target() const { return out_; }
  /// Moves the written folder into place. Throws core::InputError if it cannot.
  void commit();

 private:
  std::filesystem::path out_;
  std::filesystem::path partial_;
  bool committed_ = false;
};

/// Checks that `out` can receive a new file: not an existing folder, in a folder that exists
/// or can be created. Throws core::InputError naming `option`.
void check_output_file(const std::string& out, const std::string& option = "--out");

}  // namespace posetriage::experiments::io
