// SPDX-License-Identifier: MIT
#include "design.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace discsim::doe {

double Factor::natural(double codedValue) const {
  for (const auto& [c, v] : levels)
    if (std::fabs(c - codedValue) < 1e-9) return v;
  // Rounded to 12 significant digits: 0.05 + 0.025 is the study's 0.075, not 0.07500000000000001.
  char text[40];
  std::snprintf(text, sizeof text, "%.12g", centre + step * codedValue);
  return std::strtod(text, nullptr);
}

double Factor::coded(double naturalValue) const {
  for (const auto& [c, v] : levels)
    if (std::fabs(v - naturalValue) < 1e-9 * std::max(1.0, std::fabs(v))) return c;
  // Rounded to 1e-12: a level at the centre is coded 0, not 1e-16.
  const double x = std::round((naturalValue - centre) / step * 1e12) / 1e12;
  return x == 0.0 ? 0.0 : x;  // never -0
}

std::vector<std::vector<double>> twoLevelFactorial(int k) {
  std::vector<std::vector<double>> points;
  const int count = 1 << k;
  for (int r = 0; r < count; ++r) {
    std::vector<double> p(static_cast<std::size_t>(k));
    for (int i = 0; i < k; ++i)
      p[static_cast<std::size_t>(i)] = (r >> (k - 1 - i)) & 1 ? 1.0 : -1.0;
    points.push_back(p);
  }
  return points;
}

std::vector<std::vector<double>> halfFraction(int k) {
  if (k < 2) throw std::invalid_argument("a half fraction needs at least 2 factors");
  std::vector<std::vector<double>> points = twoLevelFactorial(k - 1);
  for (auto& p : points) {
    double product = 1.0;
    for (double v : p) product *= v;
    p.push_back(product);
  }
  return points;
}

double rotatableAlpha(int cubePoints) { return std::pow(static_cast<double>(cubePoints), 0.25); }

namespace {

std::string runName(std::size_t index, std::size_t total) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "run-%0*zu", total >= 100 ? 3 : 2, index);
  return buf;
}

Run makeRun(const std::vector<Factor>& factors, const std::vector<double>& coded,
            const char* kind) {
  Run r;
  r.kind = kind;
  r.coded = coded;
  for (std::size_t i = 0; i < factors.size(); ++i)
    r.natural.push_back(factors[i].natural(coded[i]));
  return r;
}

void nameRuns(Design& d) {
  for (std::size_t i = 0; i < d.runs.size(); ++i) d.runs[i].name = runName(i + 1, d.runs.size());
}

}  // namespace

Design centralComposite(std::vector<Factor> factors, const std::vector<std::vector<double>>& cube,
                        double alpha, int centres) {
  Design d;
  d.factors = std::move(factors);
  const std::size_t k = d.factors.size();
  for (const auto& p : cube) {
    if (p.size() != k) throw std::invalid_argument("a cube point has the wrong factor count");
    d.runs.push_back(makeRun(d.factors, p, "factorial"));
  }
  for (std::size_t i = 0; i < k; ++i)
    for (double s : {-alpha, alpha}) {
      std::vector<double> p(k, 0.0);
      p[i] = s;
      d.runs.push_back(makeRun(d.factors, p, "axial"));
    }
  for (int c = 0; c < centres; ++c)
    d.runs.push_back(makeRun(d.factors, std::vector<double>(k, 0.0), "centre"));
  nameRuns(d);
  return d;
}

Design fullFactorial(std::vector<Factor> factors,
                     const std::vector<std::vector<double>>& naturalLevels) {
  if (factors.size() != naturalLevels.size())
    throw std::invalid_argument("one level list per factor");
  Design d;
  d.factors = std::move(factors);
  std::size_t total = 1;
  for (const auto& levels : naturalLevels) {
    if (levels.empty()) throw std::invalid_argument("a factor without levels");
    total *= levels.size();
  }
  for (std::size_t r = 0; r < total; ++r) {
    // Mixed-radix digits of r, the last factor fastest.
    std::vector<std::size_t> index(d.factors.size());
    std::size_t rest = r;
    for (std::size_t i = d.factors.size(); i-- > 0;) {
      index[i] = rest % naturalLevels[i].size();
      rest /= naturalLevels[i].size();
    }
    Run run;
    bool centre = true;
    for (std::size_t i = 0; i < d.factors.size(); ++i) {
      run.natural.push_back(naturalLevels[i][index[i]]);
      run.coded.push_back(d.factors[i].coded(run.natural.back()));
      centre = centre && std::fabs(run.coded.back()) < 1e-12;
    }
    run.kind = centre ? "centre" : "factorial";
    d.runs.push_back(run);
  }
  nameRuns(d);
  return d;
}

std::vector<std::pair<std::string, std::string>> studyDesigns() {
  return {
      {"dem-ccd",
       "Design A: fractional CCD on e, mu_s, mu_R (pp and pw), 2^(6-1) + 12 axial (+-1.78) + 1 "
       "centre = 45 runs at each AI (40, 50, 60 deg), FD 2 %, RS 10 rpm"},
      {"operating-ccd",
       "Design B: CCD on FD, AI, RS, 2^3 + 6 axial (+-1.47) + 1 centre = 15 runs, measured "
       "parameters"},
      {"force-3k",
       "Design C: 3^3 full factorial, FD {2,5,8} %, AI {40,50,60} deg, RS {10,30,50} rpm (27 "
       "runs)"},
      {"profiles",
       "velocity-profile set: AI {50,60} deg x FD {2,5} % x RS {10,15,20} rpm (12 runs)"},
  };
}

