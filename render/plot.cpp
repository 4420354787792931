// SPDX-License-Identifier: MIT
// The plotting layer on PLplot's pngcairo device. Everything PLplot is in this file.
//
// PLplot is a C library with process-wide state (the current stream, its colour maps) and it
// calls exit() on errors it cannot recover from; so every figure runs under one mutex on a stream
// of its own, and everything that could make PLplot fail is checked before it is called: the
// input (sizes, finiteness), the device (pngcairo must be compiled in: plinit would otherwise
// ask on stdin for a device) and the output file (opened once by us, so that a directory that
// does not exist gives an exception naming the file instead of PLplot's exit).
#include "render/plot.h"

#include <plplot.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <tuple>

namespace discsim::plot {
namespace {

namespace fs = std::filesystem;

// cmap0: 0 background, 1 ink (axes, text), 2 reference lines, 3 grid, then the 10-colour series
// palette (matplotlib's "tab10", well distinguishable and familiar from DEM post-processing).
constexpr int kBackground = 0, kInk = 1, kReference = 2, kGrid = 3, kPaletteStart = 4;
constexpr int kPaletteSize = 10;
constexpr unsigned kPalette[kPaletteSize] = {0x1f77b4, 0xff7f0e, 0x2ca02c, 0xd62728, 0x9467bd,
                                             0x8c564b, 0xe377c2, 0x7f7f7f, 0xbcbd22, 0x17becf};
// Marker glyphs (DejaVu Sans has them all), one per category / point series in turn.
const char* const kMarkers[kPaletteSize] = {"●", "■", "▲", "◆", "▼", "○", "□", "△", "◇", "▽"};

std::mutex& plplotMutex() {
  static std::mutex m;
  return m;
}

int paletteIndex(int color) {
  return kPaletteStart + (color % kPaletteSize + kPaletteSize) % kPaletteSize;
}

void requireSize(int width, int height) {
  if (width < 64 || height < 64 || width > 16384 || height > 16384)
    throw std::invalid_argument("plot: image size " + std::to_string(width) + "x" +
                                std::to_string(height) + " out of range (64..16384 px)");
}

void requireSeries(const std::vector<Series>& series, const char* what) {
  for (const Series& s : series)
    if (s.x.size() != s.y.size())
      throw std::invalid_argument(std::string("plot: ") + what + " '" + s.label + "' has " +
                                  std::to_string(s.x.size()) + " x but " +
                                  std::to_string(s.y.size()) + " y values");
}

/// [min, max] of the finite values seen so far.
struct Extent {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  void add(const std::vector<double>& vs) {
    for (double v : vs) add(v);
  }
  bool empty() const { return !(lo <= hi); }
  /// The extent widened by 5 % each side (a span of zero becomes ±10 % of the value, or ±1).
  std::pair<double, double> padded() const {
    if (empty()) return {0.0, 1.0};
    double span = hi - lo;
    if (span <= 1e-12 * std::max(1.0, std::abs(hi))) {
      const double half = std::abs(hi) > 0 ? 0.1 * std::abs(hi) : 1.0;
      return {lo - half, hi + half};
    }
    return {lo - 0.05 * span, hi + 0.05 * span};
  }
};

std::pair<double, double> rangeOr(const std::optional<std::pair<double, double>>& given,
                                  const Extent& data, const char* axis) {
  if (!given) return data.padded();
  if (!std::isfinite(given->first) || !std::isfinite(given->second) ||
      !(given->first < given->second))
    throw std::invalid_argument(std::string("plot: ") + axis +
                                "range must be finite with min < max");
  return *given;
}

/// One PLplot stream drawing into `file` (RAII: plend1 in the destructor writes the PNG).
class Stream {
 public:
  Stream(const fs::path& file, int width, int height, int panels) {
    PLINT stream = 0;
    plmkstrm(&stream);
    plsdev("pngcairo");
    plsfnam(file.c_str());
    plspage(0.0, 0.0, width, height, 0, 0);
    plscmap0n(kPaletteStart + kPaletteSize);
    plscol0(kBackground, 255, 255, 255);
    plscol0(kInk, 0, 0, 0);
    plscol0(kReference, 90, 90, 90);
    plscol0(kGrid, 225, 225, 225);
    for (int i = 0; i < kPaletteSize; ++i)
      plscol0(kPaletteStart + i, kPalette[i] >> 16, (kPalette[i] >> 8) & 0xff, kPalette[i] & 0xff);
    // cmap1 (shades): viridis through five of its control points.
    const PLFLT pos[5] = {0.0, 0.25, 0.5, 0.75, 1.0};
    const PLFLT r[5] = {0.267, 0.231, 0.128, 0.369, 0.993};
    const PLFLT g[5] = {0.005, 0.322, 0.567, 0.789, 0.906};
    const PLFLT b[5] = {0.329, 0.546, 0.551, 0.383, 0.144};
    plscmap1n(256);
    plscmap1l(1, 5, pos, r, g, b, nullptr);
    plssub(1, panels);
    plinit();
    if (panels == 1) pladv(0);
    plschr(0.0, 1.1);
  }
  ~Stream() { plend1(); }
  Stream(const Stream&) = delete;
  Stream& operator=(const Stream&) = delete;
};

bool haveDevice(const char* name) {
  static const bool have = [&] {
    int n = 200;
    std::vector<const char*> menu(n), devices(n);
    const char** m = menu.data();
    const char** d = devices.data();
    plgDevs(&m, &d, &n);
    for (int i = 0; i < n; ++i)
      if (std::strcmp(d[i], name) == 0) return true;
    return false;
  }();
  return have;
}

/// Runs `draw` on a stream writing a temporary file beside `path`, then renames it over `path`.
template <class Draw>
void writePng(const fs::path& path, int width, int height, Draw&& draw, int panels = 1) {
  static std::atomic<unsigned> counter{0};
  const fs::path tmp = path.string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                       std::to_string(counter++) + ".png";
  std::lock_guard<std::mutex> lock(plplotMutex());
  if (!haveDevice("pngcairo"))
    throw std::runtime_error("cannot write " + path.string() +
                             ": PLplot has no pngcairo device (Debian: plplot-driver-cairo)");
  if (std::FILE* probe = std::fopen(tmp.c_str(), "wb"))
    std::fclose(probe);
  else
    throw std::runtime_error("cannot write " + path.string() + ": " + std::strerror(errno));
  {
    Stream stream(tmp, width, height, panels);
    draw();
  }
  std::error_code ec;
  const auto size = fs::file_size(tmp, ec);
  if (!ec && size > 8) fs::rename(tmp, path, ec);
  if (ec || size <= 8) {
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot write " + path.string() + ": PLplot wrote no image");
  }
}

/// Draws `x, y` as polylines broken at non-finite points.
void drawLine(const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<PLFLT> px, py;
  auto flush = [&] {
    if (px.size() >= 2) plline(static_cast<PLINT>(px.size()), px.data(), py.data());
    px.clear(), py.clear();
  };
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (std::isfinite(x[i]) && std::isfinite(y[i]))
      px.push_back(x[i]), py.push_back(y[i]);
    else
      flush();
  }
  flush();
}

void drawMarkers(const std::vector<double>& x, const std::vector<double>& y, const char* glyph) {
  for (std::size_t i = 0; i < x.size(); ++i)
    if (std::isfinite(x[i]) && std::isfinite(y[i])) {
      const PLFLT px = x[i], py = y[i];
      plstring(1, &px, &py, glyph);
    }
}

/// A legend entry: a line and/or a marker in a colour, with text.
struct LegendEntry {
  std::string text;
  int color;
  bool line, marker;
  const char* glyph;
};

/// The corner of the plot box (PL_POSITION_*) whose quarter-sized region holds the fewest data
/// points, lines sampled along their segments, so that the legend hides as little as it can.
PLINT emptiestCorner(const std::vector<const Series*>& series, const std::pair<double, double>& xr,
                     const std::pair<double, double>& yr) {
  const PLINT corners[4] = {PL_POSITION_TOP | PL_POSITION_RIGHT, PL_POSITION_TOP | PL_POSITION_LEFT,
                            PL_POSITION_BOTTOM | PL_POSITION_RIGHT,
                            PL_POSITION_BOTTOM | PL_POSITION_LEFT};
  int count[4] = {0, 0, 0, 0};
  auto tally = [&](double x, double y) {
    const double u = (x - xr.first) / (xr.second - xr.first);
    const double v = (y - yr.first) / (yr.second - yr.first);
    if (!(u >= 0 && u <= 1 && v >= 0 && v <= 1)) return;
    const bool right = u > 0.55, left = u<0.45, top = v> 0.65, bottom = v < 0.35;
    if (top && right) ++count[0];
    if (top && left) ++count[1];
    if (bottom && right) ++count[2];
    if (bottom && left) ++count[3];
  };
  for (const Series* s : series)
    for (std::size_t i = 0; i < s->x.size(); ++i) {
      tally(s->x[i], s->y[i]);
      if (s->lines && i + 1 < s->x.size())
        for (int k = 1; k < 8; ++k)
          tally(s->x[i] + (s->x[i + 1] - s->x[i]) * k / 8.0,
                s->y[i] + (s->y[i + 1] - s->y[i]) * k / 8.0);
    }
  return corners[std::min_element(count, count + 4) - count];
}

void drawLegend(const std::vector<LegendEntry>& entries,
                PLINT corner = PL_POSITION_TOP | PL_POSITION_RIGHT) {
  if (entries.empty()) return;
  const auto n = static_cast<PLINT>(entries.size());
  std::vector<PLINT> opts(n), colors(n), styles(n, 1), numbers(n, 1);
  std::vector<PLFLT> widths(n, 2.0), scales(n, 1.0);
  std::vector<const char*> texts(n), glyphs(n);
  for (PLINT i = 0; i < n; ++i) {
    const LegendEntry& e = entries[i];
    opts[i] = (e.line ? PL_LEGEND_LINE : 0) | (e.marker ? PL_LEGEND_SYMBOL : 0);
    colors[i] = e.color;
    texts[i] = e.text.c_str();
    glyphs[i] = e.glyph;
  }
  std::vector<PLINT> textColors(n, kInk);
  PLFLT w = 0, h = 0;
  plschr(0.0, 0.9);
  pllegend(&w, &h, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX, PL_POSITION_INSIDE | corner, 0.02,
           0.02, 0.08, kBackground, kInk, 1, 0, 0, n, opts.data(), 1.0, 1.0, 2.0, 0.0,
           textColors.data(), texts.data(), nullptr, nullptr, nullptr, nullptr, colors.data(),
           styles.data(), widths.data(), colors.data(), scales.data(), numbers.data(),
           glyphs.data());
  plschr(0.0, 1.1);
}

/// Draws the series (colour -1 = next in order), returns their legend entries.
std::vector<LegendEntry> drawSeries(const std::vector<Series>& series, int& nextColor) {
  std::vector<LegendEntry> legend;
  for (const Series& s : series) {
    const int c = s.color >= 0 ? s.color : nextColor++;
    const int col = paletteIndex(c);
    const char* glyph = kMarkers[c % kPaletteSize];
    plcol0(col);
    plwidth(2.0);
    if (s.lines) drawLine(s.x, s.y);
    if (s.points) drawMarkers(s.x, s.y, glyph);
    plwidth(1.0);
    if (!s.label.empty()) legend.push_back({s.label, col, s.lines, s.points, glyph});
  }
  return legend;
}

void drawFrame(const std::pair<double, double>& xr, const std::pair<double, double>& yr,
               const char* yopts) {
  plwind(xr.first, xr.second, yr.first, yr.second);
  plcol0(kGrid);
  plbox("g", 0, 0, "g", 0, 0);
  plcol0(kInk);
  plbox("bcnst", 0, 0, yopts, 0, 0);
}

void drawVLine(const RefLine& line, const std::pair<double, double>& xr,
               const std::pair<double, double>& yr) {
  if (!std::isfinite(line.value)) return;
  plcol0(kReference);
  pllsty(2);
  pljoin(line.value, yr.first, line.value, yr.second);
  pllsty(1);
  if (!line.label.empty()) {
    plschr(0.0, 0.85);
    // Upright text reading upwards, ending just below the top, left of the line.
    plptex(line.value - 0.008 * (xr.second - xr.first), yr.second - 0.02 * (yr.second - yr.first),
           0.0, 1.0, 1.0, line.label.c_str());
    plschr(0.0, 1.1);
  }
}

void drawHLine(const RefLine& line, const std::pair<double, double>& xr,
               const std::pair<double, double>& yr) {
  if (!std::isfinite(line.value)) return;
  plcol0(kReference);
  pllsty(2);
  pljoin(xr.first, line.value, xr.second, line.value);
  pllsty(1);
  if (!line.label.empty()) {
    plschr(0.0, 0.85);
    plptex(xr.second - 0.01 * (xr.second - xr.first), line.value + 0.02 * (yr.second - yr.first),
           1.0, 0.0, 1.0, line.label.c_str());
    plschr(0.0, 1.1);
  }
}

}  // namespace

