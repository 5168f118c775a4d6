#include "experiments/io/plot.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <system_error>

#include "core/error.hpp"
#include "experiments/io/png_writer.hpp"

namespace posetriage::experiments {

namespace {

using Rgb = std::array<std::uint8_t, 3>;

constexpr Rgb kWhite = {255, 255, 255};
constexpr Rgb kInk = {20, 20, 20};         // title, axes
constexpr Rgb kText = {50, 50, 50};        // tick, group, legend and value labels
constexpr Rgb kGrid = {225, 225, 225};     // horizontal grid lines
constexpr Rgb kMissing = {150, 150, 150};  // "n/a" marks
constexpr Rgb kWhisker = {40, 40, 40};

// The bitmap font: printable ASCII 32-126, 5 columns x 9 rows per glyph (7 above the baseline, 2
// for descenders), one byte per row with bit 4 the leftmost column. Glyphs advance by 6 columns
// and lines by 10 rows, times the scale.
constexpr int kGlyphW = 5;
constexpr int kGlyphH = 9;
constexpr int kAdvance = 6;
constexpr int kLineH = 10;
constexpr std::uint8_t kGlyphs[95][kGlyphH] = {
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00},  // space
    {0x04, 0x04, 0x04, 0x04, 0x04, 0x00, 0x04, 0x00, 0x00},  // !
    {0x0A, 0x0A, 0x0A, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00},  // "
    {0x0A, 0x0A, 0x1F, 0x0A, 0x1F, 0x0A, 0x0A, 0x00, 0x00},  // #
    {0x04, 0x0F, 0x14, 0x0E, 0x05, 0x1E, 0x04, 0x00, 0x00},  // $
    {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03, 0x00, 0x00},  // %
    {0x0C, 0x12, 0x14, 0x08, 0x15, 0x12, 0x0D, 0x00, 0x00},  // &
    {0x04, 0x04, 0x08, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00},  // '
    {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02, 0x00, 0x00},  // (
    {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08, 0x00, 0x00},  // )
    {0x00, 0x04, 0x15, 0x0E, 0x15, 0x04, 0x00, 0x00, 0x00},  // *
    {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00, 0x00, 0x00},  // +
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C, 0x04, 0x08},  // ,
    {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00, 0x00, 0x00},  // -
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C, 0x00, 0x00},  // .
    {0x01, 0x02, 0x02, 0x04, 0x08, 0x08, 0x10, 0x00, 0x00},  // /
    {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E, 0x00, 0x00},  // 0
    {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E, 0x00, 0x00},  // 1
    {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F, 0x00, 0x00},  // 2
    {0x0E, 0x11, 0x01, 0x06, 0x01, 0x11, 0x0E, 0x00, 0x00},  // 3
    {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02, 0x00, 0x00},  // 4
    {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E, 0x00, 0x00},  // 5
    {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E, 0x00, 0x00},  // 6
    {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08, 0x00, 0x00},  // 7
    {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E, 0x00, 0x00},  // 8
    {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C, 0x00, 0x00},  // 9
    {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00, 0x00, 0x00},  // :
    {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x04, 0x08, 0x00},  // ;
    {0x02, 0x04, 0x08, 0x10, 0x08, 0x04, 0x02, 0x00, 0x00},  // <
    {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00, 0x00, 0x00},  // =
    {0x08, 0x04, 0x02, 0x01, 0x02, 0x04, 0x08, 0x00, 0x00},  // >
    {0x0E, 0x11, 0x01, 0x02, 0x04, 0x00, 0x04, 0x00, 0x00},  // ?
    {0x0E, 0x11, 0x17, 0x15, 0x17, 0x10, 0x0F, 0x00, 0x00},  // @
    {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11, 0x00, 0x00},  // A
    {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E, 0x00, 0x00},  // B
    {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E, 0x00, 0x00},  // C
    {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C, 0x00, 0x00},  // D
    {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F, 0x00, 0x00},  // E
    {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10, 0x00, 0x00},  // F
    {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F, 0x00, 0x00},  // G
    {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11, 0x00, 0x00},  // H
    {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E, 0x00, 0x00},  // I
    {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C, 0x00, 0x00},  // J
    {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11, 0x00, 0x00},  // K
    {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F, 0x00, 0x00},  // L
    {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11, 0x00, 0x00},  // M
    {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11, 0x00, 0x00},  // N
    {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E, 0x00, 0x00},  // O
    {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10, 0x00, 0x00},  // P
    {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D, 0x00, 0x00},  // Q
    {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11, 0x00, 0x00},  // R
    {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E, 0x00, 0x00},  // S
    {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04, 0x00, 0x00},  // T
    {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E, 0x00, 0x00},  // U
    {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04, 0x00, 0x00},  // V
    {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A, 0x00, 0x00},  // W
    {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11, 0x00, 0x00},  // X
    {0x11, 0x11, 0x0A, 0x04, 0x04, 0x04, 0x04, 0x00, 0x00},  // Y
    {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F, 0x00, 0x00},  // Z
    {0x0E, 0x08, 0x08, 0x08, 0x08, 0x08, 0x0E, 0x00, 0x00},  // [
    {0x10, 0x08, 0x08, 0x04, 0x02, 0x02, 0x01, 0x00, 0x00},  // backslash
    {0x0E, 0x02, 0x02, 0x02, 0x02, 0x02, 0x0E, 0x00, 0x00},  // ]
    {0x04, 0x0A, 0x11, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00},  // ^
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F, 0x00},  // _
    {0x08, 0x04, 0x02, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00},  // `
    {0x00, 0x00, 0x0E, 0x01, 0x0F, 0x11, 0x0F, 0x00, 0x00},  // a
    {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x1E, 0x00, 0x00},  // b
    {0x00, 0x00, 0x0E, 0x10, 0x10, 0x11, 0x0E, 0x00, 0x00},  // c
    {0x01, 0x01, 0x0D, 0x13, 0x11, 0x11, 0x0F, 0x00, 0x00},  // d
    {0x00, 0x00, 0x0E, 0x11, 0x1F, 0x10, 0x0E, 0x00, 0x00},  // e
    {0x06, 0x09, 0x08, 0x1C, 0x08, 0x08, 0x08, 0x00, 0x00},  // f
    {0x00, 0x00, 0x0F, 0x11, 0x11, 0x11, 0x0F, 0x01, 0x0E},  // g
    {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x11, 0x00, 0x00},  // h
    {0x04, 0x00, 0x0C, 0x04, 0x04, 0x04, 0x0E, 0x00, 0x00},  // i
    {0x02, 0x00, 0x06, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C},  // j
    {0x10, 0x10, 0x12, 0x14, 0x18, 0x14, 0x12, 0x00, 0x00},  // k
    {0x0C, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E, 0x00, 0x00},  // l
    {0x00, 0x00, 0x1A, 0x15, 0x15, 0x11, 0x11, 0x00, 0x00},  // m
    {0x00, 0x00, 0x16, 0x19, 0x11, 0x11, 0x11, 0x00, 0x00},  // n
    {0x00, 0x00, 0x0E, 0x11, 0x11, 0x11, 0x0E, 0x00, 0x00},  // o
    {0x00, 0x00, 0x1E, 0x11, 0x11, 0x11, 0x1E, 0x10, 0x10},  // p
    {0x00, 0x00, 0x0F, 0x11, 0x11, 0x11, 0x0F, 0x01, 0x01},  // q
    {0x00, 0x00, 0x16, 0x19, 0x10, 0x10, 0x10, 0x00, 0x00},  // r
    {0x00, 0x00, 0x0F, 0x10, 0x0E, 0x01, 0x1E, 0x00, 0x00},  // s
    {0x08, 0x08, 0x1C, 0x08, 0x08, 0x09, 0x06, 0x00, 0x00},  // t
    {0x00, 0x00, 0x11, 0x11, 0x11, 0x13, 0x0D, 0x00, 0x00},  // u
    {0x00, 0x00, 0x11, 0x11, 0x11, 0x0A, 0x04, 0x00, 0x00},  // v
    {0x00, 0x00, 0x11, 0x11, 0x15, 0x15, 0x0A, 0x00, 0x00},  // w
    {0x00, 0x00, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x00, 0x00},  // x
    {0x00, 0x00, 0x11, 0x11, 0x11, 0x11, 0x0F, 0x01, 0x0E},  // y
    {0x00, 0x00, 0x1F, 0x02, 0x04, 0x08, 0x1F, 0x00, 0x00},  // z
    {0x02, 0x04, 0x04, 0x08, 0x04, 0x04, 0x02, 0x00, 0x00},  // {
    {0x04, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04, 0x00},  // |
    {0x08, 0x04, 0x04, 0x02, 0x04, 0x04, 0x08, 0x00, 0x00},  // }
    {0x00, 0x00, 0x08, 0x15, 0x02, 0x00, 0x00, 0x00, 0x00},  // ~
};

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

