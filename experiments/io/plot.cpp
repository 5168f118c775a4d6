#include "experiments/io/plot.hpp"

#include <cairo.h>

#include <algorithm>
#include <cassert>
#include <cmath>

#include "core/error.hpp"
#include "experiments/io/plot_layout.hpp"
#include "experiments/io/plot_surface.hpp"
#include "experiments/io/plot_text.hpp"

namespace posetriage::experiments::io {

namespace {

using plot_detail::Axis;
using plot_detail::bar_columns;
using plot_detail::fail;
using plot_detail::fill;
using plot_detail::kMaxSeries;
using plot_detail::Pen;
using plot_detail::Plan;
using plot_detail::plan_chart;
using plot_detail::Rgb;
using plot_detail::row_of;

using plot_detail::kGrid;
using plot_detail::kInk;
using plot_detail::kText;
using plot_detail::kWhite;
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

// The name messages give the chart: its title, quoted.
std::string chart_name(const BarChart& chart) {
  return chart.title.empty() ? "bar chart" : "bar chart '" + chart.title + "'";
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
  return plot_detail::draw_rgb(chart_name(chart), width, height,
                               [&](cairo_t* cr) { draw_chart(cr, chart, plan, width, height); });
}

void write_bar_chart(const std::string& path, const BarChart& chart, int width, int height) {
  plot_detail::write_planned(
      path, width, height, chart_name(chart), chart.title,
      [&] { return plan_chart(chart, width, height); },
      [&](cairo_t* cr, const Plan& plan) { draw_chart(cr, chart, plan, width, height); });
}

}  // namespace posetriage::experiments::io