namespace {

/// The checked ranges of a figure (throws std::invalid_argument for bad input).
std::pair<std::pair<double, double>, std::pair<double, double>> figureRanges(const Figure& fig) {
  requireSeries(fig.series, "series");
  Extent ex, ey;
  for (const Series& s : fig.series) ex.add(s.x), ey.add(s.y);
  for (const RefLine& l : fig.vlines) ex.add(l.value);
  for (const RefLine& l : fig.hlines) ey.add(l.value);
  if ((ex.empty() && !fig.xrange) || (ey.empty() && !fig.yrange))
    throw std::invalid_argument("plot: figure '" + fig.title + "' has no finite data");
  return {rangeOr(fig.xrange, ex, "x"), rangeOr(fig.yrange, ey, "y")};
}

/// Draws a figure in the current (sub)page.
void drawFigure(const Figure& fig, const std::pair<double, double>& xr,
                const std::pair<double, double>& yr) {
  plvsta();
  drawFrame(xr, yr, "bcnstv");
  plcol0(kInk);
  pllab(fig.xlabel.c_str(), fig.ylabel.c_str(), fig.title.c_str());
  for (const RefLine& l : fig.vlines) drawVLine(l, xr, yr);
  for (const RefLine& l : fig.hlines) drawHLine(l, xr, yr);
  int next = 0;
  const auto legend = drawSeries(fig.series, next);
  std::vector<const Series*> all;
  for (const Series& s : fig.series) all.push_back(&s);
  drawLegend(legend, emptiestCorner(all, xr, yr));
}

}  // namespace

