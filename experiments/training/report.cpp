#include "experiments/training/report.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "experiments/io/png_writer.hpp"

namespace posetriage::experiments {

namespace {

// An RGB canvas with the few drawing operations the report needs.
struct Canvas {
  Canvas(int w, int h) : width(w), height(h), rgb(static_cast<std::size_t>(w) * h * 3, 255) {}
  void set(int x, int y, std::array<std::uint8_t, 3> c) {
    if (x < 0 || y < 0 || x >= width || y >= height) return;
    std::copy(c.begin(), c.end(), rgb.begin() + (static_cast<std::ptrdiff_t>(y) * width + x) * 3);
  }
  void fill(int x0, int y0, int x1, int y1, std::array<std::uint8_t, 3> c) {
    for (int y = y0; y < y1; ++y) {
      for (int x = x0; x < x1; ++x) set(x, y, c);
    }
  }
  void line(double x0, double y0, double x1, double y1, std::array<std::uint8_t, 3> c) {
    const int steps = static_cast<int>(std::max(std::abs(x1 - x0), std::abs(y1 - y0))) + 1;
    for (int s = 0; s <= steps; ++s) {
      const double t = static_cast<double>(s) / steps;
      const int x = static_cast<int>(std::lround(x0 + t * (x1 - x0))),
                y = static_cast<int>(std::lround(y0 + t * (y1 - y0)));
      set(x, y, c);
      set(x, y + 1, c);
    }
  }
  // Digits in a 3 x 5 pixel font, each pixel drawn as a `scale` square.
  void text(int x, int y, const std::string& s, int scale, std::array<std::uint8_t, 3> c) {
    static const char* const kGlyphs[10] = {"111101101101111", "010110010010111", "111001111100111",
                                            "111001111001111", "101101111001001", "111100111001111",
                                            "111100111101111", "111001001001001", "111101111101111",
                                            "111101111001111"};
    for (const char ch : s) {
      if (ch >= '0' && ch <= '9') {
        const char* g = kGlyphs[ch - '0'];
        for (int r = 0; r < 5; ++r) {
          for (int col = 0; col < 3; ++col) {
            if (g[r * 3 + col] == '1')
              fill(x + col * scale, y + r * scale, x + (col + 1) * scale, y + (r + 1) * scale, c);
          }
        }
      }
      x += 4 * scale;
    }
  }
  int width, height;
  std::vector<std::uint8_t> rgb;
};

}  // namespace

ClassificationMetrics classification_metrics(const std::vector<std::int64_t>& truth,
                                             const std::vector<std::int64_t>& predicted,
                                             const std::vector<std::string>& classes) {
  ClassificationMetrics m;
  m.classes = classes;
  const std::size_t k = classes.size();
  m.n = truth.size();
  m.confusion.assign(k, std::vector<std::size_t>(k, 0));
  std::size_t right = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    ++m.confusion[static_cast<std::size_t>(truth[i])][static_cast<std::size_t>(predicted[i])];
    right += truth[i] == predicted[i];
  }
  m.accuracy = m.n ? static_cast<double>(right) / static_cast<double>(m.n) : 0.0;
  for (std::size_t c = 0; c < k; ++c) {
    std::size_t row = 0, column = 0;
    for (std::size_t j = 0; j < k; ++j) {
      row += m.confusion[c][j];
      column += m.confusion[j][c];
    }
    m.support.push_back(row);
    m.recall.push_back(row ? static_cast<double>(m.confusion[c][c]) / static_cast<double>(row)
                           : 0.0);
    m.precision.push_back(
        column ? static_cast<double>(m.confusion[c][c]) / static_cast<double>(column) : 0.0);
  }
  return m;
}

