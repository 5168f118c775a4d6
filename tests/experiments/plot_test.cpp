// Bar charts: the image's size, bars at the rows and columns BarChartLayout documents, the log
// axis, the text (any UTF-8), missing values, every bad-input error and the atomic PNG, SVG and
// PDF writes. Bars and lines are whole pixels and compared exactly; text is anti-aliased and
// compared loosely (darkness thresholds, a colour distance).

#include "experiments/io/plot.hpp"

#include <gtest/gtest.h>
#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <set>

#include "core/error.hpp"
#include "tests/support/test_support.hpp"

namespace posetriage::experiments {
namespace {

using testing::TempDir;
using Rgb = std::array<std::uint8_t, 3>;

// Reads pixels back out of a render.
struct Image {
  int width, height;
  std::vector<std::uint8_t> rgb;

  Rgb at(int x, int y) const {
    const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
  bool dark(int x, int y) const {
    const Rgb c = at(x, y);
    return c[0] < 100 && c[1] < 100 && c[2] < 100;
  }
  // Within `tolerance` of `colour` in every channel (anti-aliased text is blended with white).
  bool near(int x, int y, const Rgb& colour, int tolerance) const {
    const Rgb c = at(x, y);
    for (int i = 0; i < 3; ++i) {
      if (std::abs(c[i] - colour[i]) > tolerance) return false;
    }
    return true;
  }
  // Anything drawn over the white background, however faint.
  bool inked(int x, int y) const { return !near(x, y, {255, 255, 255}, 8); }
  // How many pixels of the rectangle [x0, x1) x [y0, y1) are inked.
  int ink(int x0, int y0, int x1, int y1) const {
    int n = 0;
    for (int y = std::max(y0, 0); y < std::min(y1, height); ++y) {
      for (int x = std::max(x0, 0); x < std::min(x1, width); ++x) n += inked(x, y);
    }
    return n;
  }
  // The first row from `y0` down whose pixel in column x is `colour`, or -1.
  int first_row(int x, int y0, const Rgb& colour) const {
    for (int y = y0; y < height; ++y) {
      if (at(x, y) == colour) return y;
    }
    return -1;
  }
  // How many pixels of column x in rows [y0, y1) are `colour`.
  int count(int x, int y0, int y1, const Rgb& colour) const {
    int n = 0;
    for (int y = y0; y < y1; ++y) n += at(x, y) == colour;
    return n;
  }
};

Image render(const io::BarChart& chart, int width = 640, int height = 400) {
  return {width, height, io::render_bar_chart(chart, width, height)};
}

// Two methods over three error cases on a fixed 0-100 axis.
io::BarChart success_chart() {
  io::BarChart chart;
  chart.title = "Grasp success";
  chart.y_label = "success (%)";
  chart.groups = {"clean", "noise", "occlusion"};
  chart.series = {"ICP", "learned"};
  chart.values = {{90, 60, 30}, {80, 70, 50}};
  chart.y_min = 0;
  chart.y_max = 100;
  return chart;
}

// The centre column of bar (s, g) and the row of value v, from the formulas on BarChartLayout.
int centre_column(const io::BarChartLayout& layout, const io::BarChart& chart, int s, int g) {
  const io::PixelRect& p = layout.plot;
  const double group_width = static_cast<double>(p.x1 - p.x0) / chart.groups.size();
  return p.x0 + static_cast<int>(
                    std::lround((g + 0.1 + 0.8 * (s + 0.5) / chart.series.size()) * group_width));
}
int value_row(const io::BarChartLayout& layout, double f) {
  const io::PixelRect& p = layout.plot;
  return p.y1 - 1 - static_cast<int>(std::lround(f * (p.y1 - 1 - p.y0)));
}

TEST(BarChart, ImageHasTheRequestedSize) {
  for (const auto& [w, h] : {std::pair{200, 150}, std::pair{640, 400}, std::pair{961, 541}}) {
    const std::vector<std::uint8_t> rgb = io::render_bar_chart(success_chart(), w, h);
    EXPECT_EQ(rgb.size(), static_cast<std::size_t>(w) * h * 3) << w << " x " << h;
  }
}

class BarTop : public ::testing::TestWithParam<double> {};

TEST_P(BarTop, IsAtTheValuesRowInItsSeriesColour) {
  const double v = GetParam();
  io::BarChart chart = success_chart();
  chart.values[1][2] = v;
  const io::BarChartLayout layout = io::layout_bar_chart(chart, 640, 400);
  ASSERT_EQ(layout.y_min, 0);
  ASSERT_EQ(layout.y_max, 100);
  const Image image = render(chart);
  const int x = centre_column(layout, chart, 1, 2);
  const int top = image.first_row(x, layout.plot.y0, io::series_colour(1));
  EXPECT_NEAR(top, value_row(layout, v / 100), 1) << "value " << v;
  // The bar reaches down to the axis, and the other series' colour is not in its column.
  EXPECT_EQ(image.at(x, layout.plot.y1 - 1), io::series_colour(1));
  EXPECT_EQ(image.count(x, layout.plot.y0, layout.plot.y1, io::series_colour(0)), 0);
  // Its edges at (g + 0.1 + 0.8 * s / series) group widths and the next series' start.
  const io::PixelRect& p = layout.plot;
  const double group_width = (p.x1 - p.x0) / 3.0;
  const int left = p.x0 + static_cast<int>(std::lround((2 + 0.1 + 0.4) * group_width));
  const int right = p.x0 + static_cast<int>(std::lround((2 + 0.1 + 0.8) * group_width));
  const int bottom = p.y1 - 1;
  EXPECT_EQ(image.at(left + 1, bottom), io::series_colour(1));
  EXPECT_NE(image.at(left - 2, bottom), io::series_colour(1));
  EXPECT_EQ(image.at(right - 2, bottom), io::series_colour(1));
  EXPECT_NE(image.at(right + 1, bottom), io::series_colour(1));
  // The first series' bar in the same group is in its own colour.
  EXPECT_NEAR(
      image.first_row(centre_column(layout, chart, 0, 2), layout.plot.y0, io::series_colour(0)),
      value_row(layout, 0.3), 1);
}

INSTANTIATE_TEST_SUITE_P(Values, BarTop,
                         ::testing::Values(1.0, 12.5, 37.0, 50.0, 77.7, 99.0, 100.0));

TEST(BarChart, ATallerValueGivesATallerBar) {
  io::BarChart chart = success_chart();
  int previous = 0;
  for (double v = 2; v <= 100; v += 7) {
    chart.values[0][1] = v;
    const io::BarChartLayout layout = io::layout_bar_chart(chart, 640, 400);
    const int x = centre_column(layout, chart, 0, 1);
    const int height = render(chart).count(x, layout.plot.y0, layout.plot.y1, io::series_colour(0));
    EXPECT_GT(height, previous) << "value " << v;
    previous = height;
  }
}

TEST(BarChart, AutoRangeCoversTheDataWithRoundEnds) {
  io::BarChart chart = success_chart();
  chart.y_min.reset();
  chart.y_max.reset();
  chart.values = {{3, 47, 12}, {8, 9, 10}};
  chart.whiskers = {{5, 63, 14}, {9, 9.5, 11}};
  const io::BarChartLayout layout = io::layout_bar_chart(chart, 640, 400);
  EXPECT_EQ(layout.y_min, 0);
  EXPECT_EQ(layout.y_max, 80);  // the 63 whisker, rounded up to the next step of 20
}

TEST(BarChart, LogAxisPutsDecadesAtEqualSpacing) {
  io::BarChart chart;
  chart.groups = {"a", "b", "c"};
  chart.series = {"m"};
  chart.values = {{1, 10, 100}};
  chart.log_y = true;
  chart.y_min = 0.1;
  chart.y_max = 1000;
  const io::BarChartLayout layout = io::layout_bar_chart(chart, 640, 400);
  const Image image = render(chart);
  int tops[3];
  for (int g = 0; g < 3; ++g) {
    tops[g] =
        image.first_row(centre_column(layout, chart, 0, g), layout.plot.y0, io::series_colour(0));
    // log10 of 1, 10, 100 lies 1, 2, 3 quarters up the 0.1-1000 axis.
    EXPECT_NEAR(tops[g], value_row(layout, (g + 1) / 4.0), 1) << "group " << g;
  }
  EXPECT_GT(tops[0] - tops[1], 20);
  EXPECT_NEAR(tops[0] - tops[1], tops[1] - tops[2], 1);
}

TEST(BarChart, LogAxisAutoRangeIsWholeDecades) {
  io::BarChart chart;
  chart.groups = {"icp", "net"};
  chart.series = {"mean"};
  chart.values = {{0.03, 450}};
  chart.log_y = true;
  const io::BarChartLayout layout = io::layout_bar_chart(chart, 640, 400);
  EXPECT_DOUBLE_EQ(layout.y_min, 0.01);
  EXPECT_DOUBLE_EQ(layout.y_max, 1000);
}

TEST(BarChart, WhiskerAndValueLabelAreDrawnAboveTheBar) {
  io::BarChart chart = success_chart();
  chart.whiskers = {{95, NAN, NAN}, {NAN, NAN, NAN}};
  const io::BarChartLayout layout = io::layout_bar_chart(chart, 640, 400);
  const int x = centre_column(layout, chart, 0, 0);
  const int bar_top = value_row(layout, 0.9), whisker_top = value_row(layout, 0.95);
  Image image = render(chart);
  for (int y = whisker_top + 1; y < bar_top; ++y) {
    EXPECT_TRUE(image.dark(x - 1, y) || image.dark(x, y) || image.dark(x + 1, y)) << "row " << y;
  }
  // The label "90.0" sits above the whisker's end; without labels nothing dark is there.
  const auto dark_above = [&](const Image& im) {
    int n = 0;
    for (int y = layout.plot.y0 - layout.text_scale * 10; y < whisker_top - 1; ++y) {
      for (int dx = -8; dx <= 8; ++dx) n += im.near(x + dx, y, {50, 50, 50}, 120);  // not grid
    }
    return n;
  };
  EXPECT_GT(dark_above(image), 5);
  chart.label_values = false;
  EXPECT_EQ(dark_above(render(chart)), 0);
}

TEST(BarChart, TitleTextIsDarkInsideItsBoxOnly) {
  const io::BarChart chart = success_chart();
  const io::BarChartLayout layout = io::layout_bar_chart(chart, 640, 400);
  const Image image = render(chart);
  const io::PixelRect& t = layout.title;
  ASSERT_GT(t.x1 - t.x0, 0);
  int inside = 0, beside = 0;
  for (int y = t.y0; y < t.y1; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const bool in = x >= t.x0 && x < t.x1;
      if (in)
        inside += image.dark(x, y);
      else
        beside += image.inked(x, y);
    }
  }
  EXPECT_GT(inside, 50);
  EXPECT_EQ(beside, 0);
}

TEST(BarChart, EveryPrintableCharacterDrawsInk) {
  // A one-character title per printable character: each inks its box, and (in any real font)
  // they do not all look alike.
  std::set<std::vector<bool>> looks;
  io::BarChart chart = success_chart();
  for (char c = '!'; c <= '~'; ++c) {
    chart.title = std::string(1, c);
    const io::BarChartLayout layout = io::layout_bar_chart(chart, 200, 150);
    const Image image = render(chart, 200, 150);
    const io::PixelRect& t = layout.title;
    EXPECT_GT(image.ink(t.x0, t.y0, t.x1, t.y1), 0) << "'" << c << "'";
    std::vector<bool> bits;
    for (int y = t.y0; y < t.y1; ++y) {
      for (int x = t.x0; x < t.x1; ++x) bits.push_back(image.dark(x, y));
    }
    looks.insert(bits);
  }
  EXPECT_GT(looks.size(), 80u);
  // A space draws nothing.
  chart.title = " ";
  const io::BarChartLayout layout = io::layout_bar_chart(chart, 200, 150);
  EXPECT_EQ(render(chart, 200, 150).ink(0, layout.title.y0, 200, layout.title.y1), 0);
}

TEST(BarChart, TextChangesThePixelsOnlyWhereItIsDrawn) {
  io::BarChart a = success_chart(), b = success_chart();
  b.title = "Grasp successes";
  EXPECT_FALSE(render(a).rgb == render(b).rgb);
  // Another y label: only the columns left of the tick labels change.
  b = success_chart();
  b.y_label = "rate (%)";
  const io::BarChartLayout layout = io::layout_bar_chart(a, 640, 400);
  const Image ia = render(a), ib = render(b);
  int changed_left = 0, changed_right = 0;
  for (int y = 0; y < ia.height; ++y) {
    for (int x = 0; x < ia.width; ++x) {
      (x < layout.plot.x0 - 20 ? changed_left : changed_right) += ia.at(x, y) != ib.at(x, y);
    }
  }
  EXPECT_GT(changed_left, 10);
  EXPECT_EQ(changed_right, 0);
}

TEST(BarChart, LabelsAndLegendAreDrawnWhereTheyBelong) {
  io::BarChart chart = success_chart();
  const io::BarChartLayout layout = io::layout_bar_chart(chart, 640, 400);
  const io::PixelRect& p = layout.plot;
  const Image image = render(chart);
  // The y label, reading upwards, left of the tick labels and beside the plot.
  EXPECT_GT(image.ink(0, p.y0, 16 * layout.text_scale, p.y1), 20);  // margin + one line
  // Each group's label under its group, and the legend at the bottom with both series' colours.
  for (int g = 0; g < 3; ++g) {
    const int centre = p.x0 + (2 * g + 1) * (p.x1 - p.x0) / 6;
    EXPECT_GT(image.ink(centre - 30, p.y1 + 2, centre + 30, p.y1 + 20), 10) << "group " << g;
  }
  int swatches[2] = {0, 0};
  for (int y = p.y1 + 20; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      for (int s = 0; s < 2; ++s) swatches[s] += image.at(x, y) == io::series_colour(s);
    }
  }
  EXPECT_GE(swatches[0], 25);
  EXPECT_GE(swatches[1], 25);
  // Without a y label or title, the plot takes their room.
  chart.y_label.clear();
  chart.title.clear();
  const io::BarChartLayout bare = io::layout_bar_chart(chart, 640, 400);
  EXPECT_EQ(bare.title.x1 - bare.title.x0, 0);
  EXPECT_LT(bare.plot.x0, p.x0);
  EXPECT_LT(bare.plot.y0, p.y0);
}

TEST(BarChart, NonAsciiTextIsDrawn) {
  io::BarChart chart = success_chart();
  chart.title = "Erfolgsquote \u2013 Gr\u00f6\u00dfe \u00b5s \u03c3 \u65e5\u672c";
  chart.y_label = "\u0394t (\u00b5s)";
  chart.groups = {"\u00e9chec", "na\u00efve", "\u2714"};
  chart.series = {"\u03b1", "\u00df"};
  chart.value_format = "%.0f \u00b0";
  const io::BarChartLayout layout = io::layout_bar_chart(chart, 640, 400);
  const Image image = render(chart);
  const io::PixelRect& t = layout.title;
  EXPECT_GT(image.ink(t.x0, t.y0, t.x1, t.y1), 100);
  EXPECT_GT(image.count(centre_column(layout, chart, 1, 2), layout.plot.y0, layout.plot.y1,
                        io::series_colour(1)),
            0);
}

TEST(BarChart, InvalidUtf8AndControlCharactersDrawAsQuestionMarks) {
  // Broken sequences (a stray continuation byte, a cut sequence, an overlong form, a surrogate,
  // past U+10FFFF), noncharacters and control characters: the chart looks as with '?' in their
  // place, and the rest of it (drawn after the text) is still there.
  io::BarChart bad = success_chart(), good = success_chart();
  bad.title =
      "a\x80"
      "b\xc3"
      "c\xc0\xaf"
      "d\xed\xa0\x80"
      "e\xf4\x90\x80\x80"
      "f\ng\x7f";
  good.title = "a?b?c??d???e????f?g?";
  bad.groups[0] =
      "cl\x01"
      "ean\xff";
  good.groups[0] = "cl?ean?";
  bad.series[1] = "learned\xe2\x82";
  good.series[1] = "learned??";
  bad.y_label = "\xef\xbf\xbf \xef\xb7\x90 \xc2\x85";  // noncharacters, a C1 control
  good.y_label = "??? ??? ??";
  const Image image = render(bad);
  EXPECT_TRUE(image.rgb == render(good).rgb);
  const io::BarChartLayout layout = io::layout_bar_chart(bad, 640, 400);
  EXPECT_GT(image.count(centre_column(layout, bad, 1, 2), layout.plot.y0, layout.plot.y1,
                        io::series_colour(1)),
            0);
  // Valid multi-byte text is not touched.
  good.title = "\u00e4\u20ac\U0001F600";
  bad.title = good.title;
  EXPECT_TRUE(render(bad).rgb == render(good).rgb);
  good.title = "???";
  EXPECT_FALSE(render(bad).rgb == render(good).rgb);
}

TEST(BarChart, LongTextIsCutToTheImage) {
  io::BarChart chart = success_chart();
  chart.title = std::string(300, 'W');
  chart.y_label = std::string(300, 'y');
  chart.groups = {std::string(200, 'g'), "a b c d e f g h i j k l m n o p q r s t u v w x y z", ""};
  chart.series = {std::string(200, 's'), "\u00e9\u00e9\u00e9\u00e9\u00e9\u00e9\u00e9\u00e9"};
  for (const auto& [w, h] : {std::pair{200, 150}, std::pair{640, 400}}) {
    const io::BarChartLayout layout = io::layout_bar_chart(chart, w, h);
    EXPECT_GE(layout.title.x0, 0);
    EXPECT_LE(layout.title.x1, w);
    EXPECT_GT(layout.title.x1 - layout.title.x0, w / 2);
    const Image image = render(chart, w, h);
    EXPECT_GT(image.ink(layout.title.x0, layout.title.y0, layout.title.x1, layout.title.y1), 50);
  }
}

TEST(BarChart, MissingValuesDrawNoBarButAMark) {
  io::BarChart chart = success_chart();
  chart.values[0][1] = NAN;
  const io::BarChartLayout layout = io::layout_bar_chart(chart, 640, 400);
  const Image image = render(chart);
  const int x = centre_column(layout, chart, 0, 1);
  EXPECT_EQ(image.count(x, layout.plot.y0, layout.plot.y1, io::series_colour(0)), 0);
  // A grey "n/a" just above the axis, within the bar's columns.
  int grey = 0;
  for (int y = layout.plot.y1 - 40; y < layout.plot.y1; ++y) {
    for (int dx = -10; dx <= 10; ++dx) grey += image.near(x + dx, y, Rgb{150, 150, 150}, 40);
  }
  EXPECT_GT(grey, 3);
  EXPECT_GT(image.count(centre_column(layout, chart, 0, 0), layout.plot.y0, layout.plot.y1,
                        io::series_colour(0)),
            0);
}

TEST(BarChart, AllValuesMissingStillRenders) {
  for (const bool log_y : {false, true}) {
    io::BarChart chart = success_chart();
    chart.y_min.reset();
    chart.y_max.reset();
    chart.log_y = log_y;
    chart.values = {{NAN, NAN, NAN}, {NAN, NAN, NAN}};
    const io::BarChartLayout layout = io::layout_bar_chart(chart, 640, 400);
    EXPECT_LT(layout.y_min, layout.y_max);
    const Image image = render(chart);
    for (int s = 0; s < 2; ++s) {
      for (int g = 0; g < 3; ++g) {
        const int x = centre_column(layout, chart, s, g);
        EXPECT_EQ(image.count(x, layout.plot.y0, layout.plot.y1, io::series_colour(s)), 0);
      }
    }
  }
}

// One bad input: what to break, and the words the error must contain.
struct BadInput {
  std::string name;
  std::function<void(io::BarChart&, int& width, int& height)> damage;
  std::string message;
};

class BadChart : public ::testing::TestWithParam<BadInput> {};

TEST_P(BadChart, ThrowsAnInputErrorNamingTheFault) {
  io::BarChart chart = success_chart();
  int width = 640, height = 400;
  GetParam().damage(chart, width, height);
  for (const auto& call :
       std::vector<std::function<void()>>{[&] { io::render_bar_chart(chart, width, height); },
                                          [&] { io::layout_bar_chart(chart, width, height); }}) {
    try {
      call();
      ADD_FAILURE() << "no error for " << GetParam().name;
    } catch (const core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(GetParam().message), std::string::npos) << e.what();
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Inputs, BadChart,
                         ::testing::
                             Values(BadInput{"NoGroups",
                                             [](io::BarChart& c, int&, int&) {
                                               c.groups.clear(), c.values = {{}, {}};
                                             },
                                             "groups: is empty"},
                                    BadInput{"NoSeries",
                                             [](io::BarChart& c, int&, int&) {
                                               c.series.clear(), c.values.clear();
                                             },
                                             "series: is empty"},
                                    BadInput{"NineSeries",
                                             [](io::BarChart& c, int&, int&) {
                                               c.series.assign(9, "m");
                                               c.values.assign(9, {1, 2, 3});
                                             },
                                             "at most 8"},
                                    BadInput{
                                        "ValueRowsNotSeries",
                                        [](io::BarChart& c, int&, int&) { c.values.pop_back(); },
                                        "values: has 1 rows"},
                                    BadInput{
                                        "ValueRowNotGroups",
                                        [](io::BarChart& c, int&, int&) {
                                          c.values[1].push_back(4);
                                        },
                                        "values[1]: has 4 entries, expected one per group (3)"},
                                    BadInput{"WhiskerRowsNotSeries",
                                             [](io::BarChart& c, int&, int&) {
                                               c.whiskers = {{1, 2, 3}};
                                             },
                                             "whiskers: has 1 rows"},
                                    BadInput{"WhiskerRowNotGroups",
                                             [](io::BarChart& c, int&, int&) {
                                               c.whiskers = {{1, 2, 3}, {1, 2}};
                                             },
                                             "whiskers[1]: has 2 entries"},
                                    BadInput{"InfiniteValue",
                                             [](io::BarChart& c, int&, int&) {
                                               c.values[0][2] = INFINITY;
                                             },
                                             "values[0][2]: must be finite"},
                                    BadInput{"ZeroOnLogAxis",
                                             [](io::BarChart& c, int&, int&) {
                                               c.log_y = true, c.y_min = 1, c.y_max = 100;
                                               c.values[1][0] = 0;
                                             },
                                             "values[1][0]: must be > 0 on a log y axis"},
                                    BadInput{"NegativeOnLogAxis",
                                             [](io::BarChart& c, int&, int&) {
                                               c.log_y = true, c.y_min.reset(), c.y_max.reset();
                                               c.values[0][1] = -3;
                                             },
                                             "values[0][1]: must be > 0 on a log y axis"},
                                    BadInput{"NegativeWhiskerOnLogAxis",
                                             [](io::BarChart& c, int&, int&) {
                                               c.log_y = true, c.y_min.reset(), c.y_max.reset();
                                               c.whiskers = {{1, 2, 3}, {1, -2, 3}};
                                             },
                                             "whiskers[1][1]: must be > 0"},
                                    BadInput{"LogAxisFromZero",
                                             [](io::BarChart& c, int&, int&) { c.log_y = true; },
                                             "y_min: must be > 0 on a log y axis"},
                                    BadInput{"EmptyRange",
                                             [](io::BarChart& c, int&, int&) {
                                               c.y_min = 50, c.y_max = 50;
                                             },
                                             "y_max: must be > y_min (50)"},
                                    BadInput{"InvertedRange",
                                             [](io::BarChart& c, int&, int&) {
                                               c.y_min = 10, c.y_max = -10;
                                             },
                                             "y_max: must be > y_min"},
                                    BadInput{"NaNRangeEnd",
                                             [](io::BarChart& c, int&, int&) { c.y_max = NAN; },
                                             "y_max: must be finite"},
                                    BadInput{"TooNarrow",
                                             [](io::BarChart&, int& w, int&) { w = 199; },
                                             "at least 200 x 150 pixels, got 199 x 400"},
                                    BadInput{
                                        "TooLow",
                                        [](io::BarChart&, int& w, int& h) { w = 200, h = 149; },
                                        "got 200 x 149"},
                                    BadInput{
                                        "TooManyBarsForTheWidth",
                                        [](io::BarChart& c, int& w, int&) {
                                          w = 200;
                                          c.groups.assign(100, "g");
                                          c.values.assign(2, std::vector<double>(100, 1.0));
                                        },
                                        "too narrow for 100 groups of 2 bars"},
                                    BadInput{"TextTooLargeForTheHeight",
                                             [](io::BarChart& c, int&, int& h) {
                                               h = 150, c.text_scale = 4;
                                             },
                                             "leaves no room"},
                                    BadInput{
                                        "IntegerFormat",
                                        [](io::BarChart& c, int&, int&) { c.value_format = "%d"; },
                                        "value_format: '%d'"},
                                    BadInput{
                                        "StringFormat",
                                        [](io::BarChart& c, int&, int&) { c.value_format = "%s"; },
                                        "value_format"},
                                    BadInput{"TwoConversions",
                                             [](io::BarChart& c, int&,
                                                int&) { c.value_format = "%.1f/%.1f"; },
                                             "value_format"},
                                    BadInput{"NoConversion",
                                             [](io::BarChart& c, int&,
                                                int&) { c.value_format = "100%%"; },
                                             "value_format"},
                                    BadInput{"HugeWidth",
                                             [](io::BarChart& c, int&,
                                                int&) { c.value_format = "%999f"; },
                                             "value_format"},
                                    BadInput{"NegativeTextScale",
                                             [](io::BarChart& c, int&, int&) { c.text_scale = -1; },
                                             "text_scale"},
                                    BadInput{
                                        "HugeTextScale",
                                        [](io::BarChart& c, int&, int&) { c.text_scale = 1 << 30; },
                                        "text_scale: must be 0 (automatic) to 16"}),
                         [](const ::testing::TestParamInfo<BadInput>& info) {
                           return info.param.name;
                         });

TEST(BarChart, ErrorsNameTheChart) {
  io::BarChart chart = success_chart();
  chart.groups.clear();
  try {
    io::render_bar_chart(chart, 640, 400);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "bar chart 'Grasp success' groups: is empty; a chart needs at least one group");
  }
}

TEST(BarChart, GoodFormatsAreAccepted) {
  io::BarChart chart = success_chart();
  for (const std::string format : {"%.1f", "%g ms", "%5.2e", "%+.0f%%", "~%G"}) {
    chart.value_format = format;
    EXPECT_NO_THROW(io::render_bar_chart(chart, 640, 400)) << format;
  }
}

// Decodes an 8-bit RGB PNG with libpng.
std::vector<std::uint8_t> read_png_rgb(const std::string& path, int* width, int* height) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  EXPECT_TRUE(png_image_begin_read_from_file(&image, path.c_str())) << image.message;
  image.format = PNG_FORMAT_RGB;
  std::vector<std::uint8_t> rgb(PNG_IMAGE_SIZE(image));
  EXPECT_TRUE(png_image_finish_read(&image, nullptr, rgb.data(), 0, nullptr)) << image.message;
  *width = static_cast<int>(image.width);
  *height = static_cast<int>(image.height);
  return rgb;
}