void savePng(const Figure& fig, const fs::path& path) {
  requireSize(fig.width, fig.height);
  const auto [xr, yr] = figureRanges(fig);
  writePng(path, fig.width, fig.height, [&] { drawFigure(fig, xr, yr); });
}

void savePng(const std::vector<Figure>& panels, const fs::path& path, int width, int height) {
  requireSize(width, height);
  if (panels.empty()) throw std::invalid_argument("plot: no panels");
  std::vector<std::pair<std::pair<double, double>, std::pair<double, double>>> ranges;
  for (const Figure& f : panels) ranges.push_back(figureRanges(f));
  writePng(
      path, width, height,
      [&] {
        for (std::size_t k = 0; k < panels.size(); ++k) {
          pladv(static_cast<PLINT>(k + 1));
          drawFigure(panels[k], ranges[k].first, ranges[k].second);
        }
      },
      static_cast<int>(panels.size()));
}

void savePng(const BarChart& chart, const fs::path& path) {
  requireSize(chart.width, chart.height);
  if (chart.names.size() != chart.values.size() || chart.names.empty())
    throw std::invalid_argument("plot: bar chart '" + chart.title + "' needs as many values (" +
                                std::to_string(chart.values.size()) + ") as names (" +
                                std::to_string(chart.names.size()) + "), at least one");
  Extent ex;
  ex.add(0.0);
  ex.add(chart.values);
  if (chart.reference) ex.add(chart.reference->value);
  const auto xr = ex.padded();
  const double n = static_cast<double>(chart.names.size());
  const std::pair<double, double> yr{-0.6, n - 0.4};
  std::size_t longest = 0;
  for (const std::string& s : chart.names) longest = std::max(longest, s.size());
  writePng(path, chart.width, chart.height, [&] {
    // Left margin from the longest name: about 0.8 character heights per character.
    PLFLT defaultHeight = 0, height = 0, x0 = 0, x1 = 0, y0 = 0, y1 = 0;
    plgchr(&defaultHeight, &height);
    plgspa(&x0, &x1, &y0, &y1);
    const double left =
        std::clamp((static_cast<double>(longest) * 0.8 + 2.0) * height / (x1 - x0), 0.08, 0.5);
    plvpor(left, 0.95, 0.12, 0.9);
    drawFrame(xr, yr, "bc");
    plcol0(kInk);
    pllab(chart.xlabel.c_str(), "", chart.title.c_str());
    for (std::size_t i = 0; i < chart.names.size(); ++i) {
      const double yc = n - 1.0 - static_cast<double>(i);
      if (std::isfinite(chart.values[i])) {
        const PLFLT bx[4] = {0.0, chart.values[i], chart.values[i], 0.0};
        const PLFLT by[4] = {yc - 0.35, yc - 0.35, yc + 0.35, yc + 0.35};
        plcol0(paletteIndex(0));
        plfill(4, bx, by);
        plcol0(kInk);
        const PLFLT ox[5] = {bx[0], bx[1], bx[2], bx[3], bx[0]};
        const PLFLT oy[5] = {by[0], by[1], by[2], by[3], by[0]};
        plline(5, ox, oy);
      }
      plmtex("lv", 0.8, (yc - yr.first) / (yr.second - yr.first), 1.0, chart.names[i].c_str());
    }
    if (chart.reference) {  // the line across the bars, its label above the box
      drawVLine({chart.reference->value, ""}, xr, yr);
      plschr(0.0, 0.85);
      plmtex("t", 0.4, (chart.reference->value - xr.first) / (xr.second - xr.first), 0.5,
             chart.reference->label.c_str());
      plschr(0.0, 1.1);
    }
  });
}

