// SPDX-License-Identifier: MIT
#include "analysis.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <ostream>
#include <set>
#include <sstream>

#include "atomic_file.h"
#include "fit_plots.h"
#include "stats.h"

namespace discsim::doe {

namespace fs = std::filesystem;

namespace {

std::string num(double v, int digits = 6) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

nlohmann::json finiteOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

nlohmann::json coefficientsJson(const std::vector<Coefficient>& cs,
                                const std::vector<std::string>& factors) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& c : cs)
    a.push_back({{"term", c.term.name(factors)},
                 {"powers", c.term.powers},
                 {"estimate", c.estimate},
                 {"std_error", finiteOrNull(c.stdError)},
                 {"t", finiteOrNull(c.t)},
                 {"p", finiteOrNull(c.p)}});
  return a;
}

nlohmann::json fitJson(const Fit& f) {
  nlohmann::json anova = nlohmann::json::array();
  for (const auto& r : f.anova)
    anova.push_back({{"source", r.source},
                     {"df", r.df},
                     {"ss", r.ss},
                     {"ms", finiteOrNull(r.ms)},
                     {"f", finiteOrNull(r.f)},
                     {"p", finiteOrNull(r.p)}});
  return {{"n", f.n},
          {"df_model", f.dfModel},
          {"df_residual", f.dfResidual},
          {"r2", finiteOrNull(f.r2)},
          {"adj_r2", finiteOrNull(f.adjR2)},
          {"f", finiteOrNull(f.f)},
          {"p_f", finiteOrNull(f.pF)},
          {"mse", finiteOrNull(f.mse)},
          {"coefficients", coefficientsJson(f.coefficients, f.factors)},
          {"eliminated", coefficientsJson(f.eliminated, f.factors)},
          {"anova", anova}};
}

void writeOutputs(const Campaign& c, CampaignFit& f, const FitRequest& request) {
  fs::create_directories(f.dir);
  const auto& factors = c.design.factors;
  std::vector<std::string> names;
  for (const auto& fac : factors) names.push_back(fac.name);

  nlohmann::json j;
  j["campaign"] = fs::absolute(c.dir).lexically_normal().string();
  j["design"] = c.design.id;
  j["response"] = f.response;
  j["group"] = f.group;
  j["alpha"] = f.alpha;
  j["t_critical"] = finiteOrNull(f.tCritical);
  j["cubic"] = request.cubic;
  j["model_terms"] = request.model;
  nlohmann::json left = nlohmann::json::array();
  for (const auto& t : f.notEstimable) left.push_back(t.name(names));
  j["not_estimable"] = left;
  j["equation"] = f.reduced.equation(f.response);
  j["full_equation"] = f.full.equation(f.response);
  j["model"] = fitJson(f.reduced);
  j["full_model"] = fitJson(f.full);
  nlohmann::json data = nlohmann::json::array();
  for (std::size_t i = 0; i < f.runs.size(); ++i)
    data.push_back({{"run", f.runs[i]},
                    {"coded", std::vector<double>(f.x.row(static_cast<Eigen::Index>(i)).begin(),
                                                  f.x.row(static_cast<Eigen::Index>(i)).end())},
                    {"observed", f.y[i]},
                    {"fitted", f.reduced.fitted[i]},
                    {"residual", f.reduced.residuals[i]}});
  j["data"] = data;

  std::ostringstream coef;
  coef << "term,estimate,std_error,t,p\n";
  for (const auto& k : f.reduced.coefficients)
    coef << k.term.name(names) << "," << num(k.estimate, 10) << "," << num(k.stdError, 10) << ","
         << num(k.t, 10) << "," << num(k.p, 10) << "\n";
  std::ostringstream anova;
  anova << "source,df,ss,ms,f,p\n";
  for (const auto& r : f.reduced.anova) {
    std::string source = r.source;
    source.erase(0, source.find_first_not_of(' '));
    anova << source << "," << r.df << "," << num(r.ss, 10) << "," << num(r.ms, 10) << ","
          << num(r.f, 10) << "," << num(r.p, 10) << "\n";
  }
  std::ostringstream eq;
  eq << f.reduced.equation(f.response) << "\n"
     << "R^2 = " << num(f.reduced.r2, 4) << ", adjusted R^2 = " << num(f.reduced.adjR2, 4)
     << ", n = " << f.reduced.n << ", coded variables:";
  for (const auto& fac : factors)
    eq << " " << fac.name << " = (" << fac.name << " - " << num(fac.centre) << ")/"
       << num(fac.step);
  eq << "\n";
  writeFileAtomically(f.dir / "coefficients.csv", [&](std::ostream& o) { o << coef.str(); });
  writeFileAtomically(f.dir / "anova.csv", [&](std::ostream& o) { o << anova.str(); });
  writeFileAtomically(f.dir / "equation.txt", [&](std::ostream& o) { o << eq.str(); });
  f.images = writeFitPlots(c, f, request.plots);
  nlohmann::json images = nlohmann::json::array();
  for (const auto& p : f.images) images.push_back(p.filename().string());
  j["images"] = images;
  writeFileAtomically(f.dir / "fit.json", [&](std::ostream& o) { o << j.dump(2) << "\n"; });
}

}  // namespace

