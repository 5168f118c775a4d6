#include "experiments/io/plot_text.hpp"

#include <cmath>
#include <cstdint>

namespace posetriage::experiments::io::plot_detail {

namespace {

constexpr const char* kFace = "sans-serif";

}  // namespace

std::string clean_utf8(const std::string& text) {
  constexpr std::uint32_t kShortest[5] = {0, 0, 0x80, 0x800, 0x10000};  // by sequence length
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    // The sequence's length from its first byte, then the code point its bytes encode.
    const auto b = static_cast<unsigned char>(text[i]);
    const std::size_t n = b < 0x80                 ? 1
                          : b >= 0xC2 && b <= 0xDF ? 2
                          : b >= 0xE0 && b <= 0xEF ? 3
                          : b >= 0xF0 && b <= 0xF4 ? 4
                                                   : 0;
    std::uint32_t cp = n == 1 ? b : b & (0x7F >> n);
    bool ok = n > 0 && i + n <= text.size();
    for (std::size_t k = 1; ok && k < n; ++k) {
      const auto c = static_cast<unsigned char>(text[i + k]);
      ok = (c & 0xC0) == 0x80;
      cp = cp << 6 | (c & 0x3F);
    }
    // Shortest forms only, and none of what cairo refuses or cannot show: control characters,
    // surrogates, noncharacters, code points past U+10FFFF.
    ok = ok && cp >= kShortest[n] && cp <= 0x10FFFF && cp >= 0x20 && !(cp >= 0x7F && cp < 0xA0) &&
         !(cp >= 0xD800 && cp <= 0xDFFF) && !(cp >= 0xFDD0 && cp <= 0xFDEF) &&
         (cp & 0xFFFE) != 0xFFFE;
    if (ok) {
      out.append(text, i, n);
      i += n;
    } else {
      out += '?';
      ++i;
    }
  }
  return out;
}

Pen::Pen(cairo_t* cr) : cr_(cr) {
  cairo_font_options_t* options = cairo_font_options_create();
  cairo_font_options_set_hint_metrics(options, CAIRO_HINT_METRICS_OFF);
  cairo_font_options_set_antialias(options, CAIRO_ANTIALIAS_GRAY);
  cairo_set_font_options(cr_, options);
  cairo_font_options_destroy(options);
}

const Pen& Pen::use(double px, bool bold) const {
  cairo_select_font_face(cr_, kFace, CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr_, px);
  return *this;
}

cairo_text_extents_t Pen::extents(const std::string& text) const {
  cairo_text_extents_t e;
  cairo_text_extents(cr_, text.c_str(), &e);
  return e;
}

int Pen::line() const {
  const cairo_font_extents_t e = font();
  return static_cast<int>(std::ceil(e.ascent + e.descent));
}

void Pen::show(const std::string& text, double x, double baseline, const Rgb& colour,
               bool upwards) const {
  if (text.empty()) return;
  cairo_save(cr_);
  cairo_set_source_rgb(cr_, colour[0] / 255.0, colour[1] / 255.0, colour[2] / 255.0);
  cairo_translate(cr_, x, baseline);
  if (upwards) cairo_rotate(cr_, -M_PI / 2);
  cairo_move_to(cr_, 0, 0);
  cairo_show_text(cr_, text.c_str());
  cairo_restore(cr_);
}

cairo_font_extents_t Pen::font() const {
  cairo_font_extents_t e;
  cairo_font_extents(cr_, &e);
  return e;
}

Context measuring_context() {
  const Surface surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, 1, 1));
  return Context(cairo_create(surface.get()));
}

std::string fit(const Pen& pen, const std::string& text, double max_width) {
  if (pen.advance(text) <= max_width) return text;
  for (std::size_t n = text.size(); n-- > 0;) {
    if ((static_cast<unsigned char>(text[n]) & 0xC0) == 0x80) continue;  // inside a code point
    const std::string cut = text.substr(0, n) + "\u2026";
    if (pen.advance(cut) <= max_width) return cut;
  }
  return "";
}

std::vector<std::string> wrap(const Pen& pen, const std::string& text, double max_width) {
  if (pen.advance(text) <= max_width) return {text};
  for (std::size_t cut = text.rfind(' '); cut != std::string::npos && cut > 0;
       cut = text.rfind(' ', cut - 1)) {
    if (pen.advance(text.substr(0, cut)) <= max_width) {
      return {text.substr(0, cut), fit(pen, text.substr(cut + 1), max_width)};
    }
  }
  return {fit(pen, text, max_width)};
}

}  // namespace posetriage::experiments::io::plot_detail