constexpr int kMinWidth = 200;
constexpr int kMinHeight = 150;
constexpr int kMaxTextScale = 16;

// An RGB image whose writes are clipped to its bounds.
struct Canvas {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;

  Canvas(int w, int h) : width(w), height(h), rgb(static_cast<std::size_t>(w) * h * 3, 255) {}

  // Fills columns [x0, x1) of rows [y0, y1).
  void fill(int x0, int y0, int x1, int y1, const Rgb& colour) {
    x0 = std::max(x0, 0), y0 = std::max(y0, 0), x1 = std::min(x1, width), y1 = std::min(y1, height);
    for (int y = y0; y < y1; ++y) {
      for (int x = x0; x < x1; ++x) {
        std::copy(colour.begin(), colour.end(),
                  &rgb[(static_cast<std::size_t>(y) * width + x) * 3]);
      }
    }
  }
};

int text_width(const std::string& text, int scale) {
  return text.empty() ? 0
                      : (static_cast<int>(text.size()) * kAdvance - (kAdvance - kGlyphW)) * scale;
}

const std::uint8_t* glyph(char c) {
  const int code = static_cast<unsigned char>(c);
  return kGlyphs[(code >= 32 && code <= 126 ? code : '?') - 32];
}

// Draws `text` with its box's top-left corner at (x, y). `vertical` turns it a quarter turn
// counter-clockwise (reading upwards); its box is then kGlyphH * scale wide.
void draw_text(Canvas& canvas, const std::string& text, int x, int y, int scale, const Rgb& colour,
               bool vertical = false) {
  const int length = text_width(text, scale);
  for (std::size_t i = 0; i < text.size(); ++i) {
    const std::uint8_t* rows = glyph(text[i]);
    for (int gy = 0; gy < kGlyphH; ++gy) {
      for (int gx = 0; gx < kGlyphW; ++gx) {
        if ((rows[gy] & (0x10 >> gx)) == 0) continue;
        // u runs along the text, v across it (downwards for horizontal text), in pixels.
        const int u = (static_cast<int>(i) * kAdvance + gx) * scale;
        const int v = gy * scale;
        if (vertical) {
          canvas.fill(x + v, y + length - u - scale, x + v + scale, y + length - u, colour);
        } else {
          canvas.fill(x + u, y + v, x + u + scale, y + v + scale, colour);
        }
      }
    }
  }
}