std::vector<std::pair<int, int>> contourPairs(const CampaignFit& f, std::size_t limit) {
  const int k = static_cast<int>(f.full.factors.size());
  std::vector<std::pair<int, int>> pairs;
  if (k < 2) return pairs;
  // Factors in the reduced model, by their largest |t|.
  std::vector<double> weight(static_cast<std::size_t>(k), 0.0);
  for (const auto& c : f.reduced.coefficients)
    for (int i = 0; i < k; ++i)
      if (c.term.powers[static_cast<std::size_t>(i)] > 0)
        weight[static_cast<std::size_t>(i)] =
            std::max(weight[static_cast<std::size_t>(i)], std::fabs(c.t));
  std::vector<int> order(static_cast<std::size_t>(k));
  for (int i = 0; i < k; ++i) order[static_cast<std::size_t>(i)] = i;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return weight[static_cast<std::size_t>(a)] > weight[static_cast<std::size_t>(b)];
  });
  int active = 0;
  for (double w : weight) active += w > 0 ? 1 : 0;
  const int use = std::max(2, active);
  for (int a = 0; a < use; ++a)
    for (int b = a + 1; b < use; ++b) {
      const int i =
          std::min(order[static_cast<std::size_t>(a)], order[static_cast<std::size_t>(b)]);
      const int j =
          std::max(order[static_cast<std::size_t>(a)], order[static_cast<std::size_t>(b)]);
      if (pairs.size() < limit) pairs.emplace_back(i, j);
    }
  return pairs;
}

std::vector<CampaignFit> fitCampaign(const Campaign& c, const FitRequest& request) {
  if (!(request.alpha > 0 && request.alpha < 1))
    throw InputError("--alpha " + num(request.alpha) + ": valid (0, 1)");
  const auto& runs = c.design.runs;
  const std::size_t k = c.design.factors.size();
  std::vector<std::string> names;
  for (const auto& fac : c.design.factors) names.push_back(fac.name);

  // Responses of the finished runs.
  std::vector<std::string> missing;
  std::vector<double> values(runs.size(), std::nan(""));
  std::vector<std::string> fields;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (runStatus(c, runs[i]) != RunStatus::Done) {
      missing.push_back(runs[i].name);
      continue;
    }
    const nlohmann::json s = c.summary(runs[i]);
    if (fields.empty()) fields = scalarFields(s);
    if (!s.contains(request.response)) {
      std::string valid;
      for (const auto& f : scalarFields(s)) valid += (valid.empty() ? "" : ", ") + f;
      throw InputError("--response " + request.response + ": not a field of " +
                       (c.runDir(runs[i]) / "summary.json").string() + "; valid: " + valid);
    }
    const auto& v = s[request.response];
    if (v.is_number())
      values[i] = v.get<double>();
    else if (v.is_boolean())
      values[i] = v.get<bool>() ? 1.0 : 0.0;
    else if (v.is_null())
      missing.push_back(runs[i].name + " (null " + request.response + ")");
    else
      throw InputError("--response " + request.response + ": " + runs[i].name +
                       " has a non-numeric value; choose a number field");
  }
  if (!missing.empty() && !request.allowMissing) {
    std::string list;
    for (std::size_t i = 0; i < missing.size() && i < 8; ++i) list += (i ? ", " : "") + missing[i];
    if (missing.size() > 8) list += " ...";
    throw InputError("campaign " + c.dir.string() + ": " + std::to_string(missing.size()) +
                     " runs without a value of " + request.response + " (" + list +
                     "): finish them (discsim doe run) or fit with --allow-missing");
  }

  std::vector<std::string> groups;
  for (const auto& r : runs)
    if (std::find(groups.begin(), groups.end(), r.group) == groups.end()) groups.push_back(r.group);

  if (request.model != "quadratic" && request.model != "interaction" && request.model != "linear")
    throw InputError("--model " + request.model + ": valid quadratic, interaction, linear");
  std::vector<Term> terms;
  for (const auto& t : secondOrderTerms(static_cast<int>(k))) {
    const bool square = std::find(t.powers.begin(), t.powers.end(), 2) != t.powers.end();
    if (request.model == "linear" && t.degree() > 1) continue;
    if (request.model == "interaction" && square) continue;
    terms.push_back(t);
  }
  if (request.cubic) {
    const auto cubic = cubicTerms(static_cast<int>(k));
    terms.insert(terms.end(), cubic.begin(), cubic.end());
  }

  std::vector<CampaignFit> fits;
  for (const auto& g : groups) {
    CampaignFit f;
    f.response = request.response;
    f.group = g;
    f.alpha = request.alpha;
    f.model = request.model;
    f.cubic = request.cubic;
    std::vector<std::size_t> rows;
    for (std::size_t i = 0; i < runs.size(); ++i)
      if (runs[i].group == g && std::isfinite(values[i])) rows.push_back(i);
    f.x.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(k));
    Eigen::VectorXd y(static_cast<Eigen::Index>(rows.size()));
    for (std::size_t r = 0; r < rows.size(); ++r) {
      for (std::size_t i = 0; i < k; ++i)
        f.x(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(i)) = runs[rows[r]].coded[i];
      y(static_cast<Eigen::Index>(r)) = values[rows[r]];
      f.runs.push_back(runs[rows[r]].name);
      f.y.push_back(values[rows[r]]);
    }
    std::vector<Term> use = terms;
    if (request.allowMissing) {
      // The finished runs may not support every term (a missing axial point aliases its square
      // with the intercept): fit the estimable ones and say which were left out.
      use = estimableTerms(f.x, terms);
      for (const auto& t : terms)
        if (std::find(use.begin(), use.end(), t) == use.end()) f.notEstimable.push_back(t);
    }
    try {
      f.full = fitLeastSquares(f.x, y, use, names);
      f.reduced =
          request.eliminate ? backwardElimination(f.x, y, use, names, request.alpha) : f.full;
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("fit of ") + request.response +
                       (g.empty() ? "" : " (group " + g + ")") + ": " + e.what());
    }
    f.tCritical = tCritical(request.alpha, f.full.dfResidual);
    f.dir = c.dir / "fit" / request.response;
    if (!g.empty()) f.dir /= g;
    writeOutputs(c, f, request);
    fits.push_back(std::move(f));
  }
  return fits;
}

