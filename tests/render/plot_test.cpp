// SPDX-License-Identifier: MIT
// The plotting layer: files of the asked size, data drawn where its coordinates say, colours from
// the palette, bad input and unwritable paths refused without leaving a file.
#include "render/plot.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "render/png_io.h"

namespace discsim::plot {
namespace {

namespace fs = std::filesystem;
using render::Image;

// The palette's first colours (tab10): 0 blue, 1 orange, 2 green, 3 red.
struct Rgb {
  int r, g, b;
};
constexpr Rgb kBlue{0x1f, 0x77, 0xb4}, kOrange{0xff, 0x7f, 0x0e}, kGreen{0x2c, 0xa0, 0x2c},
    kRed{0xd6, 0x27, 0x28};

class PlotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("discsim-plot-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  /// Number of entries in the test's directory (a failed or finished write leaves no temporary).
  int filesInDir() const {
    int n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_)) ++n;
    return n;
  }
  fs::path dir_;
};

/// Pixels within `tol` (sum of |channel differences|) of `c`: their count and mean position.
struct Match {
  int count = 0;
  double meanX = 0, meanY = 0;
  int minX = 1 << 30, maxX = -1, minY = 1 << 30, maxY = -1;
};
Match match(const Image& img, Rgb c, int tol = 30, int y0 = 0, int y1 = -1) {
  Match m;
  if (y1 < 0) y1 = img.height;
  for (int y = y0; y < y1; ++y)
    for (int x = 0; x < img.width; ++x) {
      const auto* p = img.at(x, y);
      if (std::abs(p[0] - c.r) + std::abs(p[1] - c.g) + std::abs(p[2] - c.b) > tol) continue;
      ++m.count, m.meanX += x, m.meanY += y;
      m.minX = std::min(m.minX, x), m.maxX = std::max(m.maxX, x);
      m.minY = std::min(m.minY, y), m.maxY = std::max(m.maxY, y);
    }
  if (m.count) m.meanX /= m.count, m.meanY /= m.count;
  return m;
}

Series horizontal(double y, int color) {
  Series s;
  s.x = {0.2, 0.5, 0.8};
  s.y = {y, y, y};
  s.color = color;
  return s;
}

TEST_F(PlotTest, FigureIsOfTheAskedSizeAndPlacesDataLinearly) {
  Figure fig;
  fig.title = "three levels";
  fig.xlabel = "x (m)";
  fig.ylabel = "y (m/s)";
  fig.xrange = {{0.0, 1.0}};
  fig.yrange = {{0.0, 1.0}};
  fig.series = {horizontal(0.25, 3), horizontal(0.5, 2), horizontal(0.75, 0)};
  fig.width = 640;
  fig.height = 480;
  const fs::path out = dir_ / "levels.png";
  savePng(fig, out);
  ASSERT_TRUE(fs::exists(out));
  EXPECT_EQ(filesInDir(), 1);
  const Image img = render::readPng(out);
  EXPECT_EQ(img.width, 640);
  EXPECT_EQ(img.height, 480);
  const Match red = match(img, kRed), green = match(img, kGreen), blue = match(img, kBlue);
  ASSERT_GT(red.count, 50);
  ASSERT_GT(green.count, 50);
  ASSERT_GT(blue.count, 50);
  // Higher values higher in the image, evenly spaced: y = 0.5 halfway between 0.25 and 0.75.
  EXPECT_GT(red.meanY, green.meanY + 50);
  EXPECT_GT(green.meanY, blue.meanY + 50);
  EXPECT_NEAR(green.meanY, 0.5 * (red.meanY + blue.meanY), 1.0);
  // x from 0.2 to 0.8 of the axis: the line's middle is the midpoint of its ends, and it spans
  // 60 % of the axis, which is most of the page's width.
  EXPECT_NEAR(red.meanX, 0.5 * (red.minX + red.maxX), 1.0);
  EXPECT_GT(red.maxX - red.minX, 0.3 * img.width);
  EXPECT_LT(red.maxX - red.minX, 0.6 * img.width);
}

TEST_F(PlotTest, ReferenceLinesAndDefaultRanges) {
  Figure fig;
  fig.title = "profile";
  Series s;
  s.x = {0.0, 1.0, 2.0, 3.0};
  s.y = {1.0, -1.0, 0.5, 2.0};
  s.points = true;
  s.label = "speed";
  fig.series = {s};
  fig.vlines = {{1.5, "interface"}};
  fig.hlines = {{0.0, ""}};
  const fs::path out = dir_ / "ref.png";
  savePng(fig, out);
  const Image img = render::readPng(out);
  EXPECT_EQ(img.width, 1000);
  EXPECT_EQ(img.height, 700);
  // The first automatic colour is palette 0; the reference lines are dark grey (90, 90, 90).
  EXPECT_GT(match(img, kBlue).count, 100);
  const Match ref = match(img, {90, 90, 90}, 20);
  EXPECT_GT(ref.count, 200);
  EXPECT_EQ(filesInDir(), 1);
}

