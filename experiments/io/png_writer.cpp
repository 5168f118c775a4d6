#include "experiments/io/png_writer.hpp"

#include <png.h>

#include <cstdio>
#include <memory>

#include "core/error.hpp"

namespace posetriage::experiments::io {

namespace {

// Writes rows of `bit_depth`-bit samples with `channels` channels; 16-bit samples are
// big-endian in PNG, so they are swapped from the host order by libpng.
void write_png(const std::string& path, int width, int height, int channels, int bit_depth,
               const std::uint8_t* data, std::size_t row_bytes, int compression) {
  std::unique_ptr<FILE, int (*)(FILE*)> file(std::fopen(path.c_str(), "wb"), &std::fclose);
  if (!file) throw core::InputError(path, "cannot open for writing");
  // libpng's own handlers print to stderr; the failure is reported once, by the exception below.
  const auto on_error = [](png_structp p, png_const_charp) { png_longjmp(p, 1); };
  const auto on_warning = [](png_structp, png_const_charp) {};
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, on_error, on_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (png == nullptr || info == nullptr) {
    png_destroy_write_struct(&png, &info);
    throw core::InputError(path, "libpng could not start");
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw core::InputError(path, "write failed (disk full or not writable?)");
  }
  png_init_io(png, file.get());
  if (compression >= 0) png_set_compression_level(png, compression);
  png_set_IHDR(png, info, width, height, bit_depth,
               channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (bit_depth == 16) png_set_swap(png);
  for (int v = 0; v < height; ++v) {
    png_write_row(png, const_cast<png_bytep>(data + static_cast<std::size_t>(v) * row_bytes));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  // A full disk shows up when the buffered bytes are flushed.
  if (std::fflush(file.get()) != 0 || std::ferror(file.get()) || std::fclose(file.release()) != 0) {
    throw core::InputError(path, "write failed (disk full or not writable?)");
  }
}

void check_size(const std::string& path, int width, int height, int channels, std::size_t size) {
  if (width < 1 || height < 1 || size != static_cast<std::size_t>(width) * height * channels) {
    throw core::InputError(path, "image data does not match " + std::to_string(width) + " x " +
                                     std::to_string(height) + " x " + std::to_string(channels));
  }
}

}  // namespace

void write_png_rgb(const std::string& path, int width, int height,
                   const std::vector<std::uint8_t>& rgb, int compression) {
  check_size(path, width, height, 3, rgb.size());
  write_png(path, width, height, 3, 8, rgb.data(), static_cast<std::size_t>(width) * 3,
            compression);
}

void write_png_gray8(const std::string& path, int width, int height,
                     const std::vector<std::uint8_t>& gray, int compression) {
  check_size(path, width, height, 1, gray.size());
  write_png(path, width, height, 1, 8, gray.data(), static_cast<std::size_t>(width), compression);
}

void write_png_gray16(const std::string& path, int width, int height,
                      const std::vector<std::uint16_t>& gray, int compression) {
  check_size(path, width, height, 1, gray.size());
  write_png(path, width, height, 1, 16, reinterpret_cast<const std::uint8_t*>(gray.data()),
            static_cast<std::size_t>(width) * 2, compression);
}

}  // namespace posetriage::experiments::io
