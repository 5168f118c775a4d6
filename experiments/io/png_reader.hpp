#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace posetriage::experiments::io {

/// A decoded PNG: `channels` samples of `bit_depth` (8 or 16) bits per pixel, row-major, top
/// row first; 8-bit samples in `data8`, 16-bit ones (host order) in `data16`.
struct PngImage {
  int width = 0;
  int height = 0;
  int channels = 0;   ///< 1 gray, 2 gray + alpha, 3 RGB, 4 RGBA (palettes are expanded to RGB)
  int bit_depth = 0;  ///< 8 or 16 (1, 2 and 4-bit gray are expanded to 8)
  std::vector<std::uint8_t> data8;
  std::vector<std::uint16_t> data16;
};

/// Decodes the whole PNG file at `path`: every row is read, so a corrupt or truncated file is
/// found. Images larger than `max_pixels` are refused before their pixels are allocated. Throws
/// core::InputError naming the file.
PngImage read_png(const std::string& path, std::int64_t max_pixels = 100'000'000);

}  // namespace posetriage::experiments::io