TEST_F(PlotTest, BarLengthsAreProportionalToValues) {
  BarChart chart;
  chart.title = "Pareto";
  chart.xlabel = "|t|";
  chart.names = {"RS", "AI x RS", "FD"};
  chart.values = {4.0, 2.0, 1.0};
  chart.reference = RefLine{2.5, "t crit"};
  chart.width = 800;
  chart.height = 600;
  const fs::path out = dir_ / "bars.png";
  savePng(chart, out);
  const Image img = render::readPng(out);
  ASSERT_EQ(img.width, 800);
  // The bars are filled in palette 0; drawn top to bottom in the given order. Measure each bar's
  // length on the row through its middle: find the bars' rows first.
  std::vector<int> lengths;
  bool inBar = false;
  for (int y = 0; y < img.height; ++y) {
    const Match row = match(img, kBlue, 30, y, y + 1);
    if (row.count > 20 && !inBar) {
      inBar = true;
      // Length from the row a few pixels into the bar (away from its anti-aliased edge).
      lengths.push_back(match(img, kBlue, 30, y + 5, y + 6).count);
    } else if (row.count <= 20) {
      inBar = false;
    }
  }
  ASSERT_EQ(lengths.size(), 3u);
  // The reference line crosses bar 0 (its 1 px of grey), the outline adds 1-2 px: within 3 %.
  EXPECT_NEAR(static_cast<double>(lengths[0]) / lengths[1], 2.0, 0.06);
  EXPECT_NEAR(static_cast<double>(lengths[1]) / lengths[2], 2.0, 0.06);
}

TEST_F(PlotTest, ContourShadesRunFromLowToHighColour) {
  ContourPlot plot;
  plot.title = "z = x + y";
  plot.xlabel = "x";
  plot.ylabel = "y";
  plot.zlabel = "z";
  const int n = 21;
  for (int i = 0; i < n; ++i) plot.x.push_back(-1.0 + 2.0 * i / (n - 1));
  plot.y = plot.x;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) plot.z.push_back(plot.x[i] + plot.y[j]);
  Series design;
  design.x = {0.0};
  design.y = {0.0};
  design.lines = false;
  design.points = true;
  design.color = 3;
  plot.overlays = {design};
  const fs::path out = dir_ / "contour.png";
  savePng(plot, out);
  const Image img = render::readPng(out);
  ASSERT_EQ(img.width, 1000);
  ASSERT_EQ(img.height, 800);
  // The plot box is the viewport 0.12..0.78 (x) by 0.12..0.90 (y) of the page. Near its
  // lower-left corner z is lowest: viridis' dark violet; near the upper right its yellow.
  const auto* low = img.at(static_cast<int>(0.14 * 1000), static_cast<int>((1 - 0.14) * 800));
  const auto* high = img.at(static_cast<int>(0.76 * 1000), static_cast<int>((1 - 0.88) * 800));
  EXPECT_LT(low[0], 100);
  EXPECT_LT(low[1], 60);
  EXPECT_GT(low[2], 60);
  EXPECT_GT(high[0], 180);
  EXPECT_GT(high[1], 180);
  EXPECT_LT(high[2], 120);
  EXPECT_GT(match(img, kRed).count, 10);  // the design point
}

TEST_F(PlotTest, CategoryMapMarksEachCategoryInItsColour) {
  CategoryMap map;
  map.title = "regimes";
  map.xlabel = "speed (rpm)";
  map.ylabel = "inclination (°)";
  map.x = {10, 20, 30, 40};
  map.y = {40, 40, 50, 50};
  map.category = {0, 0, 1, 2};
  map.categoryNames = {"rolling", "cascading", "cataracting"};
  map.pointLabels = {"a", "b", "c", "d"};
  const fs::path out = dir_ / "map.png";
  savePng(map, out);
  const Image img = render::readPng(out);
  const Match c0 = match(img, kBlue), c1 = match(img, kOrange), c2 = match(img, kGreen);
  EXPECT_GT(c0.count, 40);
  EXPECT_GT(c1.count, 20);
  EXPECT_GT(c2.count, 20);
  map.category = {0, 0, 1, 3};
  EXPECT_THROW(savePng(map, dir_ / "bad.png"), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir_ / "bad.png"));
}

TEST_F(PlotTest, BadInputAndUnwritablePathsThrowAndLeaveNoFile) {
  Figure fig;
  fig.series = {horizontal(1.0, 0)};
  fig.series[0].y.pop_back();
  EXPECT_THROW(savePng(fig, dir_ / "a.png"), std::invalid_argument);
  fig.series = {horizontal(1.0, 0)};
  fig.width = 10;
  EXPECT_THROW(savePng(fig, dir_ / "a.png"), std::invalid_argument);
  fig.width = 300;
  fig.series.clear();
  EXPECT_THROW(savePng(fig, dir_ / "a.png"), std::invalid_argument);  // nothing to draw
  fig.series = {horizontal(1.0, 0)};
  const fs::path missing = dir_ / "no-such-dir" / "a.png";
  try {
    savePng(fig, missing);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
  ContourPlot plot;
  plot.x = {0, 1};
  plot.y = {0, 1};
  plot.z = {0, 1, 2};
  EXPECT_THROW(savePng(plot, dir_ / "c.png"), std::invalid_argument);
  BarChart chart;
  chart.names = {"a"};
  EXPECT_THROW(savePng(chart, dir_ / "b.png"), std::invalid_argument);
  EXPECT_EQ(filesInDir(), 0);
}

}  // namespace
}  // namespace discsim::plot
