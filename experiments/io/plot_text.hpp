#pragma once

// Text for the bar charts (experiments/io/plot.cpp): UTF-8 made safe for cairo, and a pen that
// measures and draws it in the system's sans-serif face. Internal to plot.cpp and plot_layout.cpp.

#include <cairo.h>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace posetriage::experiments::io::plot_detail {

using Rgb = std::array<std::uint8_t, 3>;

struct SurfaceDeleter {
  void operator()(cairo_surface_t* surface) const { cairo_surface_destroy(surface); }
};
struct ContextDeleter {
  void operator()(cairo_t* cr) const { cairo_destroy(cr); }
};
using Surface = std::unique_ptr<cairo_surface_t, SurfaceDeleter>;
using Context = std::unique_ptr<cairo_t, ContextDeleter>;

/// `text` as UTF-8 that cairo accepts: each byte that does not start a well-formed sequence
/// (RFC 3629: shortest form, no surrogates, at most U+10FFFF) becomes '?', and so does each byte
/// of a control character or a noncharacter (U+FDD0-U+FDEF, U+xFFFE, U+xFFFF).
std::string clean_utf8(const std::string& text);

/// Text through one cairo context, in the sans-serif face: measured for the layout, drawn onto the
/// chart. Metrics are not hinted, so widths scale with the size and are the same on pixel and
/// vector surfaces. Sizes and distances are in surface units (pixels); every string must be
/// valid UTF-8 (clean_utf8).
class Pen {
 public:
  explicit Pen(cairo_t* cr);

  /// Sets the em size and weight of the text that follows.
  const Pen& use(double px, bool bold = false) const;
  /// How far the text advances the pen.
  double advance(const std::string& text) const { return extents(text).x_advance; }
  /// The box of the text's ink relative to its origin on the baseline.
  cairo_text_extents_t extents(const std::string& text) const;
  /// The room a line claims above and below the baseline.
  double ascent() const { return font().ascent; }
  double descent() const { return font().descent; }
  /// Whole pixels from one line's top to the next.
  int line() const;

  /// Draws `text` from (x, baseline), or reading upwards from there when `upwards`.
  void show(const std::string& text, double x, double baseline, const Rgb& colour,
            bool upwards = false) const;

 private:
  cairo_font_extents_t font() const;
  cairo_t* cr_;
};

/// A context on a one-pixel surface, for measuring text before anything is drawn.
Context measuring_context();

/// The longest prefix of `text` (whole code points) that fits `max_width`, marked with an
/// ellipsis when cut; in the pen's current font.
std::string fit(const Pen& pen, const std::string& text, double max_width);

/// Up to two lines of at most `max_width`, broken at a space; in the pen's current font.
std::vector<std::string> wrap(const Pen& pen, const std::string& text, double max_width);

}  // namespace posetriage::experiments::io::plot_detail
