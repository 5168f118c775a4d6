#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace posetriage::experiments::io {

// Grouped bar charts for benchmark reports, drawn with cairo: into RGB pixels, or written as PNG,
// SVG or PDF. Text is UTF-8 set in the system's sans-serif face (fontconfig's "sans-serif");
// bytes that are not valid UTF-8, control characters and noncharacters draw as '?'.

/// One chart: bars for every (series, group), side by side within a group, one colour per series.
struct BarChart {
  std::string title;  ///< Drawn centred above the plot; may be empty.
  std::string
      y_label;  ///< Drawn vertically left of the y axis, with the unit, e.g. "latency (ms)".
  std::vector<std::string> groups;  ///< One label under each group of bars (e.g. error cases).
  std::vector<std::string> series;  ///< One legend entry and colour per series (e.g. methods), 1-8.
  /// values[series][group]: the bar heights in y units; NaN = no bar (drawn as "n/a").
  std::vector<std::vector<double>> values;
  /// Empty, or the same shape as `values`: the upper end of a whisker from the bar's top (e.g. the
  /// p95 over a mean bar), in y units; NaN = no whisker. Drawn only where the value is present.
  std::vector<std::vector<double>> whiskers;
  std::optional<double> y_min;  ///< Bottom of the y axis in y units; unset = from the data.
  std::optional<double> y_max;  ///< Top of the y axis in y units; unset = from the data.
  bool log_y = false;           ///< Log-10 y axis, ticks at decades; every value must be > 0.
  /// printf format for a value label: exactly one of %f %e %g (flags, width, precision allowed).
  std::string value_format = "%.1f";
  /// Print each value over its bar (skipped where labels would collide).
  bool label_values = true;
  /// Text size unit (1-16): tick, legend and y-label text has an em size of 10 * text_scale pixels,
  /// the title one unit more; group and value labels shrink to fit. 0 = from the image size.
  int text_scale = 0;
};

/// A half-open pixel rectangle: columns [x0, x1), rows [y0, y1), row 0 at the top.
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

/// Where render_bar_chart draws, for callers and tests that locate parts of the image.
///
/// Bars: group g owns columns [plot.x0 + g * w, plot.x0 + (g + 1) * w) with w = plot width /
/// groups; its bars fill the middle 80 % of that span in series order, so the centre of bar
/// (s, g) is at column plot.x0 + (g + 0.1 + 0.8 * (s + 0.5) / series) * w. A value v is at row
/// plot.y1 - 1 - f(v) * (plot.y1 - 1 - plot.y0), rounded, with f(v) = (v - y_min) / (y_max - y_min)
/// on a linear axis and the same on log10 of each on a log axis; a bar spans the rows from its
/// value to the baseline (0 clamped into the axis range, or the axis bottom on a log axis).
struct BarChartLayout {
  PixelRect title;  ///< The title's ink across, its line down (empty when there is no title).
  PixelRect plot;   ///< The data area, inside the axes.
  double y_min = 0, y_max = 0;  ///< The axis range drawn, in y units (after auto-ranging).
  int text_scale = 1;           ///< The text size unit used (em = 10 * text_scale pixels).
};

/// The colour of series `s` (0-7): the Okabe-Ito palette, distinguishable with colour blindness.
std::array<std::uint8_t, 3> series_colour(int s);

/// Checks `chart` and a `width` x `height` image (pixels) and places everything; throws
/// core::InputError naming the field at fault (shapes, log-axis values, range, size, format).
BarChartLayout layout_bar_chart(const BarChart& chart, int width, int height);

/// The chart as 8-bit RGB, row-major, top row first (width * height * 3 bytes); throws as
/// layout_bar_chart does.
std::vector<std::uint8_t> render_bar_chart(const BarChart& chart, int width, int height);

/// Renders `chart` and writes it to `path` in the format its extension names: .png (the pixels of
/// render_bar_chart), .svg or .pdf (vectors and text, `width` x `height` px or pt); any case. The
/// file is written beside `path` and then renamed, so a failure leaves no partial file; throws
/// core::InputError naming `path` (unknown extension, bad chart, failed write).
void write_bar_chart(const std::string& path, const BarChart& chart, int width = 960,
                     int height = 540);

}  // namespace posetriage::experiments::io
