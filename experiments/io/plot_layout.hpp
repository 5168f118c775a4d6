#pragma once

// Where a bar chart's parts go (experiments/io/plot.cpp): the checks of a BarChart, its y axis,
// and every position and text size, computed before anything is drawn. Internal to plot.cpp.

#include <cstddef>
#include <string>
#include <vector>

#include "experiments/io/plot.hpp"

namespace posetriage::experiments::io::plot_detail {

constexpr std::size_t kMaxSeries = 8;  // one distinct colour each (series_colour)
constexpr double kFontPx = 10;         // em size of tick, group and legend text per text_scale unit

/// Throws core::InputError naming the chart (by its title) and `field`.
[[noreturn]] void fail(const BarChart& chart, const std::string& field, const std::string& what);

/// The y axis: its range, where its ticks go and what they say.
struct Axis {
  double lo = 0, hi = 1;  ///< y units
  bool log = false;
  std::vector<double> ticks;
  std::vector<std::string> labels;

  /// Where v sits between the bottom (0) and the top (1) of the axis.
  double fraction(double v) const;
};

/// Everything placed: the public layout plus the fitted text and the em sizes (pixels) it is drawn
/// at. Text is valid UTF-8.
struct Plan {
  BarChartLayout layout;
  Axis axis;
  int pad = 4;                           // margin, pixels
  double text_px = kFontPx;              // tick labels, the y label and the legend
  std::string title, y_label;            // cut to the space they have
  double title_px = 0, title_x = 0;      // the title's size and the start of its baseline
  std::vector<std::size_t> shown_ticks;  // indices of ticks whose labels do not overlap
  double group_px = kFontPx;
  std::vector<std::vector<std::string>> group_lines;   // [group][line]
  std::vector<std::string> legend_names;               // [series], cut to the image's width
  std::vector<std::vector<std::size_t>> legend_rows;   // the series in each legend row
  int legend_y = 0;                                    // top row of the legend
  std::vector<std::vector<std::string>> value_labels;  // [series][group], "" for NaN
  double value_px = 0;                                 // 0 = no value labels
  double missing_px = 0;                               // 0 = a dash instead of "n/a"
};

/// The columns [x0, x1) of a bar and its centre column.
struct BarColumns {
  int x0, x1, centre;
};

/// Bar (s, g) placed as documented on BarChartLayout; wide bars keep a one-pixel gap to their
/// right-hand neighbour.
BarColumns bar_columns(const PixelRect& plot, std::size_t s, std::size_t g, std::size_t series,
                       std::size_t groups);

/// The row of value v, clamped into the plot, as documented on BarChartLayout.
int row_of(const BarChartLayout& layout, const Axis& axis, double v);

/// Checks `chart` for a `width` x `height` image and places everything; throws core::InputError
/// naming the field at fault.
Plan plan_chart(const BarChart& chart, int width, int height);

}  // namespace posetriage::experiments::io::plot_detail
