#include "experiments/io/plot_layout.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

#include "core/error.hpp"
#include "experiments/io/plot_text.hpp"

namespace posetriage::experiments::io::plot_detail {

namespace {

constexpr int kMinWidth = 200;
constexpr int kMinHeight = 150;
constexpr int kMaxSide = 32767;  // cairo's largest image surface
constexpr int kMaxTextScale = 16;
constexpr double kMinFontPx = 7;  // group and value labels shrink to fit, down to this em size

std::string str(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", v);
  return buffer;
}

// True when `format` holds exactly one floating-point conversion (and any number of "%%"), so
// that it can be given one double; widths and precisions are capped at two digits.
bool valid_value_format(const std::string& format) {
  const auto is_digit = [&](std::size_t i) {
    return i < format.size() && format[i] >= '0' && format[i] <= '9';
  };
  int conversions = 0;
  for (std::size_t i = 0; i < format.size(); ++i) {
    if (format[i] != '%') continue;
    if (++i < format.size() && format[i] == '%') continue;
    while (i < format.size() && std::string("-+ #0").find(format[i]) != std::string::npos) ++i;
    for (int digits = 0; is_digit(i); ++i) {
      if (++digits > 2) return false;
    }
    if (i < format.size() && format[i] == '.') {
      for (int digits = 0; is_digit(++i);) {
        if (++digits > 2) return false;
      }
    }
    if (i >= format.size() || std::string("fFeEgG").find(format[i]) == std::string::npos)
      return false;
    ++conversions;
  }
  return conversions == 1;
}

std::string format_value(const std::string& format, double v) {
  const int n = std::snprintf(nullptr, 0, format.c_str(), v);
  std::string text(static_cast<std::size_t>(std::max(n, 0)), '\0');
  std::snprintf(text.data(), text.size() + 1, format.c_str(), v);
  return text;
}

// A [series][group] table has one row per series and one entry per group, each a finite number
// (positive on a log axis) or NaN.
void check_table(const BarChart& chart, const std::string& name,
                 const std::vector<std::vector<double>>& table) {
  if (table.size() != chart.series.size()) {
    fail(chart, name,
         "has " + std::to_string(table.size()) + " rows, expected one per series (" +
             std::to_string(chart.series.size()) + ")");
  }
  for (std::size_t s = 0; s < table.size(); ++s) {
    const std::string row = name + "[" + std::to_string(s) + "]";
    if (table[s].size() != chart.groups.size()) {
      fail(chart, row,
           "has " + std::to_string(table[s].size()) + " entries, expected one per group (" +
               std::to_string(chart.groups.size()) + ")");
    }
    for (std::size_t g = 0; g < table[s].size(); ++g) {
      const double v = table[s][g];
      if (std::isnan(v)) continue;
      const std::string entry = row + "[" + std::to_string(g) + "]";
      if (!std::isfinite(v)) fail(chart, entry, "must be finite or NaN, got " + str(v));
      if (chart.log_y && v <= 0)
        fail(chart, entry, "must be > 0 on a log y axis (NaN for no bar), got " + str(v));
    }
  }
}

void check_chart(const BarChart& chart, int width, int height) {
  if (width < kMinWidth || height < kMinHeight) {
    fail(chart, "image size",
         "must be at least " + std::to_string(kMinWidth) + " x " + std::to_string(kMinHeight) +
             " pixels, got " + std::to_string(width) + " x " + std::to_string(height));
  }
  if (width > kMaxSide || height > kMaxSide) {
    fail(chart, "image size",
         "must be at most " + std::to_string(kMaxSide) + " pixels a side, got " +
             std::to_string(width) + " x " + std::to_string(height));
  }
  if (chart.groups.empty()) fail(chart, "groups", "is empty; a chart needs at least one group");
  if (chart.series.empty()) fail(chart, "series", "is empty; a chart needs at least one series");
  if (chart.series.size() > kMaxSeries) {
    fail(chart, "series",
         "has " + std::to_string(chart.series.size()) + " entries; at most " +
             std::to_string(kMaxSeries) + " have distinct colours");
  }
  check_table(chart, "values", chart.values);
  if (!chart.whiskers.empty()) check_table(chart, "whiskers", chart.whiskers);
  for (const auto& [name, end] :
       {std::pair{"y_min", chart.y_min}, std::pair{"y_max", chart.y_max}}) {
    if (!end) continue;
    if (!std::isfinite(*end)) fail(chart, name, "must be finite when set, got " + str(*end));
    if (chart.log_y && *end <= 0)
      fail(chart, name, "must be > 0 on a log y axis, got " + str(*end));
  }
  if (chart.y_min && chart.y_max && *chart.y_max <= *chart.y_min) {
    fail(chart, "y_max", "must be > y_min (" + str(*chart.y_min) + "), got " + str(*chart.y_max));
  }
  if (!valid_value_format(chart.value_format)) {
    fail(chart, "value_format",
         "'" + chart.value_format + "' must hold exactly one %f, %e or %g conversion");
  }
  if (chart.text_scale < 0 || chart.text_scale > kMaxTextScale) {
    fail(chart, "text_scale",
         "must be 0 (automatic) to " + std::to_string(kMaxTextScale) + ", got " +
             std::to_string(chart.text_scale));
  }
}

// The smallest step of 1, 2 or 5 times a power of ten that cuts `span` into at most `count` parts.
double nice_step(double span, int count) {
  const double raw = span / count;
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0}) {
    if (m * decade >= raw * (1 - 1e-9)) return m * decade;
  }
  return 10 * decade;
}

