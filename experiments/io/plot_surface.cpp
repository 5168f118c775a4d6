#include "experiments/io/plot_surface.hpp"

#include <cairo-pdf.h>
#include <cairo-svg.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <system_error>

#include "core/error.hpp"
#include "experiments/io/plot_text.hpp"
#include "experiments/io/png_writer.hpp"

namespace posetriage::experiments::io::plot_detail {

namespace {

struct FileCloser {
  void operator()(std::FILE* file) const { std::fclose(file); }
};

// Appends cairo's output to an open file; a short write fails the surface.
cairo_status_t append_to_file(void* file, const unsigned char* data, unsigned int length) {
  return std::fwrite(data, 1, length, static_cast<std::FILE*>(file)) == length
             ? CAIRO_STATUS_SUCCESS
             : CAIRO_STATUS_WRITE_ERROR;
}

// Draws as SVG or PDF into a new file at `file_path`; returns "" or what went wrong.
std::string write_vector(const std::string& file_path, FileFormat format, int width, int height,
                         const std::string& title, const Draw& draw) {
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(file_path.c_str(), "wb"));
  if (!file) return std::strerror(errno);
  Surface surface(
      format == FileFormat::kSvg
          ? cairo_svg_surface_create_for_stream(append_to_file, file.get(), width, height)
          : cairo_pdf_surface_create_for_stream(append_to_file, file.get(), width, height));
  if (format == FileFormat::kSvg) {
    cairo_svg_surface_set_document_unit(surface.get(), CAIRO_SVG_UNIT_PX);
  } else if (!title.empty()) {
    cairo_pdf_surface_set_metadata(surface.get(), CAIRO_PDF_METADATA_TITLE,
                                   clean_utf8(title).c_str());
  }
  cairo_status_t status = CAIRO_STATUS_SUCCESS;
  {
    const Context cr(cairo_create(surface.get()));
    draw(cr.get());
    status = cairo_status(cr.get());
  }
  cairo_surface_finish(surface.get());
  if (status == CAIRO_STATUS_SUCCESS) status = cairo_surface_status(surface.get());
  if (status != CAIRO_STATUS_SUCCESS) return cairo_status_to_string(status);
  if (std::fclose(file.release()) != 0) return std::strerror(errno);
  return "";
}

}  // namespace

FileFormat file_format(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (extension == ".png") return FileFormat::kPng;
  if (extension == ".svg") return FileFormat::kSvg;
  if (extension == ".pdf") return FileFormat::kPdf;
  throw core::InputError(path, "a chart file's name must end in .png, .svg or .pdf, got '" +
                                   std::filesystem::path(path).extension().string() + "'");
}

std::vector<std::uint8_t> draw_rgb(const std::string& what, int width, int height,
                                   const Draw& draw) {
  const Surface surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height));
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) {
    throw core::InputError(
        what + " image size",
        std::to_string(width) + " x " + std::to_string(height) +
            " cannot be allocated: " + cairo_status_to_string(cairo_surface_status(surface.get())));
  }
  {
    const Context cr(cairo_create(surface.get()));
    draw(cr.get());
    // Every string was cleaned for cairo, so only a lack of memory can fail it.
    const cairo_status_t status = cairo_status(cr.get());
    if (status != CAIRO_STATUS_SUCCESS) {
      throw core::InputError(what + " drawing",
                             std::string("cairo failed: ") + cairo_status_to_string(status));
    }
  }
  cairo_surface_flush(surface.get());

  // Cairo's RGB24 pixels are native-endian 32-bit words 0xXXRRGGBB, rows `stride` bytes apart.
  const unsigned char* data = cairo_image_surface_get_data(surface.get());
  const int stride = cairo_image_surface_get_stride(surface.get());
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(width) * height * 3);
  for (int y = 0; y < height; ++y) {
    const auto* words =
        reinterpret_cast<const std::uint32_t*>(data + static_cast<std::size_t>(y) * stride);
    std::uint8_t* out = &rgb[static_cast<std::size_t>(y) * width * 3];
    for (int x = 0; x < width; ++x) {
      *out++ = static_cast<std::uint8_t>(words[x] >> 16);
      *out++ = static_cast<std::uint8_t>(words[x] >> 8);
      *out++ = static_cast<std::uint8_t>(words[x]);
    }
  }
  return rgb;
}

void write_figure(const std::string& path, int width, int height, const std::string& what,
                  const std::string& title, const Draw& draw) {
  const FileFormat format = file_format(path);
  std::vector<std::uint8_t> rgb;
  if (format == FileFormat::kPng) {
    try {
      rgb = draw_rgb(what, width, height, draw);
    } catch (const core::InputError& e) {
      throw core::InputError(path, e.what());
    }
  }
  // Written beside the target, then renamed over it: no reader sees a partial file.
  const std::string partial = path + ".partial";
  std::error_code ignored;
  std::string failure;
  if (format == FileFormat::kPng) {
    try {
      write_png_rgb(partial, width, height, rgb);
    } catch (const core::InputError& e) {
      failure = e.what();
    }
  } else {
    failure = write_vector(partial, format, width, height, title, draw);
    if (!failure.empty()) failure = partial + ": " + failure;
  }
  if (!failure.empty()) {
    std::filesystem::remove(partial, ignored);
    throw core::InputError(path, "cannot write: " + failure);
  }
  std::error_code error;
  std::filesystem::rename(partial, path, error);
  if (error) {
    std::filesystem::remove(partial, ignored);
    throw core::InputError(path, "cannot move the written file into place: " + error.message());
  }
}

void fill(cairo_t* cr, int x0, int y0, int x1, int y1, const std::array<std::uint8_t, 3>& colour) {
  if (x1 <= x0 || y1 <= y0) return;
  cairo_set_source_rgb(cr, colour[0] / 255.0, colour[1] / 255.0, colour[2] / 255.0);
  cairo_rectangle(cr, x0, y0, x1 - x0, y1 - y0);
  cairo_fill(cr);
}

}  // namespace posetriage::experiments::io::plot_detail
