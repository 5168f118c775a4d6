#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace posetriage::experiments {

/// Writes an 8-bit RGB image (3 bytes per pixel, row-major, top row first) as PNG via libpng.
/// Throws core::InputError naming the file on failure.
void write_png_rgb(const std::string& path, int width, int height, const std::vector<std::uint8_t>& rgb);

/// Writes a 16-bit single-channel image as PNG (depth in millimetres, ids).
void write_png_gray16(const std::string& path, int width, int height, const std::vector<std::uint16_t>& gray);

}  // namespace posetriage::experiments