TEST(WriteBarChart, RoundTripsThroughPng) {
  TempDir dir;
  io::BarChart chart = success_chart();
  chart.whiskers = {{95, 70, NAN}, {85, NAN, 60}};
  chart.values[1][1] = NAN;
  io::write_bar_chart(dir.file("chart.png"), chart, 700, 420);
  int width = 0, height = 0;
  const std::vector<std::uint8_t> read = read_png_rgb(dir.file("chart.png"), &width, &height);
  EXPECT_EQ(width, 700);
  EXPECT_EQ(height, 420);
  EXPECT_TRUE(read == io::render_bar_chart(chart, 700, 420));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 1);  // no leftovers
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Every file format: its extension (any case) and how its files begin.
struct Format {
  std::string extension;
  std::string magic;
};

class WriteFormat : public ::testing::TestWithParam<Format> {};

TEST_P(WriteFormat, WritesTheFormatTheExtensionNames) {
  TempDir dir;
  const std::string path = dir.file("chart" + GetParam().extension);
  io::BarChart chart = success_chart();
  chart.whiskers = {{95, 70, NAN}, {85, NAN, 60}};
  chart.values[1][1] = NAN;
  chart.title = "Grasp success \u2013 \u00b5";
  io::write_bar_chart(path, chart, 700, 420);
  const std::string bytes = file_bytes(path);
  EXPECT_EQ(bytes.substr(0, GetParam().magic.size()), GetParam().magic);
  EXPECT_GT(bytes.size(), 1000u);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 1);  // no leftovers
}

