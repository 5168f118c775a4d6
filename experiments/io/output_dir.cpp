#include "experiments/io/output_dir.hpp"

#include <unistd.h>

#include "core/error.hpp"

namespace posetriage::experiments::io {

namespace fs = std::filesystem;

namespace {

// "DIR/" and "DIR" name the same folder; its siblings hold the partial and the replaced one.
fs::path normal_folder(const std::string& out, const std::string& option) {
  fs::path path = fs::path(out).lexically_normal();
  if (path.filename().empty()) path = path.parent_path();
  if (path.empty() || path == ".")
    throw core::InputError(option, "must name a folder, got '" + out + "'");
  return path;
}

}  // namespace

OutputDir::OutputDir(const std::string& out, bool force, const std::string& option)
    : out_(normal_folder(out, option)) {
  std::error_code ec;
  const fs::file_status status = fs::symlink_status(out_, ec);
  if (fs::exists(status)) {
    if (!fs::is_directory(fs::status(out_, ec))) {
      throw core::InputError(
          out_.string(), "exists and is not a folder (" + option + " names a folder to create)");
    }
    if (!fs::is_empty(out_, ec) && !force) {
      throw core::InputError(out_.string(),
                             "already exists and is not empty (remove it or pass --force)");
    }
  }
  partial_ = out_.string() + ".partial-" + std::to_string(::getpid());
  fs::remove_all(partial_, ec);  // left by a killed run of the same pid
  fs::create_directories(partial_, ec);
  if (ec) throw core::InputError(out_.string(), "cannot create the output folder: " + ec.message());
}

OutputDir::~OutputDir() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(partial_, ec);
}

void OutputDir::commit() {
  const fs::path replaced = out_.string() + ".replaced-" + std::to_string(::getpid());
  std::error_code ec;
  if (fs::exists(out_, ec)) {
    fs::rename(out_, replaced, ec);
    if (ec)
      throw core::InputError(out_.string(), "cannot move the old folder aside: " + ec.message());
  }
  fs::rename(partial_, out_, ec);
  if (ec) {
    std::error_code ignored;
    if (fs::exists(replaced, ignored)) fs::rename(replaced, out_, ignored);
    throw core::InputError(out_.string(), "cannot move the output into place: " + ec.message());
  }
  committed_ = true;
  fs::remove_all(replaced, ec);
}

void check_output_file(const std::string& out, const std::string& option) {
  if (out.empty()) throw core::InputError(option, "name the file to write");
  std::error_code ec;
  const fs::path path = fs::path(out).lexically_normal();
  if (fs::is_directory(path, ec) || path.filename().empty()) {
    throw core::InputError(out, "is a folder (" + option + " names the file to write)");
  }
  const fs::path parent = path.parent_path();
  if (!parent.empty()) {
    fs::create_directories(parent, ec);
    if (ec || !fs::is_directory(parent, ec)) {
      throw core::InputError(out,
                             "cannot create its folder " + parent.string() + ": " + ec.message());
    }
  }
}

}  // namespace posetriage::experiments::io
