// SPDX-License-Identifier: MIT
#include "fit_plots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "atomic_file.h"
#include "render/plot.h"

namespace discsim::doe {

namespace fs = std::filesystem;

namespace {

std::string num(double v) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.8g", v);
  return buf;
}

std::string axisLabel(const Factor& f) {
  return f.unit.empty() ? f.name : f.name + " (" + f.unit + ")";
}

struct Effect {
  std::string name;
  double t;
};

std::vector<Effect> paretoEffects(const CampaignFit& f) {
  std::vector<Effect> effects;
  for (const auto& c : f.full.coefficients)
    if (!c.term.isIntercept() && std::isfinite(c.t))
      effects.push_back({c.term.name(f.full.factors), std::fabs(c.t)});
  std::stable_sort(effects.begin(), effects.end(),
                   [](const Effect& a, const Effect& b) { return a.t > b.t; });
  return effects;
}

}  // namespace

ContourGrid contourGrid(const Campaign& c, const CampaignFit& f, int i, int j, int n) {
  const auto& factors = c.design.factors;
  auto range = [&](int k) {
    double r = 1.0;
    for (const auto& run : c.design.runs)
      r = std::max(r, std::fabs(run.coded[static_cast<std::size_t>(k)]));
    return r;
  };
  const double ri = range(i), rj = range(j);
  ContourGrid g;
  std::vector<double> xi(static_cast<std::size_t>(n)), xj(static_cast<std::size_t>(n));
  for (int a = 0; a < n; ++a) {
    const double s = -1.0 + 2.0 * a / (n - 1);
    xi[static_cast<std::size_t>(a)] = s * ri;
    xj[static_cast<std::size_t>(a)] = s * rj;
    g.x.push_back(factors[static_cast<std::size_t>(i)].centre +
                  factors[static_cast<std::size_t>(i)].step * s * ri);
    g.y.push_back(factors[static_cast<std::size_t>(j)].centre +
                  factors[static_cast<std::size_t>(j)].step * s * rj);
  }
  std::vector<double> point(factors.size(), 0.0);
  for (int b = 0; b < n; ++b)
    for (int a = 0; a < n; ++a) {
      point[static_cast<std::size_t>(i)] = xi[static_cast<std::size_t>(a)];
      point[static_cast<std::size_t>(j)] = xj[static_cast<std::size_t>(b)];
      g.z.push_back(f.reduced.predict(point));
    }
  return g;
}

std::vector<fs::path> writeFitPlots(const Campaign& c, const CampaignFit& f, bool png) {
  std::vector<fs::path> images;
  const std::string title = f.response + (f.group.empty() ? "" : " (" + f.group + ")");
  const auto effects = paretoEffects(f);
  std::ostringstream p;
  p << "term,abs_t,t_critical\n";
  for (const auto& e : effects) p << e.name << "," << num(e.t) << "," << num(f.tCritical) << "\n";
  writeFileAtomically(f.dir / "pareto.csv", [&](std::ostream& o) { o << p.str(); });
  if (png && !effects.empty()) {
    plot::BarChart chart;
    chart.title = "Pareto chart of standardised effects: " + title;
    chart.xlabel = "standardised effect |t| (full second-order model)";
    for (const auto& e : effects) {
      chart.names.push_back(e.name);
      chart.values.push_back(e.t);
    }
    char label[64];
    std::snprintf(label, sizeof label, "t crit = %.3g (%g %%)", f.tCritical, 100 * f.alpha);
    if (std::isfinite(f.tCritical)) chart.reference = plot::RefLine{f.tCritical, label};
    plot::savePng(chart, f.dir / "pareto.png");
    images.push_back(f.dir / "pareto.png");
  }

  const auto& factors = c.design.factors;
  for (const auto& [i, j] : contourPairs(f)) {
    const ContourGrid g = contourGrid(c, f, i, j);
    const std::string stem = "contour-" + factors[static_cast<std::size_t>(i)].name + "-" +
                             factors[static_cast<std::size_t>(j)].name;
    std::ostringstream o;
    o << factors[static_cast<std::size_t>(i)].name << ","
      << factors[static_cast<std::size_t>(j)].name << "," << f.response << "\n";
    const std::size_t n = g.x.size();
    for (std::size_t b = 0; b < n; ++b)
      for (std::size_t a = 0; a < n; ++a)
        o << num(g.x[a]) << "," << num(g.y[b]) << "," << num(g.z[b * n + a]) << "\n";
    writeFileAtomically(f.dir / (stem + ".csv"), [&](std::ostream& s) { s << o.str(); });
    if (!png) continue;
    plot::ContourPlot cp;
    const Factor& fi = factors[static_cast<std::size_t>(i)];
    const Factor& fj = factors[static_cast<std::size_t>(j)];
    cp.title = "Response surface: " + title;
    if (factors.size() > 2) cp.title += ", other factors at their centre";
    cp.xlabel = axisLabel(fi);
    cp.ylabel = axisLabel(fj);
    cp.zlabel = f.response;
    cp.x = g.x;
    cp.y = g.y;
    cp.z = g.z;
    plot::Series points;
    points.lines = false;
    points.points = true;
    points.label = "design points";
    for (const auto& r : c.design.runs)
      if (f.group.empty() || r.group == f.group) {
        points.x.push_back(r.natural[static_cast<std::size_t>(i)]);
        points.y.push_back(r.natural[static_cast<std::size_t>(j)]);
      }
    cp.overlays.push_back(points);
    plot::savePng(cp, f.dir / (stem + ".png"));
    images.push_back(f.dir / (stem + ".png"));
  }
  return images;
}

}  // namespace discsim::doe