// Decimals enough to tell apart numbers `step` apart (or to show a lone log tick such as 0.05).
int decimals_for(double step) {
  return std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
}

std::string fixed(double v, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  return buffer;
}

// The data's extent over the bars and the whiskers drawn with them; lo > hi when nothing is drawn.
std::pair<double, double> data_extent(const BarChart& chart) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t s = 0; s < chart.values.size(); ++s) {
    for (std::size_t g = 0; g < chart.values[s].size(); ++g) {
      const double v = chart.values[s][g];
      if (std::isnan(v)) continue;
      lo = std::min(lo, v), hi = std::max(hi, v);
      const double w = chart.whiskers.empty() ? v : chart.whiskers[s][g];
      if (!std::isnan(w)) lo = std::min(lo, w), hi = std::max(hi, w);
    }
  }
  return {lo, hi};
}

// Linear: the data and 0, with unset ends rounded out to a round step, ticks at that step.
Axis linear_axis(const BarChart& chart) {
  auto [lo, hi] = data_extent(chart);
  if (lo > hi) lo = 0, hi = 1;
  lo = chart.y_min.value_or(std::min(lo, 0.0));
  hi = chart.y_max.value_or(std::max(hi, 0.0));
  // One end set on the far side of all the data: the other end is moved past it.
  if (hi <= lo) {
    if (chart.y_max)
      lo = hi - std::max(1.0, std::fabs(hi));
    else
      hi = lo + std::max(1.0, std::fabs(lo));
  }
  if (!std::isfinite(hi - lo)) fail(chart, "values", "span too wide a range to draw");
  const double step = nice_step(hi - lo, 5);
  if (!chart.y_min) lo = std::floor(lo / step + 1e-9) * step;
  if (!chart.y_max) hi = std::ceil(hi / step - 1e-9) * step;
  Axis axis{lo, hi, false, {}, {}};
  const int decimals = decimals_for(step);
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; ++k) {
    axis.ticks.push_back(k * step);
    axis.labels.push_back(fixed(k == 0 ? 0.0 : k * step, decimals));
  }
  return axis;
}

// Log: unset ends rounded out to decades, ticks at decades (and at 2 and 5 times them when fewer
// than two decades fall inside the range).
Axis log_axis(const BarChart& chart) {
  auto [lo, hi] = data_extent(chart);
  if (lo > hi) lo = 1, hi = 10;
  lo = chart.y_min.value_or(std::pow(10.0, std::floor(std::log10(lo) + 1e-9)));
  hi = chart.y_max.value_or(std::pow(10.0, std::ceil(std::log10(hi) - 1e-9)));
  if (hi <= lo) {
    if (chart.y_max)
      lo = std::pow(10.0, std::floor(std::log10(hi) - 1e-9));
    else
      hi = std::pow(10.0, std::ceil(std::log10(lo) + 1e-9));
  }
  Axis axis{lo, hi, true, {}, {}};
  const int k0 = static_cast<int>(std::floor(std::log10(lo))),
            k1 = static_cast<int>(std::ceil(std::log10(hi)));
  const auto inside = [&](double v) { return v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9); };
  for (int k = k0; k <= k1; ++k) {
    if (inside(std::pow(10.0, k))) axis.ticks.push_back(std::pow(10.0, k));
  }
  if (axis.ticks.size() < 2) {
    for (int k = k0; k <= k1; ++k) {
      for (const double m : {2.0, 5.0}) {
        if (inside(m * std::pow(10.0, k))) axis.ticks.push_back(m * std::pow(10.0, k));
      }
    }
    std::sort(axis.ticks.begin(), axis.ticks.end());
  }
  for (const double t : axis.ticks) {
    if (t >= 1e-4 && t < 1e6)
      axis.labels.push_back(fixed(t, decimals_for(t)));
    else
      axis.labels.push_back(str(t));
  }
  return axis;
}

}  // namespace

