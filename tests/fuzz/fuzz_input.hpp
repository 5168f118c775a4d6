#pragma once

// Helpers of the fuzz targets: the input as text, and as a file for readers that take a path.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace posetriage::fuzz {

inline std::string text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// Writes the input to `input<extension>` in a folder of this process (in memory under
/// /dev/shm where there is one) and returns its path; the next call overwrites it.
inline std::string write_input(const std::uint8_t* data, std::size_t size,
                               const std::string& extension) {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path base =
        std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : "/tmp";
    std::filesystem::path d = base / ("posetriage_fuzz_" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  const std::string path = (dir / ("input" + extension)).string();
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

/// The extension a reader picks the format by, from the first bytes (the fuzzer keeps them).
inline std::string sniff_extension(const std::string& bytes) {
  const auto starts = [&](const char* prefix) { return bytes.rfind(prefix, 0) == 0; };
  if (starts("ply")) return ".ply";
  if (starts("# .PCD") || starts("VERSION") || starts("FIELDS")) return ".pcd";
  // Binary STL: an 80-byte header and a triangle count; text formats have no control bytes.
  const auto binary = [&] {
    for (std::size_t i = 0; i < bytes.size() && i < 84; ++i) {
      const unsigned char c = static_cast<unsigned char>(bytes[i]);
      if (c < 0x09 || c > 0x7e) return true;
    }
    return false;
  };
  if (starts("solid") || (bytes.size() >= 84 && binary())) return ".stl";
  return ".obj";
}

}  // namespace posetriage::fuzz