TEST_P(WriteFormat, AFailedWriteLeavesNoFile) {
  TempDir dir;
  const std::string name = "chart" + GetParam().extension;
  const std::string path = dir.file(name);
  io::write_bar_chart(path, success_chart());
  const std::string before = file_bytes(path);
  // A bad chart: the earlier file stays as it was.
  io::BarChart bad = success_chart();
  bad.values[0].pop_back();
  try {
    io::write_bar_chart(path, bad);
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.where(), path);
  }
  EXPECT_EQ(file_bytes(path), before);
  // A folder that does not exist, and a target that is a folder: no file, no partial file.
  const std::string missing = dir.file("no/such/" + name);
  try {
    io::write_bar_chart(missing, success_chart());
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.where(), missing);
    EXPECT_NE(std::string(e.what()).find("cannot write"), std::string::npos) << e.what();
  }
  const std::string taken = dir.file("taken" + GetParam().extension);
  std::filesystem::create_directory(taken);
  std::filesystem::create_directory(taken + "/inside");
  EXPECT_THROW(io::write_bar_chart(taken, success_chart()), core::InputError);
  EXPECT_TRUE(std::filesystem::is_directory(taken));
  std::set<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path()))
    names.insert(entry.path().filename());
  EXPECT_EQ(names, (std::set<std::string>{name, "taken" + GetParam().extension}));
}

