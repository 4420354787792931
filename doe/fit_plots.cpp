// SPDX-License-Identifier: MIT
#include "fit_plots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "atomic_file.h"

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
  (void)png;
  std::vector<fs::path> images;
  const auto effects = paretoEffects(f);
  std::ostringstream p;
  p << "term,abs_t,t_critical\n";
  for (const auto& e : effects) p << e.name << "," << num(e.t) << "," << num(f.tCritical) << "\n";
  writeFileAtomically(f.dir / "pareto.csv", [&](std::ostream& o) { o << p.str(); });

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
    (void)axisLabel;
  }
  return images;
}

}  // namespace discsim::doe
