// SPDX-License-Identifier: MIT
// The shared plotting layer: line/point figures, horizontal bar charts, contour plots and
// category maps written as PNG files by PLplot's pngcairo device (Debian libplplot-dev +
// plplot-driver-cairo). Used by `discsim plot` and `discsim run` (velocity profile, time series),
// the regime map and the designs of experiments (Pareto charts, response surfaces).
//
// This is the only file that sees PLplot (render/plot.cpp), in its own library `discsim_plot`,
// so that a plot does not pull in OSMesa. PLplot keeps global state: every savePng holds one
// process-wide mutex and draws its figure on a stream of its own (plmkstrm ... plend1), so the
// functions may be called from several threads (they then run one at a time).
//
// Text is PLplot text: UTF-8 is drawn as is (°, μ, ²), and '#' starts a PLplot escape sequence
// ("#u"/"#d" super/subscript, "##" a literal '#').
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace discsim::plot {

/// One curve or set of points in figure coordinates.
struct Series {
  std::vector<double> x, y;
  std::string label;    ///< legend entry, "" = no legend entry
  bool lines = true;    ///< join the points
  bool points = false;  ///< a marker at each point
  int color = -1;       ///< palette index (0..9), -1 = next in order
};

/// A vertical (Figure::vlines, BarChart::reference) or horizontal (Figure::hlines) dashed
/// reference line at `value`, labelled with `label` ("" = no label).
struct RefLine {
  double value;
  std::string label;
};

/// An x-y figure: series, reference lines, optional fixed ranges.
struct Figure {
  std::string title, xlabel, ylabel;                        ///< with units, e.g. "time (s)"
  std::optional<std::pair<double, double>> xrange, yrange;  ///< default: data range + margin
  std::vector<Series> series;
  std::vector<RefLine> vlines, hlines;
  int width = 1000, height = 700;  ///< (unit: pixels)
};
void savePng(const Figure& fig, const std::filesystem::path& path);

/// Figures stacked top to bottom in one image of width x height pixels, each with its own axes
/// (e.g. time series of different quantities over one time axis). The figures' own width and
/// height are not used.
void savePng(const std::vector<Figure>& panels, const std::filesystem::path& path, int width = 1000,
             int height = 1200);

/// Horizontal bars (a Pareto chart), drawn top to bottom in the given order.
struct BarChart {
  std::string title, xlabel;
  std::vector<std::string> names;
  std::vector<double> values;        ///< one per name; bars run from 0 to the value
  std::optional<RefLine> reference;  ///< e.g. the t critical value (a vertical dashed line)
  int width = 1000, height = 700;    ///< (unit: pixels)
};
void savePng(const BarChart& chart, const std::filesystem::path& path);

/// A response surface: filled shades with labelled contour lines and a colour bar.
struct ContourPlot {
  std::string title, xlabel, ylabel, zlabel;
  std::vector<double> x, y;        ///< grid axes (nx, ny), each strictly increasing
  std::vector<double> z;           ///< z[j * nx + i] at (x[i], y[j]); NaN = undefined (not shaded)
  int levels = 12;                 ///< filled shades + labelled lines
  std::vector<Series> overlays;    ///< e.g. design points
  int width = 1000, height = 800;  ///< (unit: pixels)
};
void savePng(const ContourPlot& plot, const std::filesystem::path& path);

/// A regime map: one marker per point, its colour and symbol from its category.
struct CategoryMap {
  std::string title, xlabel, ylabel;
  std::vector<double> x, y;
  std::vector<int> category;               ///< one per point, an index into categoryNames
  std::vector<std::string> categoryNames;  ///< legend
  std::vector<std::string> pointLabels;    ///< optional text under each marker (empty or one each)
  std::vector<Series> overlays;            ///< e.g. Froude-number lines
  int width = 1000, height = 800;          ///< (unit: pixels)
};
void savePng(const CategoryMap& map, const std::filesystem::path& path);

// All savePng write `path` atomically (a temporary file beside it, renamed when complete) and
// throw std::invalid_argument for inconsistent input (sizes that disagree, a size below 64 px,
// no data) and std::runtime_error naming the path when the file cannot be written; `path` is
// then left as it was.

}  // namespace discsim::plot