Design studyDesign(const std::string& id, const std::vector<double>& ais) {
  if (id == "operating-ccd") {
    // Study §5, Design B level table (alpha = 1.47; the natural axial values as tabulated).
    const double a = 1.47;
    std::vector<Factor> f = {
        {"FD", "run.fill_degree_percent", "%", 5.0, 3.0, {{-a, 0.59}, {a, 9.41}}},
        {"AI", "run.inclination_deg", "deg", 50.0, 10.0, {{-a, 35.29}, {a, 64.71}}},
        {"RS", "run.speed_rpm", "rpm", 20.0, 10.0, {{-a, 5.29}, {a, 34.71}}},
    };
    Design d = centralComposite(f, twoLevelFactorial(3), a, 1);
    d.id = id;
    d.description = studyDesigns()[1].second;
    d.notes =
        "Central composite design: full 2^3 factorial (coded +-1), 6 axial points at +-1.47, 1 "
        "centre point. Coding x = (FD - 5)/3, (AI - 50)/10, (RS - 20)/10; the axial natural "
        "values are the study's level table (0.59/9.41 %, 35.29/64.71 deg, 5.29/34.71 rpm).";
    return d;
  }
  if (id == "force-3k") {
    std::vector<Factor> f = {
        {"FD", "run.fill_degree_percent", "%", 5.0, 3.0, {}},
        {"AI", "run.inclination_deg", "deg", 50.0, 10.0, {}},
        {"RS", "run.speed_rpm", "rpm", 30.0, 20.0, {}},
    };
    Design d = fullFactorial(f, {{2.0, 5.0, 8.0}, {40.0, 50.0, 60.0}, {10.0, 30.0, 50.0}});
    d.id = id;
    d.description = studyDesigns()[2].second;
    d.notes =
        "3^3 full factorial, FD varies slowest, RS fastest. Coding x = (FD - 5)/3, (AI - 50)/10, "
        "(RS - 30)/20. The fit may keep cubic terms (--cubic: x_i^2 x_j and FD*AI*RS; pure cubes "
        "are aliased with the linear terms on three levels).";
    d.cubicTerms = true;
    return d;
  }
  if (id == "profiles") {
    std::vector<Factor> f = {
        {"AI", "run.inclination_deg", "deg", 55.0, 5.0, {}},
        {"FD", "run.fill_degree_percent", "%", 3.5, 1.5, {}},
        {"RS", "run.speed_rpm", "rpm", 15.0, 5.0, {}},
    };
    Design d = fullFactorial(f, {{50.0, 60.0}, {2.0, 5.0}, {10.0, 15.0, 20.0}});
    d.id = id;
    d.description = studyDesigns()[3].second;
    d.notes =
        "Full factorial 2 x 2 x 3 of the rolling-regime conditions whose velocity profiles the "
        "study reports; AI varies slowest. Coding x = (AI - 55)/5, (FD - 3.5)/1.5, (RS - 15)/5.";
    return d;
  }
  if (id == "dem-ccd") {
    // Study §5, Design A level table: e and mu_s 0.054 / 0.25 / 0.5 / 0.75 / 0.946, mu_R 0.005 /
    // 0.025 / 0.05 / 0.075 / 0.095 at coded -1.78 / -1 / 0 / +1 / +1.78.
    const double a = 1.78;
    const std::vector<std::pair<double, double>> em = {{-a, 0.054}, {a, 0.946}};
    const std::vector<std::pair<double, double>> mr = {{-a, 0.005}, {a, 0.095}};
    std::vector<Factor> f = {
        {"e_pp", "pp.restitution", "", 0.5, 0.25, em},
        {"e_pw", "pw.restitution", "", 0.5, 0.25, em},
        {"mus_pp", "pp.static_friction", "", 0.5, 0.25, em},
        {"mus_pw", "pw.static_friction", "", 0.5, 0.25, em},
        {"muR_pp", "pp.rolling_friction", "", 0.05, 0.025, mr},
        {"muR_pw", "pw.rolling_friction", "", 0.05, 0.025, mr},
    };
    if (ais.empty()) throw std::invalid_argument("dem-ccd needs at least one inclination");
    const Design block = centralComposite(f, halfFraction(6), a, 1);
    Design d;
    d.factors = block.factors;
    for (double ai : ais) {
      char group[32];
      std::snprintf(group, sizeof group, "AI%g", ai);
      for (Run r : block.runs) {
        r.group = group;
        r.fixed = {
            {"run.inclination_deg", ai}, {"run.fill_degree_percent", 2.0}, {"run.speed_rpm", 10.0}};
        d.runs.push_back(r);
      }
    }
    nameRuns(d);
    d.id = id;
    d.description = studyDesigns()[0].second;
    d.notes =
        "Fractional central composite design on A = e_pp, B = e_pw, C = mus_pp, D = mus_pw, E = "
        "muR_pp, F = muR_pw: the 2^(6-1) half fraction with generator F = ABCDE (defining "
        "relation I = ABCDEF, resolution VI: main effects and two-factor interactions are aliased "
        "only with five- and four-factor interactions), 12 axial points at +-1.78, 1 centre = 45 "
        "runs, repeated at each AI (group AI40, AI50, AI60) with FD 2 % and RS 10 rpm. Coding x = "
        "(value - 0.5)/0.25 for e and mu_s, (value - 0.05)/0.025 for mu_R; the axial natural "
        "values are the study's level table (0.054/0.946, 0.005/0.095).";
    return d;
  }
  throw std::invalid_argument("unknown design " + id);
}

}  // namespace discsim::doe