INSTANTIATE_TEST_SUITE_P(Formats, WriteFormat,
                         ::testing::Values(Format{".png", "\x89PNG\r\n\x1a\n"},
                                           Format{".svg", "<?xml"}, Format{".pdf", "%PDF-"},
                                           Format{".SVG", "<?xml"}, Format{".Pdf", "%PDF-"}),
                         [](const ::testing::TestParamInfo<Format>& info) {
                           return info.param.extension.substr(1);
                         });

TEST(WriteBarChart, SvgIsAnImageOfTheRequestedSize) {
  TempDir dir;
  io::write_bar_chart(dir.file("chart.svg"), success_chart(), 640, 400);
  const std::string svg = file_bytes(dir.file("chart.svg"));
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("viewBox=\"0 0 640 400\""), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
}

TEST(WriteBarChart, PdfIsCompleteAndEmbedsItsFont) {
  TempDir dir;
  io::write_bar_chart(dir.file("chart.pdf"), success_chart());
  const std::string pdf = file_bytes(dir.file("chart.pdf"));
  EXPECT_NE(pdf.find("/BaseFont"), std::string::npos);  // text, not outlines
  EXPECT_NE(pdf.find("%%EOF", pdf.size() - 16), std::string::npos);
}

TEST(WriteBarChart, AnUnknownExtensionIsAnInputErrorNamingThePath) {
  TempDir dir;
  for (const std::string name : {"chart.jpg", "chart", "chart.png.tmp", "chart.svgz"}) {
    const std::string path = dir.file(name);
    try {
      io::write_bar_chart(path, success_chart());
      ADD_FAILURE() << "no error for " << name;
    } catch (const core::InputError& e) {
      EXPECT_EQ(e.where(), path);
      EXPECT_NE(std::string(e.what()).find(".png, .svg or .pdf"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 0);
}

}  // namespace
}  // namespace posetriage::experiments
