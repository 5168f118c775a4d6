#include "experiments/io/figures.hpp"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/error.hpp"
#include "experiments/io/plot_surface.hpp"
#include "experiments/io/plot_text.hpp"

namespace posetriage::experiments::io {

namespace {

using plot_detail::fill;
using plot_detail::Pen;
using plot_detail::Rgb;

using plot_detail::kGrid;
using plot_detail::kInk;
using plot_detail::kText;
using plot_detail::kWhite;
constexpr int kPad = 8;
constexpr double kTextPx = 12, kTitlePx = 14;
constexpr int kMinSide = 120, kMaxSide = 32767;
constexpr std::size_t kMaxClasses = 16, kMaxPanels = 4, kMaxSeries = 8;

[[noreturn]] void fail(const std::string& figure, const std::string& field,
                       const std::string& what) {
  throw core::InputError(figure + " " + field, what);
}

std::string figure_name(const char* kind, const std::string& title) {
  return title.empty() ? kind : std::string(kind) + " '" + title + "'";
}

void check_size(const std::string& figure, int width, int height) {
  if (width < kMinSide || height < kMinSide || width > kMaxSide || height > kMaxSide) {
    fail(figure, "image size",
         std::to_string(width) + " x " + std::to_string(height) + " is outside " +
             std::to_string(kMinSide) + "-" + std::to_string(kMaxSide) + " pixels a side");
  }
}

std::string cleaned(const std::string& text) { return plot_detail::clean_utf8(text); }

// ---- confusion matrix ----------------------------------------------------------------------

struct ConfusionPlan {
  ConfusionLayout layout;
  std::string title;
  std::vector<std::string> rows, columns;  // the class names, cut to their room
  double count_px = kTextPx;
};

ConfusionPlan plan_confusion(const ConfusionFigure& figure, int width, int height) {
  const std::string name = figure_name("confusion matrix", figure.title);
  check_size(name, width, height);
  const std::size_t k = figure.classes.size();
  if (k == 0 || k > kMaxClasses)
    fail(name, "classes", std::to_string(k) + " classes; 1-16 are drawn");
  if (figure.counts.size() != k)
    fail(name, "counts",
         std::to_string(figure.counts.size()) + " rows for " + std::to_string(k) + " classes");
  for (std::size_t r = 0; r < k; ++r) {
    if (figure.counts[r].size() != k) {
      fail(name, "counts",
           "row " + std::to_string(r) + " has " + std::to_string(figure.counts[r].size()) +
               " cells for " + std::to_string(k) + " classes");
    }
  }
  const plot_detail::Context cr = plot_detail::measuring_context();
  const Pen pen(cr.get());
  ConfusionPlan plan;
  pen.use(kTitlePx, true);
  const int title_h = figure.title.empty() ? 0 : pen.line() + kPad / 2;
  plan.title = plot_detail::fit(pen, cleaned(figure.title), width - 2 * kPad);
  pen.use(kTextPx);
  double label_w = 0;
  for (const auto& c : figure.classes) label_w = std::max(label_w, pen.advance(cleaned(c)));
  label_w = std::min(label_w, width / 3.0);
  const int left = kPad + pen.line() + kPad / 2 + static_cast<int>(std::ceil(label_w)) + kPad / 2;
  const int top = kPad + title_h;
  const int bottom = kPad / 2 + 2 * pen.line() + kPad;
  const int cell = std::min((width - left - kPad) / static_cast<int>(k),
                            (height - top - bottom) / static_cast<int>(k));
  if (cell < 16) {
    fail(name, "image size",
         std::to_string(width) + " x " + std::to_string(height) + " leaves " +
             std::to_string(cell) + " pixels a cell for " + std::to_string(k) +
             " classes; at least 16 are needed");
  }
  plan.layout.cell = cell;
  plan.layout.cells = {left, top, left + cell * static_cast<int>(k),
                       top + cell * static_cast<int>(k)};
  for (const auto& c : figure.classes) {
    plan.rows.push_back(plot_detail::fit(pen, cleaned(c), label_w));
    plan.columns.push_back(plot_detail::fit(pen, cleaned(c), cell - 2));
  }
  plan.count_px = std::min(kTextPx * 1.25, cell * 0.3);
  return plan;
}

void draw_confusion(cairo_t* cr, const ConfusionFigure& figure, const ConfusionPlan& plan,
                    int width, int height) {
  const Pen pen(cr);
  const PixelRect& g = plan.layout.cells;
  const int cell = plan.layout.cell;
  fill(cr, 0, 0, width, height, kWhite);
  const std::size_t k = figure.classes.size();
  for (std::size_t r = 0; r < k; ++r) {
    std::size_t row = 0;
    for (const std::size_t n : figure.counts[r]) row += n;
    for (std::size_t c = 0; c < k; ++c) {
      const std::size_t n = figure.counts[r][c];
      const double share = row ? static_cast<double>(n) / static_cast<double>(row) : 0.0;
      const int x = g.x0 + static_cast<int>(c) * cell, y = g.y0 + static_cast<int>(r) * cell;
      fill(cr, x + 1, y + 1, x + cell - 1, y + cell - 1, confusion_shade(share));
      const std::string digits = std::to_string(n);
      pen.use(plan.count_px, true);
      const cairo_text_extents_t e = pen.extents(digits);
      pen.show(digits, x + (cell - e.x_advance) / 2, y + (cell + e.height) / 2,
               share > 0.5 ? kWhite : kInk);
    }
  }
  pen.use(kTextPx);
  for (std::size_t r = 0; r < k; ++r) {
    const double centre = g.y0 + (r + 0.5) * cell;
    pen.show(plan.rows[r], g.x0 - kPad / 2 - pen.advance(plan.rows[r]), centre + 0.36 * kTextPx,
             kText);
  }
  for (std::size_t c = 0; c < k; ++c) {
    const double centre = g.x0 + (c + 0.5) * cell;
    pen.show(plan.columns[c], centre - pen.advance(plan.columns[c]) / 2,
             g.y1 + kPad / 2 + pen.ascent(), kText);
  }
  pen.show("predicted", (g.x0 + g.x1 - pen.advance("predicted")) / 2,
           g.y1 + kPad / 2 + pen.line() + pen.ascent(), kInk);
  pen.show("truth", kPad + pen.ascent(), (g.y0 + g.y1 + pen.advance("truth")) / 2, kInk, true);
  if (!plan.title.empty()) {
    pen.use(kTitlePx, true);
    pen.show(plan.title, (width - pen.advance(plan.title)) / 2, kPad + pen.ascent(), kInk);
  }
}

// ---- curves --------------------------------------------------------------------------------

struct PanelPlan {
  int left = 0;  // the panel's first column (its y label is drawn from there)
  std::string title, y_label;
  std::vector<std::string> legend;
  std::vector<double> ticks;
  std::vector<std::string> tick_labels;
};

struct LinePlan {
  LineLayout layout;
  std::vector<PanelPlan> panels;
  std::vector<std::size_t> x_ticks;  // point indices (0-based) with a label
  std::string x_label;
  std::size_t points = 0;
};

std::string tick_text(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", std::abs(v) < 1e-12 ? 0.0 : v);
  return buffer;
}

LinePlan plan_lines(const LineFigure& figure, int width, int height) {
  const std::string name = "line figure";
  check_size(name, width, height);
  const std::size_t panels = figure.panels.size();
  if (panels == 0 || panels > kMaxPanels)
    fail(name, "panels", std::to_string(panels) + " panels; 1-4 are drawn");
  LinePlan plan;
  plan.points = figure.panels[0].values.empty() ? 0 : figure.panels[0].values[0].size();
  const plot_detail::Context cr = plot_detail::measuring_context();
  const Pen pen(cr.get());
  const int panel_w = (width - kPad) / static_cast<int>(panels);
  for (std::size_t p = 0; p < panels; ++p) {
    const LinePanel& panel = figure.panels[p];
    const std::string field = "panels[" + std::to_string(p) + "]";
    if (panel.series.empty() || panel.series.size() > kMaxSeries)
      fail(name, field + ".series", std::to_string(panel.series.size()) + " series; 1-8 are drawn");
    if (panel.values.size() != panel.series.size()) {
      fail(name, field + ".values",
           std::to_string(panel.values.size()) + " rows for " +
               std::to_string(panel.series.size()) + " series");
    }
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t s = 0; s < panel.values.size(); ++s) {
      if (panel.values[s].size() != plan.points || plan.points == 0) {
        fail(name, field + ".values[" + std::to_string(s) + "]",
             std::to_string(panel.values[s].size()) + " points; every series needs the same " +
                 "number, at least 1");
      }
      for (const double v : panel.values[s]) {
        if (std::isinf(v))
          fail(name, field + ".values[" + std::to_string(s) + "]", "a value is infinite");
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
      }
    }
    for (const auto& [bound, key] : {std::pair{panel.y_min, ".y_min"}, {panel.y_max, ".y_max"}}) {
      if (bound && !std::isfinite(*bound)) fail(name, field + key, "is not finite");
    }
    if (!std::isfinite(lo)) lo = 0, hi = 1;
    lo = panel.y_min.value_or(lo);
    hi = panel.y_max.value_or(hi);
    if (panel.y_min && panel.y_max && !(*panel.y_min < *panel.y_max))
      fail(name, field + ".y_min", "must be below y_max");
    if (!(lo < hi)) {
      const double half = std::max(0.5, std::abs(lo) * 0.05);
      if (!panel.y_min) lo -= half;
      if (!panel.y_max) hi += half;
      if (!(lo < hi)) fail(name, field + ".y_min", "leaves an empty range with the data");
    }
    for (const double v : panel.grid) {
      if (!std::isfinite(v)) fail(name, field + ".grid", "a grid value is not finite");
    }
    PanelPlan pp;
    pen.use(kTextPx);
    for (int t = 0; t <= 4; ++t) {
      pp.ticks.push_back(lo + (hi - lo) * t / 4.0);
      pp.tick_labels.push_back(tick_text(pp.ticks.back()));
    }
    double tick_w = 0;
    for (const auto& l : pp.tick_labels) tick_w = std::max(tick_w, pen.advance(l));
    pp.left = kPad + static_cast<int>(p) * panel_w;
    const int x0 = pp.left + pen.line() + kPad / 2 + static_cast<int>(std::ceil(tick_w)) + 6;
    const int x1 = kPad + static_cast<int>(p + 1) * panel_w - kPad;
    pen.use(kTitlePx, true);
    const int title_h = pen.line();
    pp.title = plot_detail::fit(pen, cleaned(panel.title), x1 - x0);
    pen.use(kTextPx);
    const int y0 = kPad + title_h + pen.line() + kPad;
    const int y1 = height - kPad - 2 * pen.line() - 4;
    if (x1 - x0 < 40 || y1 - y0 < 40) {
      fail(name, "image size",
           std::to_string(width) + " x " + std::to_string(height) + " leaves no room for " +
               std::to_string(panels) + " panels");
    }
    pp.y_label = plot_detail::fit(pen, cleaned(panel.y_label), y1 - y0);
    const double legend_room = static_cast<double>(x1 - x0) / panel.series.size() - 14;
    for (const auto& s : panel.series)
      pp.legend.push_back(plot_detail::fit(pen, cleaned(s), std::max(0.0, legend_room)));
    plan.layout.plots.push_back({x0, y0, x1, y1});
    plan.layout.y_min.push_back(lo);
    plan.layout.y_max.push_back(hi);
    plan.panels.push_back(std::move(pp));
  }
  // About five labelled points on the x axis, the first and the last among them.
  const std::size_t step = std::max<std::size_t>(1, (plan.points + 4) / 5);
  for (std::size_t i = 0; i < plan.points; i += step) plan.x_ticks.push_back(i);
  if (plan.x_ticks.back() != plan.points - 1) {
    if (plan.points - 1 - plan.x_ticks.back() < step / 2 + 1 && plan.x_ticks.size() > 1)
      plan.x_ticks.back() = plan.points - 1;
    else
      plan.x_ticks.push_back(plan.points - 1);
  }
  pen.use(kTextPx);
  plan.x_label = plot_detail::fit(pen, cleaned(figure.x_label), width - 2 * kPad);
  return plan;
}

double column_of(const PixelRect& plot, std::size_t i, std::size_t n) {
  return plot.x0 + static_cast<double>(i) / static_cast<double>(std::max<std::size_t>(n - 1, 1)) *
                       (plot.x1 - 1 - plot.x0);
}

double row_of(const PixelRect& plot, double lo, double hi, double v) {
  return plot.y1 - 1 - (v - lo) / (hi - lo) * (plot.y1 - 1 - plot.y0);
}

void draw_lines(cairo_t* cr, const LineFigure& figure, const LinePlan& plan, int width,
                int height) {
  const Pen pen(cr);
  fill(cr, 0, 0, width, height, kWhite);
  const std::size_t n = plan.points;
  for (std::size_t p = 0; p < figure.panels.size(); ++p) {
    const LinePanel& panel = figure.panels[p];
    const PanelPlan& pp = plan.panels[p];
    const PixelRect& plot = plan.layout.plots[p];
    const double lo = plan.layout.y_min[p], hi = plan.layout.y_max[p];
    const auto row = [&](double v) { return row_of(plot, lo, hi, v); };
    for (const double v : panel.grid) {
      if (v < lo || v > hi) continue;
      const int r = static_cast<int>(std::lround(row(v)));
      fill(cr, plot.x0, r, plot.x1, r + 1, kGrid);
    }
    // The curves, clipped to the data area; NaN leaves a gap, a lone point is a dot.
    cairo_save(cr);
    cairo_rectangle(cr, plot.x0, plot.y0, plot.x1 - plot.x0, plot.y1 - plot.y0);
    cairo_clip(cr);
    cairo_set_line_width(cr, 2.0);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    for (std::size_t s = 0; s < panel.values.size(); ++s) {
      const Rgb c = series_colour(static_cast<int>(s));
      cairo_set_source_rgb(cr, c[0] / 255.0, c[1] / 255.0, c[2] / 255.0);
      bool open = false;
      for (std::size_t i = 0; i < n; ++i) {
        const double v = panel.values[s][i];
        if (std::isnan(v)) {
          open = false;
          continue;
        }
        const double x = column_of(plot, i, n) + 0.5, y = row(v) + 0.5;
        const bool lone = !open && (i + 1 == n || std::isnan(panel.values[s][i + 1]));
        if (lone) cairo_rectangle(cr, x - 2, y - 2, 4, 4);
        if (open)
          cairo_line_to(cr, x, y);
        else
          cairo_move_to(cr, x, y);
        open = true;
      }
      cairo_stroke(cr);
    }
    cairo_restore(cr);
    // Axes, ticks, labels.
    fill(cr, plot.x0 - 1, plot.y0, plot.x0, plot.y1 + 1, kInk);
    fill(cr, plot.x0 - 1, plot.y1, plot.x1, plot.y1 + 1, kInk);
    pen.use(kTextPx);
    for (std::size_t t = 0; t < pp.ticks.size(); ++t) {
      const int r = static_cast<int>(std::lround(row(pp.ticks[t])));
      fill(cr, plot.x0 - 4, r, plot.x0 - 1, r + 1, kInk);
      pen.show(pp.tick_labels[t], plot.x0 - 6 - pen.advance(pp.tick_labels[t]), r + 0.36 * kTextPx,
               kText);
    }
    for (const std::size_t i : plan.x_ticks) {
      const int c = static_cast<int>(std::lround(column_of(plot, i, n)));
      fill(cr, c, plot.y1 + 1, c + 1, plot.y1 + 4, kInk);
      const std::string label = std::to_string(i + 1);
      pen.show(label, c - pen.advance(label) / 2, plot.y1 + 4 + pen.ascent(), kText);
    }
    pen.show(pp.y_label, pp.left + pen.ascent(), (plot.y0 + plot.y1 + pen.advance(pp.y_label)) / 2,
             kText, true);
    // The legend under the title, each swatch on its name's baseline.
    double x = plot.x0;
    const double baseline = plot.y0 - kPad - pen.descent();
    for (std::size_t s = 0; s < pp.legend.size(); ++s) {
      const int left = static_cast<int>(x);
      fill(cr, left, static_cast<int>(baseline) - 8, left + 8, static_cast<int>(baseline),
           series_colour(static_cast<int>(s)));
      pen.show(pp.legend[s], x + 11, baseline, kText);
      x += 11 + pen.advance(pp.legend[s]) + 14;
    }
    if (!pp.title.empty()) {
      pen.use(kTitlePx, true);
      pen.show(pp.title, (plot.x0 + plot.x1 - pen.advance(pp.title)) / 2, kPad + pen.ascent(),
               kInk);
    }
  }
  pen.use(kTextPx);
  pen.show(plan.x_label, (width - pen.advance(plan.x_label)) / 2, height - kPad - pen.descent(),
           kInk);
}

}  // namespace

