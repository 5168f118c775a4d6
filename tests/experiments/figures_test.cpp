// The report figures (experiments/io/figures.hpp): the confusion matrix's cells at the places and
// in the shades ConfusionLayout documents, its counts drawn, the curves at the rows and columns
// LineLayout documents, every bad-input error, and the atomic PNG, SVG and PDF writes. Cell shades
// are whole pixels and compared exactly; lines and text are anti-aliased and compared loosely.

#include "experiments/io/figures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/error.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::experiments {
namespace {

using testing::TempDir;
using Rgb = std::array<std::uint8_t, 3>;

Rgb pixel(const std::vector<std::uint8_t>& rgb, int width, int x, int y) {
  const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
  return {rgb[i], rgb[i + 1], rgb[i + 2]};
}

int distance(const Rgb& a, const Rgb& b) {
  int d = 0;
  for (int i = 0; i < 3; ++i) d = std::max(d, std::abs(int(a[i]) - int(b[i])));
  return d;
}

io::ConfusionFigure three_classes() {
  io::ConfusionFigure f;
  f.title = "attributor";
  f.classes = {"noise", "bad_init", "occlusion"};
  f.counts = {{8, 2, 0}, {1, 1, 2}, {0, 0, 0}};  // the last row is empty: every cell white
  return f;
}

TEST(ConfusionFigure, CellsAreShadedByTheirShareOfTheRow) {
  const io::ConfusionFigure f = three_classes();
  for (const auto& [w, h] : {std::pair{480, 420}, std::pair{300, 200}, std::pair{900, 900}}) {
    const io::ConfusionLayout layout = io::layout_confusion(f, w, h);
    ASSERT_GE(layout.cell, 16);
    EXPECT_GE(layout.cells.x0, 0);
    EXPECT_LE(layout.cells.x1, w);
    EXPECT_LE(layout.cells.y1, h);
    EXPECT_EQ(layout.cells.x1 - layout.cells.x0, 3 * layout.cell);
    const auto rgb = io::render_confusion(f, w, h);
    ASSERT_EQ(rgb.size(), static_cast<std::size_t>(w) * h * 3);
    const double shares[3][3] = {{0.8, 0.2, 0}, {0.25, 0.25, 0.5}, {0, 0, 0}};
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        // Two pixels in from the cell's corner: the shade, away from the count's text.
        const int x = layout.cells.x0 + c * layout.cell + 2,
                  y = layout.cells.y0 + r * layout.cell + 2;
        EXPECT_EQ(pixel(rgb, w, x, y), io::confusion_shade(shares[r][c]))
            << w << "x" << h << " cell " << r << "," << c;
        // The one-pixel border between cells stays white.
        EXPECT_EQ(pixel(rgb, w, x - 2, y), (Rgb{255, 255, 255}));
      }
    }
  }
  EXPECT_EQ(io::confusion_shade(0), (Rgb{255, 255, 255}));
  EXPECT_EQ(io::confusion_shade(1), io::series_colour(0));
  EXPECT_EQ(io::confusion_shade(7), io::series_colour(0));  // clamped
}

TEST(ConfusionFigure, EveryCellShowsItsCount) {
  const io::ConfusionFigure f = three_classes();
  const int w = 480, h = 420;
  const io::ConfusionLayout layout = io::layout_confusion(f, w, h);
  const auto rgb = io::render_confusion(f, w, h);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      // Ink that differs from the cell's shade near the cell's centre: the digits.
      const Rgb shade = pixel(rgb, w, layout.cells.x0 + c * layout.cell + 2,
                              layout.cells.y0 + r * layout.cell + 2);
      int ink = 0;
      const int cx = layout.cells.x0 + c * layout.cell + layout.cell / 2,
                cy = layout.cells.y0 + r * layout.cell + layout.cell / 2;
      for (int y = cy - layout.cell / 4; y <= cy + layout.cell / 4; ++y) {
        for (int x = cx - layout.cell / 4; x <= cx + layout.cell / 4; ++x)
          ink += distance(pixel(rgb, w, x, y), shade) > 60;
      }
      EXPECT_GT(ink, 10) << "cell " << r << "," << c;
    }
  }
  // The class names are drawn left of the rows: ink left of the cells, none far right of them.
  int left_ink = 0;
  for (int y = layout.cells.y0; y < layout.cells.y1; ++y) {
    for (int x = 0; x < layout.cells.x0 - 1; ++x)
      left_ink += distance(pixel(rgb, w, x, y), {255, 255, 255}) > 60;
  }
  EXPECT_GT(left_ink, 50);
}