void savePng(const ContourPlot& plot, const fs::path& path) {
  requireSize(plot.width, plot.height);
  requireSeries(plot.overlays, "overlay");
  const std::size_t nx = plot.x.size(), ny = plot.y.size();
  if (nx < 2 || ny < 2 || plot.z.size() != nx * ny)
    throw std::invalid_argument("plot: contour plot '" + plot.title +
                                "' needs nx, ny >= 2 and nx*ny z values (nx " + std::to_string(nx) +
                                ", ny " + std::to_string(ny) + ", z " +
                                std::to_string(plot.z.size()) + ")");
  auto increasing = [](const std::vector<double>& v) {
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i]) || (i > 0 && !(v[i] > v[i - 1]))) return false;
    return true;
  };
  if (!increasing(plot.x) || !increasing(plot.y))
    throw std::invalid_argument("plot: contour plot '" + plot.title +
                                "' grid axes must be finite and strictly increasing");
  if (plot.levels < 2 || plot.levels > 100)
    throw std::invalid_argument("plot: contour levels must be in 2..100");
  Extent ez;
  ez.add(plot.z);
  if (ez.empty())
    throw std::invalid_argument("plot: contour plot '" + plot.title + "' has no finite z");
  double zlo = ez.lo, zhi = ez.hi;
  if (zhi - zlo <= 1e-12 * std::max(1.0, std::abs(zhi))) std::tie(zlo, zhi) = ez.padded();
  // levels + 1 shade edges; undefined cells get a value below every edge (never shaded).
  std::vector<PLFLT> edges(plot.levels + 1);
  for (int k = 0; k <= plot.levels; ++k) edges[k] = zlo + (zhi - zlo) * k / plot.levels;
  const double undefined = zlo - 10.0 * (zhi - zlo);
  std::vector<PLFLT> columns(nx * ny);  // column-major: a[i][j] = z(x[i], y[j])
  std::vector<const PLFLT*> rows(nx);
  for (std::size_t i = 0; i < nx; ++i) {
    for (std::size_t j = 0; j < ny; ++j) {
      const double v = plot.z[j * nx + i];
      columns[i * ny + j] = std::isfinite(v) ? v : undefined;
    }
    rows[i] = &columns[i * ny];
  }
  std::vector<PLFLT> xg(plot.x.begin(), plot.x.end()), yg(plot.y.begin(), plot.y.end());
  PLcGrid grid{xg.data(), yg.data(), nullptr, static_cast<PLINT>(nx), static_cast<PLINT>(ny), 0};
  const std::pair<double, double> xr{plot.x.front(), plot.x.back()},
      yr{plot.y.front(), plot.y.back()};
  writePng(path, plot.width, plot.height, [&] {
    plvpor(0.12, 0.78, 0.12, 0.9);
    plwind(xr.first, xr.second, yr.first, yr.second);
    plshades(rows.data(), static_cast<PLINT>(nx), static_cast<PLINT>(ny), nullptr, xr.first,
             xr.second, yr.first, yr.second, edges.data(), static_cast<PLINT>(edges.size()), 0.0, 0,
             0.0, plfill, 1, pltr1, &grid);
    plcol0(kInk);
    pl_setcontlabelformat(4, 3);
    pl_setcontlabelparam(0.006, 0.45, 0.25, 1);
    plcont(rows.data(), static_cast<PLINT>(nx), static_cast<PLINT>(ny), 1, static_cast<PLINT>(nx),
           1, static_cast<PLINT>(ny), edges.data() + 1, plot.levels - 1, pltr1, &grid);
    pl_setcontlabelparam(0.006, 0.45, 0.25, 0);
    plbox("bcnst", 0, 0, "bcnstv", 0, 0);
    pllab(plot.xlabel.c_str(), plot.ylabel.c_str(), plot.title.c_str());
    int next = 0;
    const auto legend = drawSeries(plot.overlays, next);
    // Colour bar right of the plot, labelled with zlabel.
    PLFLT w = 0, h = 0;
    const PLINT labelOpts[1] = {PL_COLORBAR_LABEL_RIGHT};
    const char* labels[1] = {plot.zlabel.c_str()};
    const char* axisOpts[1] = {"bcvtm"};
    const PLFLT ticks[1] = {0.0};
    const PLINT subTicks[1] = {0};
    const PLINT nValues[1] = {static_cast<PLINT>(edges.size())};
    const PLFLT* values[1] = {edges.data()};
    plcol0(kInk);
    plschr(0.0, 0.9);
    plcolorbar(&w, &h, PL_COLORBAR_SHADE | PL_COLORBAR_SHADE_LABEL,
               PL_POSITION_RIGHT | PL_POSITION_OUTSIDE | PL_POSITION_VIEWPORT, 0.03, 0.0, 0.04, 0.9,
               kBackground, kInk, 1, 0.0, 0.0, 0, 0.0, 1, labelOpts, labels, 1, axisOpts, ticks,
               subTicks, nValues, values);
    plschr(0.0, 1.1);
    std::vector<const Series*> all;
    for (const Series& s : plot.overlays) all.push_back(&s);
    drawLegend(legend, emptiestCorner(all, xr, yr));
  });
}