void printFit(const CampaignFit& f, std::ostream& out) {
  const auto& m = f.reduced;
  char buf[256];
  out << "fit of " << f.response << (f.group.empty() ? "" : " (group " + f.group + ")") << ", "
      << m.n << " runs, "
      << (f.model == "quadratic"     ? "second-order"
          : f.model == "interaction" ? "linear + two-factor interaction"
                                     : "linear")
      << (f.cubic ? " + cubic" : "") << " model in coded variables, backward elimination at "
      << num(100 * f.alpha, 3) << " %:\n  " << m.equation(f.response) << "\n";
  std::snprintf(buf, sizeof buf, "  R^2 = %.4f, adjusted R^2 = %.4f, F = %.4g (p = %.3g)\n", m.r2,
                m.adjR2, m.f, m.pF);
  out << buf;
  std::snprintf(buf, sizeof buf, "  %-14s %12s %12s %9s %10s\n", "term", "estimate", "std error",
                "t", "p");
  out << buf;
  for (const auto& c : m.coefficients) {
    std::snprintf(buf, sizeof buf, "  %-14s %12.5g %12.5g %9.3f %10.4g\n",
                  c.term.name(m.factors).c_str(), c.estimate, c.stdError, c.t, c.p);
    out << buf;
  }
  if (!f.notEstimable.empty()) {
    out << "  not estimable from the finished runs (left out):";
    for (const auto& t : f.notEstimable) out << " " << t.name(m.factors);
    out << "\n";
  }
  if (!m.eliminated.empty()) {
    out << "  eliminated (p when removed):";
    for (const auto& c : m.eliminated)
      out << " " << c.term.name(m.factors) << " (" << num(c.p, 3) << ")";
    out << "\n";
  }
  std::snprintf(buf, sizeof buf, "  ANOVA %-14s %4s %12s %12s %10s %10s\n", "source", "df", "SS",
                "MS", "F", "p");
  out << buf;
  for (const auto& r : m.anova) {
    std::snprintf(buf, sizeof buf, "        %-14s %4.0f %12.5g %12s %10s %10s\n", r.source.c_str(),
                  r.df, r.ss, num(r.ms, 5).c_str(), num(r.f, 4).c_str(), num(r.p, 4).c_str());
    out << buf;
  }
  out << "  written to " << f.dir.string() << "/ (fit.json, coefficients.csv, anova.csv, "
      << "equation.txt, pareto, contours)\n";
}

}  // namespace discsim::doe