TEST(ConfusionFigure, BadInputIsRefusedWithTheFieldNamed) {
  const auto refused = [](const io::ConfusionFigure& f, int w, int h, const std::string& field) {
    try {
      io::render_confusion(f, w, h);
      ADD_FAILURE() << "accepted, expected an error naming " << field;
    } catch (const core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  io::ConfusionFigure f = three_classes();
  f.counts.pop_back();
  refused(f, 480, 420, "counts");
  f = three_classes();
  f.counts[1].push_back(3);
  refused(f, 480, 420, "row 1");
  f = three_classes();
  f.classes.clear();
  f.counts.clear();
  refused(f, 480, 420, "classes");
  f = three_classes();
  refused(f, 100, 420, "image size");
  f.classes.assign(16, "c");
  f.counts.assign(16, std::vector<std::size_t>(16, 1));
  refused(f, 200, 200, "image size");  // too small a cell for 16 classes
  EXPECT_NO_THROW(io::render_confusion(f, 900, 900));
}

io::LineFigure rising() {
  io::LinePanel panel;
  panel.title = "loss";
  panel.y_label = "loss";
  panel.series = {"training"};
  panel.values = {{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}};
  panel.y_min = 0.0;
  panel.y_max = 9.0;
  return io::LineFigure{"epoch", {panel}};
}

TEST(LineFigure, PointsAreWhereTheLayoutSays) {
  for (const std::size_t panels : {1u, 2u, 3u}) {
    io::LineFigure f = rising();
    while (f.panels.size() < panels) f.panels.push_back(f.panels[0]);
    const int w = 900, h = 360;
    const io::LineLayout layout = io::layout_lines(f, w, h);
    ASSERT_EQ(layout.plots.size(), panels);
    const auto rgb = io::render_lines(f, w, h);
    for (std::size_t p = 0; p < panels; ++p) {
      const io::PixelRect& plot = layout.plots[p];
      if (p > 0) {
        EXPECT_GE(plot.x0, layout.plots[p - 1].x1) << "panels overlap";
      }
      EXPECT_DOUBLE_EQ(layout.y_min[p], 0.0);
      EXPECT_DOUBLE_EQ(layout.y_max[p], 9.0);
      for (int i = 1; i < 9; ++i) {
        // Point i of 10 at value i: within two pixels of the documented place, the series colour.
        const double x = plot.x0 + i / 9.0 * (plot.x1 - 1 - plot.x0);
        const double y = plot.y1 - 1 - i / 9.0 * (plot.y1 - 1 - plot.y0);
        int best = 255;
        for (int dy = -2; dy <= 2; ++dy) {
          for (int dx = -2; dx <= 2; ++dx) {
            best = std::min(best, distance(pixel(rgb, w, static_cast<int>(std::lround(x)) + dx,
                                                 static_cast<int>(std::lround(y)) + dy),
                                           io::series_colour(0)));
          }
        }
        EXPECT_LT(best, 40) << "panel " << p << " point " << i;
        // And nothing of it at the same column near the bottom of the plot.
        EXPECT_GT(distance(pixel(rgb, w, static_cast<int>(std::lround(x)), plot.y1 - 3),
                           io::series_colour(0)),
                  100);
      }
    }
  }
}

TEST(LineFigure, RangesComeFromTheDataUnlessSet) {
  io::LineFigure f = rising();
  f.panels[0].y_min.reset();
  f.panels[0].y_max.reset();
  f.panels[0].values = {{2, NAN, 5, 3}};
  io::LineLayout layout = io::layout_lines(f, 800, 320);
  EXPECT_DOUBLE_EQ(layout.y_min[0], 2.0);
  EXPECT_DOUBLE_EQ(layout.y_max[0], 5.0);
  f.panels[0].values = {{4, 4, 4}};  // a flat line still gets a range around it
  layout = io::layout_lines(f, 800, 320);
  EXPECT_LT(layout.y_min[0], 4.0);
  EXPECT_GT(layout.y_max[0], 4.0);
  f.panels[0].values = {{4}};  // one point: drawn as a dot
  EXPECT_NO_THROW(io::render_lines(f, 800, 320));
}

TEST(LineFigure, BadInputIsRefusedWithTheFieldNamed) {
  const auto refused = [](const io::LineFigure& f, const std::string& field) {
    try {
      io::render_lines(f, 800, 320);
      ADD_FAILURE() << "accepted, expected an error naming " << field;
    } catch (const core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  io::LineFigure f = rising();
  f.panels.clear();
  refused(f, "panels");
  f = rising();
  f.panels.push_back(f.panels[0]);
  f.panels[1].values[0].pop_back();
  refused(f, "panels[1].values[0]");
  f = rising();
  f.panels[0].series.push_back("validation");
  refused(f, "panels[0].values");
  f = rising();
  f.panels[0].values[0][3] = INFINITY;
  refused(f, "infinite");
  f = rising();
  f.panels[0].y_min = 9.0;
  refused(f, "y_min");
  f = rising();
  f.panels[0].values = {{}};
  refused(f, "at least 1");
  f = rising();
  f.panels[0].grid = {NAN};
  refused(f, "grid");
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(Figures, WriteEachFormatAtomically) {
  TempDir dir;
  for (const auto& [ext, magic] : {std::pair{".png", std::string("\x89PNG\r\n\x1a\n")},
                                   {".svg", std::string("<?xml")},
                                   {".PDF", std::string("%PDF-")}}) {
    const std::string c = dir.file(std::string("confusion") + ext);
    const std::string l = dir.file(std::string("curves") + ext);
    io::write_confusion(c, three_classes());
    io::write_lines(l, rising());
    EXPECT_EQ(file_bytes(c).substr(0, magic.size()), magic) << c;
    EXPECT_EQ(file_bytes(l).substr(0, magic.size()), magic) << l;
  }
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 6);  // no .partial
  EXPECT_THROW(io::write_confusion(dir.file("x.jpg"), three_classes()), core::InputError);
  EXPECT_THROW(io::write_lines(dir.file("missing/dir/x.png"), rising()), core::InputError);
  io::ConfusionFigure bad = three_classes();
  bad.counts.clear();
  try {
    io::write_confusion(dir.file("bad.png"), bad);
    ADD_FAILURE() << "a bad figure was written";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.png"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir.file("bad.png")));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 6);
}

}  // namespace
}  // namespace posetriage::experiments