std::array<std::uint8_t, 3> confusion_shade(double share) {
  const Rgb full = series_colour(0);
  const double s = std::clamp(share, 0.0, 1.0);
  Rgb out{};
  for (int i = 0; i < 3; ++i)
    out[i] = static_cast<std::uint8_t>(std::lround(255 + s * (full[i] - 255.0)));
  return out;
}

ConfusionLayout layout_confusion(const ConfusionFigure& figure, int width, int height) {
  return plan_confusion(figure, width, height).layout;
}

std::vector<std::uint8_t> render_confusion(const ConfusionFigure& figure, int width, int height) {
  const ConfusionPlan plan = plan_confusion(figure, width, height);
  return plot_detail::draw_rgb(
      figure_name("confusion matrix", figure.title), width, height,
      [&](cairo_t* cr) { draw_confusion(cr, figure, plan, width, height); });
}

void write_confusion(const std::string& path, const ConfusionFigure& figure, int width,
                     int height) {
  plot_detail::write_planned(
      path, width, height, figure_name("confusion matrix", figure.title), figure.title,
      [&] { return plan_confusion(figure, width, height); },
      [&](cairo_t* cr, const ConfusionPlan& plan) {
        draw_confusion(cr, figure, plan, width, height);
      });
}

LineLayout layout_lines(const LineFigure& figure, int width, int height) {
  return plan_lines(figure, width, height).layout;
}

std::vector<std::uint8_t> render_lines(const LineFigure& figure, int width, int height) {
  const LinePlan plan = plan_lines(figure, width, height);
  return plot_detail::draw_rgb("line figure", width, height,
                               [&](cairo_t* cr) { draw_lines(cr, figure, plan, width, height); });
}

void write_lines(const std::string& path, const LineFigure& figure, int width, int height) {
  plot_detail::write_planned(
      path, width, height, "line figure", "", [&] { return plan_lines(figure, width, height); },
      [&](cairo_t* cr, const LinePlan& plan) { draw_lines(cr, figure, plan, width, height); });
}

}  // namespace posetriage::experiments::io
