#include "experiments/io/plot.hpp"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cassert>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <system_error>

#include "core/error.hpp"
#include "experiments/io/plot_layout.hpp"
#include "experiments/io/plot_text.hpp"
#include "experiments/io/png_writer.hpp"

namespace posetriage::experiments {

namespace {

using plot_detail::Axis;
using plot_detail::bar_columns;
using plot_detail::clean_utf8;
using plot_detail::Context;
using plot_detail::fail;
using plot_detail::kMaxSeries;
using plot_detail::Pen;
using plot_detail::Plan;
using plot_detail::plan_chart;
using plot_detail::Rgb;
using plot_detail::row_of;
using plot_detail::Surface;

constexpr Rgb kWhite = {255, 255, 255};
constexpr Rgb kInk = {20, 20, 20};         // title, axes
constexpr Rgb kText = {50, 50, 50};        // tick, group, legend and value labels
constexpr Rgb kGrid = {225, 225, 225};     // horizontal grid lines
constexpr Rgb kMissing = {150, 150, 150};  // "n/a" marks
constexpr Rgb kWhisker = {40, 40, 40};
constexpr Rgb kZero = {120, 120, 120};  // the zero line of an axis that crosses 0

constexpr std::array<Rgb, 8> kPalette = {{
    {0, 114, 178},    // blue
    {230, 159, 0},    // orange
    {0, 158, 115},    // bluish green
    {213, 94, 0},     // vermillion
    {86, 180, 233},   // sky blue
    {204, 121, 167},  // reddish purple
    {240, 228, 66},   // yellow
    {0, 0, 0},        // black
}};
static_assert(kPalette.size() == kMaxSeries);

struct FileCloser {
  void operator()(std::FILE* file) const { std::fclose(file); }
};

// Fills columns [x0, x1) of rows [y0, y1): whole pixels, so edges are sharp and colours exact.
void fill(cairo_t* cr, int x0, int y0, int x1, int y1, const Rgb& colour) {
  if (x1 <= x0 || y1 <= y0) return;
  cairo_set_source_rgb(cr, colour[0] / 255.0, colour[1] / 255.0, colour[2] / 255.0);
  cairo_rectangle(cr, x0, y0, x1 - x0, y1 - y0);
  cairo_fill(cr);
}

// Draws the planned chart onto any cairo surface of `width` x `height` units.
void draw_chart(cairo_t* cr, const BarChart& chart, const Plan& plan, int width, int height) {
  const BarChartLayout& layout = plan.layout;
  const PixelRect& plot = layout.plot;
  const Axis& axis = plan.axis;
  const int s = layout.text_scale;
  const std::size_t series = chart.series.size(), groups = chart.groups.size();
  const auto row = [&](double v) { return row_of(layout, axis, v); };
  const Pen pen(cr);
  fill(cr, 0, 0, width, height, kWhite);

  // Grid lines at the labelled ticks, under the bars.
  for (const std::size_t i : plan.shown_ticks)
    fill(cr, plot.x0, row(axis.ticks[i]), plot.x1, row(axis.ticks[i]) + 1, kGrid);

  // Bars from the baseline, whiskers over them, and a zero line where 0 is inside the axis.
  const int base = row(axis.log ? axis.lo : std::clamp(0.0, axis.lo, axis.hi));
  const int thickness = 1 + s / 3;
  for (std::size_t i = 0; i < series; ++i) {
    for (std::size_t g = 0; g < groups; ++g) {
      const double v = chart.values[i][g];
      if (std::isnan(v)) continue;
      const auto [x0, x1, centre] = bar_columns(plot, i, g, series, groups);
      const int top = row(v);
      fill(cr, x0, std::min(top, base), x1, std::max(top, base) + 1,
           series_colour(static_cast<int>(i)));
      const double w = chart.whiskers.empty() ? NAN : chart.whiskers[i][g];
      if (std::isnan(w)) continue;
      const int end = row(w), cap = std::max(2, (x1 - x0) / 4);
      fill(cr, centre - thickness / 2, std::min(top, end), centre - thickness / 2 + thickness,
           std::max(top, end) + 1, kWhisker);
      fill(cr, centre - cap, end - thickness / 2, centre + cap + 1, end - thickness / 2 + thickness,
           kWhisker);
    }
  }
  if (!axis.log && axis.lo < 0 && axis.hi > 0) fill(cr, plot.x0, base, plot.x1, base + 1, kZero);

  // Axes, ticks and tick labels (right-aligned, their digits centred on their tick).
  fill(cr, plot.x0 - 1, plot.y0, plot.x0, plot.y1 + 1, kInk);
  fill(cr, plot.x0 - 1, plot.y1, plot.x1, plot.y1 + 1, kInk);
  pen.use(plan.text_px);
  for (const std::size_t i : plan.shown_ticks) {
    const int r = row(axis.ticks[i]);
    fill(cr, plot.x0 - 1 - 3 * s, r, plot.x0 - 1, r + 1, kInk);
    const std::string& label = axis.labels[i];
    pen.show(label, plot.x0 - 1 - 5 * s - pen.advance(label), r + 0.36 * plan.text_px, kText);
  }

  // The y label, reading upwards, centred on the plot.
  pen.show(plan.y_label, plan.pad + pen.ascent(),
           (plot.y0 + plot.y1 + pen.advance(plan.y_label)) / 2, kText, true);

  // Group labels centred under their groups.
  pen.use(plan.group_px);
  for (std::size_t g = 0; g < groups; ++g) {
    const double centre = plot.x0 + (g + 0.5) * (plot.x1 - plot.x0) / groups;
    for (std::size_t line = 0; line < plan.group_lines[g].size(); ++line) {
      const std::string& text = plan.group_lines[g][line];
      pen.show(text, centre - pen.advance(text) / 2,
               plot.y1 + 1 + 3 * s + pen.ascent() + static_cast<double>(line) * pen.line(), kText);
    }
  }

  // The legend, each row centred, each swatch standing on its name's baseline.
  pen.use(plan.text_px);
  const int swatch = 7 * s, gap = 12 * s;
  for (std::size_t r = 0; r < plan.legend_rows.size(); ++r) {
    double row_width = -gap;
    for (const std::size_t i : plan.legend_rows[r])
      row_width += gap + swatch + 3 * s + pen.advance(plan.legend_names[i]);
    double x = std::round((width - row_width) / 2);
    const int baseline = plan.legend_y + static_cast<int>(r) * (pen.line() + s) +
                         static_cast<int>(std::lround(pen.ascent()));
    for (const std::size_t i : plan.legend_rows[r]) {
      const int left = static_cast<int>(x);
      fill(cr, left, baseline - swatch, left + swatch, baseline,
           series_colour(static_cast<int>(i)));
      pen.show(plan.legend_names[i], x + swatch + 3 * s, baseline, kText);
      x += swatch + 3 * s + pen.advance(plan.legend_names[i]) + gap;
    }
  }

  pen.use(plan.title_px, true).show(plan.title, plan.title_x, layout.title.y0 + pen.ascent(), kInk);

  // Value labels over their bars (under bars below 0); "n/a" (or a dash) where a value is missing.
  for (std::size_t i = 0; i < series; ++i) {
    for (std::size_t g = 0; g < groups; ++g) {
      const double v = chart.values[i][g];
      const auto [x0, x1, centre] = bar_columns(plot, i, g, series, groups);
      if (std::isnan(v)) {
        if (plan.missing_px > 0) {
          pen.use(plan.missing_px);
          pen.show("n/a", centre - pen.advance("n/a") / 2, base - 0.25 * plan.missing_px, kMissing);
        } else {
          fill(cr, x0, base - 2, x1, base, kMissing);
        }
        continue;
      }
      if (plan.value_px == 0) continue;
      pen.use(plan.value_px);
      const double w =
          chart.whiskers.empty() || std::isnan(chart.whiskers[i][g]) ? v : chart.whiskers[i][g];
      const std::string& text = plan.value_labels[i][g];
      const double x = centre - pen.advance(text) / 2;
      if (v >= (axis.log ? axis.lo : 0.0)) {
        pen.show(text, x, std::min(row(v), row(w)) - 2 * s, kText);
      } else {
        pen.show(text, x, std::max(row(v), row(w)) + 2 * s + pen.ascent(), kText);
      }
    }
  }
}

enum class FileFormat { kPng, kSvg, kPdf };

// The format a chart file's extension names (any case); throws core::InputError naming `path`.
FileFormat file_format(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (extension == ".png") return FileFormat::kPng;
  if (extension == ".svg") return FileFormat::kSvg;
  if (extension == ".pdf") return FileFormat::kPdf;
  throw core::InputError(path, "a chart file's name must end in .png, .svg or .pdf, got '" +
                                   std::filesystem::path(path).extension().string() + "'");
}

// Appends cairo's output to an open file; a short write fails the surface.
cairo_status_t append_to_file(void* file, const unsigned char* data, unsigned int length) {
  return std::fwrite(data, 1, length, static_cast<std::FILE*>(file)) == length
             ? CAIRO_STATUS_SUCCESS
             : CAIRO_STATUS_WRITE_ERROR;
}

// Draws the chart as SVG or PDF into a new file at `file_path`; returns "" or what went wrong.
std::string write_vector(const std::string& file_path, FileFormat format, const BarChart& chart,
                         const Plan& plan, int width, int height) {
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(file_path.c_str(), "wb"));
  if (!file) return std::strerror(errno);
  Surface surface(
      format == FileFormat::kSvg
          ? cairo_svg_surface_create_for_stream(append_to_file, file.get(), width, height)
          : cairo_pdf_surface_create_for_stream(append_to_file, file.get(), width, height));
  if (format == FileFormat::kSvg) {
    cairo_svg_surface_set_document_unit(surface.get(), CAIRO_SVG_UNIT_PX);
  } else if (!plan.title.empty()) {
    cairo_pdf_surface_set_metadata(surface.get(), CAIRO_PDF_METADATA_TITLE,
                                   clean_utf8(chart.title).c_str());
  }
  cairo_status_t status = CAIRO_STATUS_SUCCESS;
  {
    const Context cr(cairo_create(surface.get()));
    draw_chart(cr.get(), chart, plan, width, height);
    status = cairo_status(cr.get());
  }
  cairo_surface_finish(surface.get());
  if (status == CAIRO_STATUS_SUCCESS) status = cairo_surface_status(surface.get());
  if (status != CAIRO_STATUS_SUCCESS) return cairo_status_to_string(status);
  if (std::fclose(file.release()) != 0) return std::strerror(errno);
  return "";
}

}  // namespace

