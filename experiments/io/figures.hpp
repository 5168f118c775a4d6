#pragma once

#include <optional>
#include <string>
#include <vector>

#include "experiments/io/plot.hpp"

namespace posetriage::experiments::io {

// The learned stages' report figures, drawn with cairo as the bar charts are (experiments/io/
// plot.hpp): a confusion matrix and panels of curves. Each is rendered into RGB pixels or written
// as PNG, SVG or PDF; text is UTF-8 in the system's sans-serif face.

/// A confusion matrix: rows are the truth, columns the prediction. Each cell is shaded by its
/// share of its row (white at 0, the first series colour at 1) and shows its count.
struct ConfusionFigure {
  std::string title;                             ///< Drawn above the matrix; may be empty.
  std::vector<std::string> classes;              ///< 1-16 names, the rows' and columns' labels.
  std::vector<std::vector<std::size_t>> counts;  ///< counts[truth][predicted], classes² cells.
};

/// Where render_confusion draws: cell (r, c) is columns [cells.x0 + c * cell, + cell) and rows
/// [cells.y0 + r * cell, + cell), its shade inset one pixel on every side.
struct ConfusionLayout {
  PixelRect cells;
  int cell = 0;
};

/// The shade of a cell holding `share` (0-1) of its row.
std::array<std::uint8_t, 3> confusion_shade(double share);

/// Checks `figure` and a `width` x `height` image and places the matrix; throws core::InputError
/// naming the field at fault.
ConfusionLayout layout_confusion(const ConfusionFigure& figure, int width, int height);
std::vector<std::uint8_t> render_confusion(const ConfusionFigure& figure, int width, int height);
/// Written as write_bar_chart writes (by extension, beside `path` then renamed).
void write_confusion(const std::string& path, const ConfusionFigure& figure, int width = 480,
                     int height = 420);

/// One panel of curves over a shared x axis (e.g. the epochs 1..n).
struct LinePanel {
  std::string title;                        ///< Drawn above the panel; may be empty.
  std::string y_label;                      ///< Drawn vertically left of the y axis.
  std::vector<std::string> series;          ///< 1-8 legend names, one colour each (series_colour).
  std::vector<std::vector<double>> values;  ///< values[series][i] at x = i + 1; NaN = no point.
  std::optional<double> y_min, y_max;       ///< The y range; unset = from the data.
  std::vector<double> grid;                 ///< y values of light horizontal lines (inside range).
};

/// Panels side by side, sharing the x axis's label.
struct LineFigure {
  std::string x_label;
  std::vector<LinePanel> panels;  ///< 1-4, every series of every panel of the same length >= 1.
};

/// Where render_lines draws: one data area per panel, and each panel's y range. A value v of point
/// i (of n) is at column plot.x0 + i / max(n - 1, 1) * (plot.x1 - 1 - plot.x0) and row
/// plot.y1 - 1 - (v - y_min) / (y_max - y_min) * (plot.y1 - 1 - plot.y0).
struct LineLayout {
  std::vector<PixelRect> plots;
  std::vector<double> y_min, y_max;
};

LineLayout layout_lines(const LineFigure& figure, int width, int height);
std::vector<std::uint8_t> render_lines(const LineFigure& figure, int width, int height);
void write_lines(const std::string& path, const LineFigure& figure, int width = 800,
                 int height = 320);

}  // namespace posetriage::experiments::io