void write_confusion_png(const std::string& path, const ClassificationMetrics& m) {
  const int k = static_cast<int>(m.classes.size()), cell = 90, margin = 10;
  Canvas canvas(2 * margin + k * cell, 2 * margin + k * cell);
  for (int r = 0; r < k; ++r) {
    std::size_t row = 0;
    for (int c = 0; c < k; ++c)
      row += m.confusion[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
    for (int c = 0; c < k; ++c) {
      const std::size_t count =
          m.confusion[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
      const double share = row ? static_cast<double>(count) / static_cast<double>(row) : 0.0;
      const auto shade = static_cast<std::uint8_t>(255 - std::lround(200 * share));
      const int x = margin + c * cell, y = margin + r * cell;
      canvas.fill(x + 1, y + 1, x + cell - 1, y + cell - 1, {shade, shade, 255});
      const std::string digits = std::to_string(count);
      const int scale = 4, w = static_cast<int>(digits.size()) * 4 * scale - scale;
      canvas.text(x + (cell - w) / 2, y + (cell - 5 * scale) / 2, digits, scale,
                  share > 0.5 ? std::array<std::uint8_t, 3>{255, 255, 255}
                              : std::array<std::uint8_t, 3>{0, 0, 0});
    }
  }
  write_png_rgb(path, canvas.width, canvas.height, canvas.rgb);
}

void write_curves_png(const std::string& path,
                      const std::vector<core::learning::EpochReport>& history) {
  const int panel = 360, height = 260, margin = 20;
  Canvas canvas(2 * panel + 3 * margin, height + 2 * margin);
  double max_loss = 1e-9;
  for (const auto& e : history) max_loss = std::max(max_loss, e.loss);
  const std::size_t n = history.size();
  const auto x_of = [&](std::size_t i, int left) {
    return left + (n > 1 ? static_cast<double>(i) * panel / (n - 1) : 0.0);
  };
  for (const int left : {margin, 2 * margin + panel}) {
    canvas.line(left, margin, left, margin + height, {0, 0, 0});
    canvas.line(left, margin + height, left + panel, margin + height, {0, 0, 0});
  }
  // Accuracy grid lines at 50 %, 90 % and 100 %.
  for (const double a : {0.5, 0.9, 1.0}) {
    const double y = margin + height * (1.0 - a);
    canvas.line(2 * margin + panel, y, 2 * margin + 2 * panel, y, {200, 200, 200});
  }
  for (std::size_t i = 1; i < n; ++i) {
    const auto& p = history[i - 1];
    const auto& q = history[i];
    canvas.line(x_of(i - 1, margin), margin + height * (1.0 - p.loss / max_loss), x_of(i, margin),
                margin + height * (1.0 - q.loss / max_loss), {0, 0, 0});
    const int left = 2 * margin + panel;
    canvas.line(x_of(i - 1, left), margin + height * (1.0 - p.train_accuracy), x_of(i, left),
                margin + height * (1.0 - q.train_accuracy), {40, 80, 220});
    canvas.line(x_of(i - 1, left), margin + height * (1.0 - p.val_accuracy), x_of(i, left),
                margin + height * (1.0 - q.val_accuracy), {220, 40, 40});
  }
  write_png_rgb(path, canvas.width, canvas.height, canvas.rgb);
}

std::string metrics_markdown(const ClassificationMetrics& m) {
  std::ostringstream os;
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.2f", 100.0 * m.accuracy);
  os << "accuracy " << buffer << " % of " << m.n << "\n\n| truth \\ predicted |";
  for (const auto& c : m.classes) os << " " << c << " |";
  os << " recall | precision | n |\n| --- |";
  for (std::size_t c = 0; c < m.classes.size(); ++c) os << " --- |";
  os << " --- | --- | --- |\n";
  for (std::size_t r = 0; r < m.classes.size(); ++r) {
    os << "| " << m.classes[r] << " |";
    for (std::size_t c = 0; c < m.classes.size(); ++c) os << " " << m.confusion[r][c] << " |";
    std::snprintf(buffer, sizeof(buffer), " %.2f %% | %.2f %% |", 100.0 * m.recall[r],
                  100.0 * m.precision[r]);
    os << buffer << " " << m.support[r] << " |\n";
  }
  return os.str();
}

nlohmann::json folder_names(const std::vector<std::string>& dirs) {
  nlohmann::json names = nlohmann::json::array();
  for (const auto& d : dirs) {
    std::filesystem::path p = std::filesystem::path(d).lexically_normal();
    if (p.filename().empty()) p = p.parent_path();  // "DIR/"
    names.push_back(p.filename().string());
  }
  return names;
}

}  // namespace posetriage::experiments