void fail(const BarChart& chart, const std::string& field, const std::string& what) {
  const std::string chart_name =
      chart.title.empty() ? "bar chart" : "bar chart '" + chart.title + "'";
  throw core::InputError(chart_name + " " + field, what);
}

double Axis::fraction(double v) const {
  if (log) return (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo));
  return (v - lo) / (hi - lo);
}

BarColumns bar_columns(const PixelRect& plot, std::size_t s, std::size_t g, std::size_t series,
                       std::size_t groups) {
  const double group_width = static_cast<double>(plot.x1 - plot.x0) / groups;
  const auto at = [&](double i) {
    return plot.x0 + static_cast<int>(std::lround((g + 0.1 + 0.8 * i / series) * group_width));
  };
  const int x0 = at(s);
  int x1 = at(s + 1);
  if (x1 - x0 >= 8) --x1;
  return {x0, std::max(x1, x0 + 1), at(s + 0.5)};
}

int row_of(const BarChartLayout& layout, const Axis& axis, double v) {
  const PixelRect& plot = layout.plot;
  const double f = std::clamp(axis.fraction(v), 0.0, 1.0);
  return plot.y1 - 1 - static_cast<int>(std::lround(f * (plot.y1 - 1 - plot.y0)));
}

Plan plan_chart(const BarChart& chart, int width, int height) {
  check_chart(chart, width, height);
  const Context cr = measuring_context();
  const Pen pen(cr.get());
  Plan plan;
  BarChartLayout& layout = plan.layout;
  PixelRect& plot = layout.plot;
  const std::size_t series = chart.series.size(), groups = chart.groups.size();
  const int s = chart.text_scale > 0 ? chart.text_scale
                                     : std::clamp(std::min(width / 480, height / 270), 1, 4);
  const int pad = plan.pad = 4 * s;
  const double em = plan.text_px = kFontPx * s;
  layout.text_scale = s;
  plan.axis = chart.log_y ? log_axis(chart) : linear_axis(chart);
  layout.y_min = plan.axis.lo, layout.y_max = plan.axis.hi;
  pen.use(em);
  const int line = pen.line();

  // Title: bold, centred at the top, a size larger than the rest where it fits; its box is its
  // ink across and its line down.
  layout.title = {width / 2, pad, width / 2, pad};
  if (!chart.title.empty()) {
    const std::string title = clean_utf8(chart.title);
    const int room = width - 2 * pad;
    plan.title_px = kFontPx * (s + 1);
    const double full = pen.use(plan.title_px, true).advance(title);
    if (full > room) plan.title_px = std::max(kMinFontPx, std::floor(plan.title_px * room / full));
    plan.title = fit(pen.use(plan.title_px, true), title, room);
    const cairo_text_extents_t ink = pen.extents(plan.title);
    plan.title_x = (width - ink.width) / 2 - ink.x_bearing;
    const int x0 = static_cast<int>(std::floor(plan.title_x + ink.x_bearing));
    const int x1 = static_cast<int>(std::ceil(plan.title_x + ink.x_bearing + ink.width));
    layout.title = {x0, pad, std::max(x0, x1), pad + pen.line()};
  }
  // Headroom over the plot for the value labels of the tallest bars.
  plot.y0 = layout.title.y1 + pad + line;

  // Left to right: the y label, the tick labels, the ticks, the axis, the plot.
  pen.use(em);
  double tick_label_width = 0;
  for (const std::string& label : plan.axis.labels)
    tick_label_width = std::max(tick_label_width, pen.advance(label));
  plot.x0 = pad + (chart.y_label.empty() ? 0 : line + pad) +
            static_cast<int>(std::ceil(tick_label_width)) + 5 * s + 1;
  plot.x1 = width - 2 * pad;
  const double pitch = 0.8 * (plot.x1 - plot.x0) / groups / series;  // bar centre to bar centre
  if (pitch < 1) {
    fail(chart, "image size",
         std::to_string(width) + " pixels wide is too narrow for " + std::to_string(groups) +
             " groups of " + std::to_string(series) + " bars");
  }

  // Group labels: the largest size at which every one fits on at most two lines, uncut.
  std::vector<std::string> group_names;
  for (const std::string& g : chart.groups) group_names.push_back(clean_utf8(g));
  const int group_room = std::max(1, (plot.x1 - plot.x0) / static_cast<int>(groups) - 2 * s);
  for (plan.group_px = em; plan.group_px > kMinFontPx; --plan.group_px) {
    pen.use(plan.group_px);
    const bool all_fit = std::all_of(group_names.begin(), group_names.end(), [&](auto& g) {
      const std::vector<std::string> lines = wrap(pen, g, group_room);
      return (lines.size() == 1 ? lines[0] : lines[0] + " " + lines[1]) == g;
    });
    if (all_fit) break;
  }
  pen.use(plan.group_px);
  const int group_line = pen.line();
  std::size_t group_line_count = 1;
  for (const std::string& g : group_names) {
    plan.group_lines.push_back(wrap(pen, g, group_room));
    group_line_count = std::max(group_line_count, plan.group_lines.back().size());
  }

  // Legend: a swatch and a name per series, flowed into rows as wide as the image allows.
  pen.use(em);
  const int legend_room = width - 2 * pad, swatch = 7 * s, gap = 12 * s;
  double row_width = 0;
  for (std::size_t i = 0; i < series; ++i) {
    plan.legend_names.push_back(
        fit(pen, clean_utf8(chart.series[i]), legend_room - swatch - 3 * s));
    const double entry = swatch + 3 * s + pen.advance(plan.legend_names.back());
    if (plan.legend_rows.empty() || row_width + gap + entry > legend_room) {
      plan.legend_rows.emplace_back();
      row_width = -gap;
    }
    plan.legend_rows.back().push_back(i);
    row_width += gap + entry;
  }

  // Bottom up: the legend, the group labels, the ticks' room, the x axis.
  plan.legend_y = height - pad - static_cast<int>(plan.legend_rows.size()) * (line + s);
  plot.y1 = plan.legend_y - 2 * pad - static_cast<int>(group_line_count) * group_line - 3 * s - 1;
  if (plot.y1 - plot.y0 < 20 || plot.x1 - plot.x0 < 20) {
    fail(chart, "image size",
         std::to_string(width) + " x " + std::to_string(height) +
             " leaves no room to plot beside this chart's text (text_scale " + std::to_string(s) +
             ")");
  }
  plan.y_label = fit(pen, clean_utf8(chart.y_label), plot.y1 - plot.y0);

  // Ticks: every k-th, the smallest k whose labels are an em apart.
  const std::vector<double>& ticks = plan.axis.ticks;
  int closest = plot.y1 - plot.y0;
  for (std::size_t i = 1; i < ticks.size(); ++i) {
    closest = std::min(
        closest, row_of(layout, plan.axis, ticks[i - 1]) - row_of(layout, plan.axis, ticks[i]));
  }
  closest = std::max(closest, 1);
  const std::size_t every =
      static_cast<std::size_t>((static_cast<int>(em) + closest - 1) / closest);
  for (std::size_t i = 0; i < ticks.size(); i += every) plan.shown_ticks.push_back(i);

  // Value labels and "n/a" marks (no larger than the labels): the largest size at which
  // neighbours do not collide. Unhinted widths scale with the size.
  double widest = 0;  // at one pixel per em
  for (const auto& row : chart.values) {
    plan.value_labels.emplace_back();
    for (const double v : row) {
      plan.value_labels.back().push_back(
          std::isnan(v) ? "" : clean_utf8(format_value(chart.value_format, v)));
      widest = std::max(widest, pen.advance(plan.value_labels.back().back()) / em);
    }
  }
  for (double px = em; px >= kMinFontPx && chart.label_values && widest > 0; --px) {
    if (widest * px + s <= pitch) {
      plan.value_px = px;
      break;
    }
  }
  const double missing_width = pen.advance("n/a") / em;
  for (double px = plan.value_px > 0 ? plan.value_px : em; px >= kMinFontPx; --px) {
    if (missing_width * px + s <= pitch) {
      plan.missing_px = px;
      break;
    }
  }
  return plan;
}

}  // namespace posetriage::experiments::io::plot_detail
