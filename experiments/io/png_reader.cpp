#include "experiments/io/png_reader.hpp"

#include <png.h>

#include <cstdio>
#include <cstring>
#include <memory>

#include "core/error.hpp"

namespace posetriage::experiments::io {

namespace {

// libpng reports errors by longjmp; the message is kept for the exception thrown after it.
struct ErrorText {
  char text[200] = "";
};

void on_error(png_structp png, png_const_charp message) {
  auto* error = static_cast<ErrorText*>(png_get_error_ptr(png));
  std::snprintf(error->text, sizeof(error->text), "%s", message);
  png_longjmp(png, 1);
}

void on_warning(png_structp, png_const_charp) {}

// Only plain data and raw pointers live in this frame: longjmp skips no destructor. Returns
// false (with `error` set) if libpng failed or the image is too large.
bool decode(FILE* file, PngImage* image, std::int64_t max_pixels, ErrorText* error) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, error, on_error, on_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (png == nullptr || info == nullptr) {
    png_destroy_read_struct(&png, &info, nullptr);
    std::snprintf(error->text, sizeof(error->text), "libpng could not start");
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_init_io(png, file);
  png_read_info(png, info);
  const png_uint_32 width = png_get_image_width(png, info),
                    height = png_get_image_height(png, info);
  if (static_cast<std::int64_t>(width) * static_cast<std::int64_t>(height) > max_pixels) {
    std::snprintf(error->text, sizeof(error->text), "%u x %u pixels, more than the %lld accepted",
                  width, height, static_cast<long long>(max_pixels));
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  // Palettes become RGB, low-bit gray becomes 8-bit; 16-bit samples arrive in host order.
  if (png_get_color_type(png, info) == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (png_get_color_type(png, info) == PNG_COLOR_TYPE_GRAY && png_get_bit_depth(png, info) < 8) {
    png_set_expand_gray_1_2_4_to_8(png);
  }
  if (png_get_bit_depth(png, info) == 16) png_set_swap(png);
  const int passes =
      png_set_interlace_handling(png);  // interlaced images: every pass over every row
  png_read_update_info(png, info);
  image->width = static_cast<int>(width);
  image->height = static_cast<int>(height);
  image->channels = png_get_channels(png, info);
  image->bit_depth = png_get_bit_depth(png, info);
  const std::size_t row_bytes = png_get_rowbytes(png, info);
  std::uint8_t* base = nullptr;
  if (image->bit_depth == 16) {
    image->data16.resize(static_cast<std::size_t>(width) * height * image->channels);
    base = reinterpret_cast<std::uint8_t*>(image->data16.data());
  } else {
    image->data8.resize(static_cast<std::size_t>(width) * height * image->channels);
    base = image->data8.data();
  }
  if (row_bytes * height != (image->bit_depth == 16 ? 2 : 1) * static_cast<std::size_t>(width) *
                                height * image->channels) {
    std::snprintf(error->text, sizeof(error->text), "unexpected row layout");
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  for (int pass = 0; pass < passes; ++pass) {
    for (png_uint_32 v = 0; v < height; ++v) png_read_row(png, base + v * row_bytes, nullptr);
  }
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

}  // namespace

PngImage read_png(const std::string& path, std::int64_t max_pixels) {
  std::unique_ptr<FILE, int (*)(FILE*)> file(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!file) throw core::InputError(path, "cannot open the image");
  unsigned char magic[8] = {};
  if (std::fread(magic, 1, 8, file.get()) != 8 || png_sig_cmp(magic, 0, 8) != 0) {
    throw core::InputError(path, "is not a PNG image");
  }
  std::rewind(file.get());
  PngImage image;
  ErrorText error;
  if (!decode(file.get(), &image, max_pixels, &error)) {
    throw core::InputError(path, std::string("cannot decode the PNG image: ") + error.text);
  }
  return image;
}

}  // namespace posetriage::experiments::io
