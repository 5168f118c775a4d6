#pragma once

// Where a figure is drawn (experiments/io/plot.cpp, figures.cpp): cairo surfaces for RGB pixels,
// PNG, SVG and PDF files, written beside their path and renamed into place. Internal to those.

#include <cairo.h>

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace posetriage::experiments::io::plot_detail {

/// Draws a whole figure onto a cairo context of the figure's size in surface units.
using Draw = std::function<void(cairo_t*)>;

enum class FileFormat { kPng, kSvg, kPdf };

/// The format a figure file's extension names (any case); throws core::InputError naming `path`.
FileFormat file_format(const std::string& path);

/// The drawing as 8-bit RGB, row-major, top row first (width * height * 3 bytes); throws
/// core::InputError naming `what` when the surface cannot be made or cairo fails.
std::vector<std::uint8_t> draw_rgb(const std::string& what, int width, int height,
                                   const Draw& draw);

/// Writes the drawing to `path` in the format its extension names: .png (the pixels of draw_rgb),
/// .svg or .pdf (vectors and text, `width` x `height` px or pt), with `title` as the PDF's title
/// metadata when not empty; `what` names the figure in messages (as draw_rgb). The file is written
/// beside `path` and then renamed, so a failure leaves no partial file; throws core::InputError
/// naming `path`.
void write_figure(const std::string& path, int width, int height, const std::string& what,
                  const std::string& title, const Draw& draw);

/// write_figure for a figure that is checked and placed before it is drawn: `plan()` returns the
/// placement or throws core::InputError, rethrown naming `path` before any file is made (an unknown
/// extension is named first); `draw(cr, placement)` then draws it.
template <class PlanFn, class DrawFn>
void write_planned(const std::string& path, int width, int height, const std::string& what,
                   const std::string& title, PlanFn plan, DrawFn draw) {
  file_format(path);
  decltype(plan()) placed;
  try {
    placed = plan();
  } catch (const core::InputError& e) {
    throw core::InputError(path, e.what());
  }
  write_figure(path, width, height, what, title, [&](cairo_t* cr) { draw(cr, placed); });
}

/// The colours every figure shares: background, titles and axes, labels, grid lines.
constexpr std::array<std::uint8_t, 3> kWhite = {255, 255, 255};
constexpr std::array<std::uint8_t, 3> kInk = {20, 20, 20};
constexpr std::array<std::uint8_t, 3> kText = {50, 50, 50};
constexpr std::array<std::uint8_t, 3> kGrid = {225, 225, 225};

/// Fills columns [x0, x1) of rows [y0, y1): whole pixels, so edges are sharp and colours exact.
void fill(cairo_t* cr, int x0, int y0, int x1, int y1, const std::array<std::uint8_t, 3>& colour);

}  // namespace posetriage::experiments::io::plot_detail
