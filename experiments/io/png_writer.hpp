#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace posetriage::experiments::io {

// PNG writers via libpng (row-major, top row first). `compression` is zlib's level 0-9, -1 for
// libpng's default. Each throws core::InputError naming the file if the data does not match the
// size or the file cannot be written completely.

/// An 8-bit RGB image, 3 bytes per pixel.
void write_png_rgb(const std::string& path, int width, int height,
                   const std::vector<std::uint8_t>& rgb, int compression = -1);

/// An 8-bit single-channel image (masks).
void write_png_gray8(const std::string& path, int width, int height,
                     const std::vector<std::uint8_t>& gray, int compression = -1);

/// A 16-bit single-channel image (depth, ids).
void write_png_gray16(const std::string& path, int width, int height,
                      const std::vector<std::uint16_t>& gray, int compression = -1);

}  // namespace posetriage::experiments::io