std::array<std::uint8_t, 3> series_colour(int s) {
  assert(s >= 0 && s < static_cast<int>(kPalette.size()) &&
         "series_colour: series index out of range");
  return kPalette[static_cast<std::size_t>(s) % kPalette.size()];
}

BarChartLayout layout_bar_chart(const BarChart& chart, int width, int height) {
  return plan_chart(chart, width, height).layout;
}

std::vector<std::uint8_t> render_bar_chart(const BarChart& chart, int width, int height) {
  const Plan plan = plan_chart(chart, width, height);
  const Surface surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height));
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) {
    fail(chart, "image size",
         std::to_string(width) + " x " + std::to_string(height) + " cannot be allocated: " +
             cairo_status_to_string(cairo_surface_status(surface.get())));
  }
  {
    const Context cr(cairo_create(surface.get()));
    draw_chart(cr.get(), chart, plan, width, height);
    // Every string was cleaned for cairo, so only a lack of memory can fail it.
    const cairo_status_t status = cairo_status(cr.get());
    if (status != CAIRO_STATUS_SUCCESS)
      fail(chart, "drawing", std::string("cairo failed: ") + cairo_status_to_string(status));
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

void write_bar_chart(const std::string& path, const BarChart& chart, int width, int height) {
  const FileFormat format = file_format(path);
  Plan plan;
  std::vector<std::uint8_t> rgb;
  try {
    if (format == FileFormat::kPng)
      rgb = render_bar_chart(chart, width, height);
    else
      plan = plan_chart(chart, width, height);
  } catch (const core::InputError& e) {
    throw core::InputError(path, e.what());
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
    failure = write_vector(partial, format, chart, plan, width, height);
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

}  // namespace posetriage::experiments