// The longest prefix of `text` that fits `max_width` pixels, marked with ".." when cut.
std::string fit(const std::string& text, int max_width, int scale) {
  if (text_width(text, scale) <= max_width) return text;
  for (std::size_t n = text.size(); n-- > 0;) {
    const std::string cut = text.substr(0, n) + "..";
    if (text_width(cut, scale) <= max_width) return cut;
  }
  return "";
}

std::string str(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", v);
  return buffer;
}

[[noreturn]] void fail(const BarChart& chart, const std::string& field, const std::string& what) {
  const std::string chart_name =
      chart.title.empty() ? "bar chart" : "bar chart '" + chart.title + "'";
  throw core::InputError(chart_name + " " + field, what);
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
  if (chart.groups.empty()) fail(chart, "groups", "is empty; a chart needs at least one group");
  if (chart.series.empty()) fail(chart, "series", "is empty; a chart needs at least one series");
  if (chart.series.size() > kPalette.size()) {
    fail(chart, "series",
         "has " + std::to_string(chart.series.size()) + " entries; at most " +
             std::to_string(kPalette.size()) + " have distinct colours");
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

// The y axis: its range, where its ticks go and what they say.
struct Axis {
  double lo = 0, hi = 1;
  bool log = false;
  std::vector<double> ticks;
  std::vector<std::string> labels;

  // Where v sits between the bottom (0) and the top (1) of the axis.
  double fraction(double v) const {
    if (log) return (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo));
    return (v - lo) / (hi - lo);
  }
};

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

// Everything placed: the public layout plus the fitted text and the sizes it is drawn at.
struct Plan {
  BarChartLayout layout;
  Axis axis;
  int pad = 4;                 // margin, pixels
  std::string title, y_label;  // cut to the space they have
  int title_scale = 1;
  std::vector<std::size_t> shown_ticks;  // indices of ticks whose labels do not overlap
  int group_scale = 1;
  std::vector<std::vector<std::string>> group_lines;  // [group][line]
  std::vector<std::string> legend_names;              // [series], cut to the image's width
  std::vector<std::vector<std::size_t>> legend_rows;  // the series in each legend row
  int legend_y = 0;                                   // top row of the legend
  int value_scale = 0;                                // 0 = no value labels
  int missing_scale = 0;                              // 0 = a dash instead of "n/a"
};

// The columns [x0, x1) of a bar and its centre column.
struct BarColumns {
  int x0, x1, centre;
};

// Bar (s, g) placed as documented on BarChartLayout; wide bars keep a one-pixel gap to their
// right-hand neighbour.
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

// The row of value v, clamped into the plot, as documented on BarChartLayout.
int row_of(const BarChartLayout& layout, const Axis& axis, double v) {
  const PixelRect& plot = layout.plot;
  const double f = std::clamp(axis.fraction(v), 0.0, 1.0);
  return plot.y1 - 1 - static_cast<int>(std::lround(f * (plot.y1 - 1 - plot.y0)));
}

// Up to two lines of at most `max_width` pixels, broken at a space.
std::vector<std::string> wrap(const std::string& text, int max_width, int scale) {
  if (text_width(text, scale) <= max_width) return {text};
  for (std::size_t cut = text.rfind(' '); cut != std::string::npos && cut > 0;
       cut = text.rfind(' ', cut - 1)) {
    if (text_width(text.substr(0, cut), scale) <= max_width) {
      return {text.substr(0, cut), fit(text.substr(cut + 1), max_width, scale)};
    }
  }
  return {fit(text, max_width, scale)};
}

Plan plan_chart(const BarChart& chart, int width, int height) {
  check_chart(chart, width, height);
  Plan plan;
  BarChartLayout& layout = plan.layout;
  PixelRect& plot = layout.plot;
  const std::size_t series = chart.series.size(), groups = chart.groups.size();
  const int s = chart.text_scale > 0 ? chart.text_scale
                                     : std::clamp(std::min(width / 480, height / 270), 1, 4);
  const int pad = plan.pad = 4 * s;
  layout.text_scale = s;
  plan.axis = chart.log_y ? log_axis(chart) : linear_axis(chart);
  layout.y_min = plan.axis.lo, layout.y_max = plan.axis.hi;

  // Title: centred at the top, a size larger than the rest where it fits.
  layout.title = {width / 2, pad, width / 2, pad};
  if (!chart.title.empty()) {
    plan.title_scale = s + 1;
    while (plan.title_scale > 1 && text_width(chart.title, plan.title_scale) > width - 2 * pad)
      --plan.title_scale;
    plan.title = fit(chart.title, width - 2 * pad, plan.title_scale);
    const int w = text_width(plan.title, plan.title_scale);
    layout.title = {(width - w) / 2, pad, (width - w) / 2 + w, pad + kGlyphH * plan.title_scale};
  }
  // Headroom over the plot for the value labels of the tallest bars.
  plot.y0 = layout.title.y1 + pad + kLineH * s;

  // Left to right: the y label, the tick labels, the ticks, the axis, the plot.
  int tick_label_width = 0;
  for (const std::string& label : plan.axis.labels)
    tick_label_width = std::max(tick_label_width, text_width(label, s));
  plot.x0 = pad + (chart.y_label.empty() ? 0 : kGlyphH * s + pad) + tick_label_width + 5 * s + 1;
  plot.x1 = width - 2 * pad;
  const double pitch = 0.8 * (plot.x1 - plot.x0) / groups / series;  // bar centre to bar centre
  if (pitch < 1) {
    fail(chart, "image size",
         std::to_string(width) + " pixels wide is too narrow for " + std::to_string(groups) +
             " groups of " + std::to_string(series) + " bars");
  }

  // Group labels: the largest scale at which every one fits on at most two lines, uncut.
  const int group_room = std::max(1, (plot.x1 - plot.x0) / static_cast<int>(groups) - 2 * s);
  for (plan.group_scale = s; plan.group_scale > 1; --plan.group_scale) {
    const bool all_fit =
        std::all_of(chart.groups.begin(), chart.groups.end(), [&](const std::string& g) {
          const std::vector<std::string> lines = wrap(g, group_room, plan.group_scale);
          return (lines.size() == 1 ? lines[0] : lines[0] + " " + lines[1]) == g;
        });
    if (all_fit) break;
  }
  std::size_t group_line_count = 1;
  for (const std::string& g : chart.groups) {
    plan.group_lines.push_back(wrap(g, group_room, plan.group_scale));
    group_line_count = std::max(group_line_count, plan.group_lines.back().size());
  }

  // Legend: a swatch and a name per series, flowed into rows as wide as the image allows.
  const int legend_room = width - 2 * pad, swatch = 7 * s, gap = 12 * s;
  double row_width = 0;
  for (std::size_t i = 0; i < series; ++i) {
    plan.legend_names.push_back(fit(chart.series[i], legend_room - swatch - 3 * s, s));
    const int entry = swatch + 3 * s + text_width(plan.legend_names.back(), s);
    if (plan.legend_rows.empty() || row_width + gap + entry > legend_room) {
      plan.legend_rows.emplace_back();
      row_width = -gap;
    }
    plan.legend_rows.back().push_back(i);
    row_width += gap + entry;
  }

  // Bottom up: the legend, the group labels, the ticks' room, the x axis.
  plan.legend_y = height - pad - static_cast<int>(plan.legend_rows.size()) * (kLineH + 1) * s;
  plot.y1 = plan.legend_y - 2 * pad -
            static_cast<int>(group_line_count) * kLineH * plan.group_scale - 3 * s - 1;
  if (plot.y1 - plot.y0 < 20 || plot.x1 - plot.x0 < 20) {
    fail(chart, "image size",
         std::to_string(width) + " x " + std::to_string(height) +
             " leaves no room to plot beside this chart's text (text_scale " + std::to_string(s) +
             ")");
  }
  plan.y_label = fit(chart.y_label, plot.y1 - plot.y0, s);

  // Ticks: every k-th, the smallest k whose labels do not overlap.
  const std::vector<double>& ticks = plan.axis.ticks;
  int closest = plot.y1 - plot.y0;
  for (std::size_t i = 1; i < ticks.size(); ++i) {
    closest = std::min(
        closest, row_of(layout, plan.axis, ticks[i - 1]) - row_of(layout, plan.axis, ticks[i]));
  }
  closest = std::max(closest, 1);
  const std::size_t every = static_cast<std::size_t>((kLineH * s + closest - 1) / closest);
  for (std::size_t i = 0; i < ticks.size(); i += every) plan.shown_ticks.push_back(i);

  // Value labels and "n/a" marks (no larger than the labels): the largest scale at which
  // neighbours do not collide.
  int widest = 0;
  for (const auto& row : chart.values) {
    for (const double v : row) {
      if (!std::isnan(v))
        widest = std::max(widest, text_width(format_value(chart.value_format, v), 1));
    }
  }
  for (int scale = s; scale >= 1 && chart.label_values && widest > 0; --scale) {
    if (widest * scale + scale <= pitch) {
      plan.value_scale = scale;
      break;
    }
  }
  for (int scale = plan.value_scale > 0 ? plan.value_scale : s; scale >= 1; --scale) {
    if (text_width("n/a", scale) + scale <= pitch) {
      plan.missing_scale = scale;
      break;
    }
  }
  return plan;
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
  const BarChartLayout& layout = plan.layout;
  const PixelRect& plot = layout.plot;
  const Axis& axis = plan.axis;
  const int s = layout.text_scale;
  const std::size_t series = chart.series.size(), groups = chart.groups.size();
  const auto row = [&](double v) { return row_of(layout, axis, v); };
  Canvas canvas(width, height);

  // Grid lines at the labelled ticks, under the bars.
  for (const std::size_t i : plan.shown_ticks)
    canvas.fill(plot.x0, row(axis.ticks[i]), plot.x1, row(axis.ticks[i]) + 1, kGrid);

  // Bars from the baseline, whiskers over them, and a zero line where 0 is inside the axis.
  const int base = row(axis.log ? axis.lo : std::clamp(0.0, axis.lo, axis.hi));
  const int thickness = 1 + s / 3;
  for (std::size_t i = 0; i < series; ++i) {
    for (std::size_t g = 0; g < groups; ++g) {
      const double v = chart.values[i][g];
      if (std::isnan(v)) continue;
      const auto [x0, x1, centre] = bar_columns(plot, i, g, series, groups);
      const int top = row(v);
      canvas.fill(x0, std::min(top, base), x1, std::max(top, base) + 1,
                  series_colour(static_cast<int>(i)));
      const double w = chart.whiskers.empty() ? NAN : chart.whiskers[i][g];
      if (std::isnan(w)) continue;
      const int end = row(w), cap = std::max(2, (x1 - x0) / 4);
      canvas.fill(centre - thickness / 2, std::min(top, end), centre - thickness / 2 + thickness,
                  std::max(top, end) + 1, kWhisker);
      canvas.fill(centre - cap, end - thickness / 2, centre + cap + 1,
                  end - thickness / 2 + thickness, kWhisker);
    }
  }
  if (!axis.log && axis.lo < 0 && axis.hi > 0)
    canvas.fill(plot.x0, base, plot.x1, base + 1, {120, 120, 120});

  // Axes, ticks and tick labels (right-aligned, centred on their tick).
  canvas.fill(plot.x0 - 1, plot.y0, plot.x0, plot.y1 + 1, kInk);
  canvas.fill(plot.x0 - 1, plot.y1, plot.x1, plot.y1 + 1, kInk);
  for (const std::size_t i : plan.shown_ticks) {
    const int r = row(axis.ticks[i]);
    canvas.fill(plot.x0 - 1 - 3 * s, r, plot.x0 - 1, r + 1, kInk);
    const std::string& label = axis.labels[i];
    draw_text(canvas, label, plot.x0 - 1 - 5 * s - text_width(label, s), r - 7 * s / 2, s, kText);
  }

  // The y label, reading upwards, centred on the plot.
  draw_text(canvas, plan.y_label, plan.pad, (plot.y0 + plot.y1 - text_width(plan.y_label, s)) / 2,
            s, kText, true);

  // Group labels centred under their groups.
  const int gs = plan.group_scale;
  for (std::size_t g = 0; g < groups; ++g) {
    const int centre = plot.x0 + static_cast<int>((g + 0.5) * (plot.x1 - plot.x0) / groups);
    for (std::size_t line = 0; line < plan.group_lines[g].size(); ++line) {
      const std::string& text = plan.group_lines[g][line];
      draw_text(canvas, text, centre - text_width(text, gs) / 2,
                plot.y1 + 1 + 3 * s + static_cast<int>(line) * kLineH * gs, gs, kText);
    }
  }

  // The legend, each row centred.
  const int swatch = 7 * s, gap = 12 * s;
  for (std::size_t r = 0; r < plan.legend_rows.size(); ++r) {
    int row_width = -gap;
    for (const std::size_t i : plan.legend_rows[r])
      row_width += gap + swatch + 3 * s + text_width(plan.legend_names[i], s);
    int x = (width - row_width) / 2;
    const int y = plan.legend_y + static_cast<int>(r) * (kLineH + 1) * s;
    for (const std::size_t i : plan.legend_rows[r]) {
      canvas.fill(x, y, x + swatch, y + swatch, series_colour(static_cast<int>(i)));
      draw_text(canvas, plan.legend_names[i], x + swatch + 3 * s, y, s, kText);
      x += swatch + 3 * s + text_width(plan.legend_names[i], s) + gap;
    }
  }

  draw_text(canvas, plan.title, layout.title.x0, layout.title.y0, plan.title_scale, kInk);

  // Value labels over their bars (under bars below 0); "n/a" (or a dash) where a value is missing.
  for (std::size_t i = 0; i < series; ++i) {
    for (std::size_t g = 0; g < groups; ++g) {
      const double v = chart.values[i][g];
      const auto [x0, x1, centre] = bar_columns(plot, i, g, series, groups);
      if (std::isnan(v)) {
        const int ms = plan.missing_scale;
        if (ms > 0)
          draw_text(canvas, "n/a", centre - text_width("n/a", ms) / 2, base - 9 * ms, ms, kMissing);
        else
          canvas.fill(x0, base - 2, x1, base, kMissing);
        continue;
      }
      const int vs = plan.value_scale;
      if (vs == 0) continue;
      const double w =
          chart.whiskers.empty() || std::isnan(chart.whiskers[i][g]) ? v : chart.whiskers[i][g];
      const std::string text = format_value(chart.value_format, v);
      const int x = centre - text_width(text, vs) / 2;
      if (v >= (axis.log ? axis.lo : 0.0)) {
        draw_text(canvas, text, x, std::min(row(v), row(w)) - 2 * s - 7 * vs, vs, kText);
      } else {
        draw_text(canvas, text, x, std::max(row(v), row(w)) + 2 * s, vs, kText);
      }
    }
  }
  return std::move(canvas.rgb);
}

void write_bar_chart(const std::string& path, const BarChart& chart, int width, int height) {
  std::vector<std::uint8_t> rgb;
  try {
    rgb = render_bar_chart(chart, width, height);
  } catch (const core::InputError& e) {
    throw core::InputError(path, e.what());
  }
  // Written beside the target, then renamed over it: no reader sees a partial PNG.
  const std::string partial = path + ".partial";
  std::error_code ignored;
  try {
    write_png_rgb(partial, width, height, rgb);
  } catch (const core::InputError& e) {
    std::filesystem::remove(partial, ignored);
    throw core::InputError(path, std::string("cannot write: ") + e.what());
  }
  std::error_code error;
  std::filesystem::rename(partial, path, error);
  if (error) {
    std::filesystem::remove(partial, ignored);
    throw core::InputError(path, "cannot move the written file into place: " + error.message());
  }
}

}  // namespace posetriage::experiments