void savePng(const CategoryMap& map, const fs::path& path) {
  requireSize(map.width, map.height);
  requireSeries(map.overlays, "overlay");
  const std::size_t n = map.x.size();
  if (map.y.size() != n || map.category.size() != n ||
      (!map.pointLabels.empty() && map.pointLabels.size() != n))
    throw std::invalid_argument("plot: category map '" + map.title +
                                "' needs as many y, category (and point labels, if any) as x");
  for (int c : map.category)
    if (c < 0 || c >= static_cast<int>(map.categoryNames.size()))
      throw std::invalid_argument("plot: category map '" + map.title + "' has category " +
                                  std::to_string(c) + ", valid 0.." +
                                  std::to_string(static_cast<int>(map.categoryNames.size()) - 1));
  Extent ex, ey;
  ex.add(map.x), ey.add(map.y);
  for (const Series& s : map.overlays) ex.add(s.x), ey.add(s.y);
  if (ex.empty() || ey.empty())
    throw std::invalid_argument("plot: category map '" + map.title + "' has no finite data");
  auto xr = ex.padded(), yr = ey.padded();
  if (!map.pointLabels.empty()) yr.first -= 0.05 * (yr.second - yr.first);  // room for labels
  writePng(path, map.width, map.height, [&] {
    plvsta();
    drawFrame(xr, yr, "bcnstv");
    plcol0(kInk);
    pllab(map.xlabel.c_str(), map.ylabel.c_str(), map.title.c_str());
    int next = static_cast<int>(map.categoryNames.size());
    auto legend = drawSeries(map.overlays, next);
    std::vector<LegendEntry> categories;
    for (std::size_t c = 0; c < map.categoryNames.size(); ++c) {
      std::vector<double> cx, cy;
      for (std::size_t i = 0; i < n; ++i)
        if (map.category[i] == static_cast<int>(c)) cx.push_back(map.x[i]), cy.push_back(map.y[i]);
      const int col = paletteIndex(static_cast<int>(c));
      const char* glyph = kMarkers[c % kPaletteSize];
      plcol0(col);
      plschr(0.0, 1.4);
      drawMarkers(cx, cy, glyph);
      plschr(0.0, 1.1);
      categories.push_back({map.categoryNames[c], col, false, true, glyph});
    }
    if (!map.pointLabels.empty()) {
      plcol0(kInk);
      plschr(0.0, 0.7);
      for (std::size_t i = 0; i < n; ++i)
        if (std::isfinite(map.x[i]) && std::isfinite(map.y[i]) && !map.pointLabels[i].empty())
          plptex(map.x[i], map.y[i] - 0.035 * (yr.second - yr.first), 1.0, 0.0, 0.5,
                 map.pointLabels[i].c_str());
      plschr(0.0, 1.1);
    }
    categories.insert(categories.end(), legend.begin(), legend.end());
    Series points;
    points.x = map.x, points.y = map.y, points.lines = false;
    std::vector<const Series*> all{&points};
    for (const Series& s : map.overlays) all.push_back(&s);
    drawLegend(categories, emptiestCorner(all, xr, yr));
  });
}

}  // namespace discsim::plot
