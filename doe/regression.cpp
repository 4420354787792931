// SPDX-License-Identifier: MIT
#include "regression.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "stats.h"

namespace discsim::doe {

bool Term::isIntercept() const { return degree() == 0; }

int Term::degree() const {
  int d = 0;
  for (int p : powers) d += p;
  return d;
}

std::string Term::name(const std::vector<std::string>& factors) const {
  std::string s;
  for (std::size_t i = 0; i < powers.size(); ++i) {
    if (powers[i] == 0) continue;
    if (!s.empty()) s.append("*");
    if (i < factors.size())
      s.append(factors[i]);
    else
      s.append("x").append(std::to_string(i + 1));
    if (powers[i] > 1) s.append("^").append(std::to_string(powers[i]));
  }
  return s.empty() ? std::string("1") : s;
}

double Term::eval(const double* x) const {
  double v = 1.0;
  for (std::size_t i = 0; i < powers.size(); ++i)
    for (int p = 0; p < powers[i]; ++p) v *= x[i];
  return v;
}

std::vector<Term> secondOrderTerms(int k) {
  const auto n = static_cast<std::size_t>(k);
  std::vector<Term> terms{Term{std::vector<int>(n, 0)}};
  for (std::size_t i = 0; i < n; ++i) {
    Term t{std::vector<int>(n, 0)};
    t.powers[i] = 1;
    terms.push_back(t);
  }
  for (std::size_t i = 0; i < n; ++i) {
    Term t{std::vector<int>(n, 0)};
    t.powers[i] = 2;
    terms.push_back(t);
  }
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      Term t{std::vector<int>(n, 0)};
      t.powers[i] = t.powers[j] = 1;
      terms.push_back(t);
    }
  return terms;
}

std::vector<Term> cubicTerms(int k) {
  const auto n = static_cast<std::size_t>(k);
  std::vector<Term> terms;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) {
      if (i == j) continue;
      Term t{std::vector<int>(n, 0)};
      t.powers[i] = 2;
      t.powers[j] = 1;
      terms.push_back(t);
    }
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      for (std::size_t l = j + 1; l < n; ++l) {
        Term t{std::vector<int>(n, 0)};
        t.powers[i] = t.powers[j] = t.powers[l] = 1;
        terms.push_back(t);
      }
  return terms;
}

double Fit::predict(const std::vector<double>& x) const {
  double y = 0.0;
  for (const auto& c : coefficients) y += c.estimate * c.term.eval(x.data());
  return y;
}

std::string Fit::equation(const std::string& response, int digits) const {
  std::string s = response + " =";
  bool first = true;
  for (const auto& c : coefficients) {
    char buf[64];
    const double v = c.estimate;
    std::snprintf(buf, sizeof buf, "%.*g", digits, first ? v : std::fabs(v));
    s.append(first ? " " : (v < 0 ? " - " : " + ")).append(buf);
    if (!c.term.isIntercept()) s.append(" ").append(c.term.name(factors));
    first = false;
  }
  if (first) s += " 0";
  return s;
}

Fit fitLeastSquares(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                    const std::vector<Term>& terms, const std::vector<std::string>& factors) {
  const Eigen::Index n = x.rows();
  const auto p = static_cast<Eigen::Index>(terms.size());
  if (y.size() != n) throw std::invalid_argument("fit: the response has a different run count");
  if (n < p)
    throw std::invalid_argument("fit: " + std::to_string(n) + " runs cannot estimate " +
                                std::to_string(p) + " terms");
  for (const auto& t : terms)
    if (static_cast<Eigen::Index>(t.powers.size()) != x.cols())
      throw std::invalid_argument("fit: a term's factor count differs from the design's");

  // Model matrix, columns scaled to unit length (conditioning), scales undone afterwards.
  Eigen::MatrixXd m(n, p);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::VectorXd row = x.row(i).transpose();
    for (Eigen::Index j = 0; j < p; ++j)
      m(i, j) = terms[static_cast<std::size_t>(j)].eval(row.data());
  }
  Eigen::VectorXd scale(p);
  for (Eigen::Index j = 0; j < p; ++j) {
    scale(j) = m.col(j).norm();
    if (scale(j) == 0.0) scale(j) = 1.0;
    m.col(j) /= scale(j);
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(m);
  qr.setThreshold(1e-11);
  if (qr.rank() < p) {
    std::string aliased;
    const auto& perm = qr.colsPermutation().indices();
    for (Eigen::Index j = qr.rank(); j < p; ++j)
      aliased +=
          (aliased.empty() ? "" : ", ") + terms[static_cast<std::size_t>(perm(j))].name(factors);
    throw std::invalid_argument("fit: the design cannot separate the terms " + aliased +
                                " from the others (aliased); drop them");
  }
  const Eigen::VectorXd betaScaled = qr.solve(y);
  const Eigen::MatrixXd r = qr.matrixR().topLeftCorner(p, p).triangularView<Eigen::Upper>();
  const Eigen::MatrixXd rInv =
      r.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(p, p));
  const Eigen::MatrixXd covPermuted = rInv * rInv.transpose();
  const Eigen::MatrixXd covScaled =
      qr.colsPermutation() * covPermuted * qr.colsPermutation().transpose();

  Fit fit;
  fit.factors = factors;
  fit.n = static_cast<int>(n);
  fit.dfResidual = static_cast<int>(n - p);
  const Eigen::VectorXd fitted = m * betaScaled;
  const Eigen::VectorXd resid = y - fitted;
  const double mean = y.mean();
  fit.sse = resid.squaredNorm();
  fit.sst = (y.array() - mean).matrix().squaredNorm();
  const bool hasIntercept =
      std::any_of(terms.begin(), terms.end(), [](const Term& t) { return t.isIntercept(); });
  fit.dfModel = static_cast<int>(p) - (hasIntercept ? 1 : 0);
  fit.ssr = fit.sst - fit.sse;
  fit.mse = fit.dfResidual > 0 ? fit.sse / fit.dfResidual : std::nan("");
  fit.r2 = fit.sst > 0 ? 1.0 - fit.sse / fit.sst : std::nan("");
  fit.adjR2 = fit.dfResidual > 0 && fit.sst > 0
                  ? 1.0 - (fit.sse / fit.dfResidual) / (fit.sst / static_cast<double>(n - 1))
                  : std::nan("");
  fit.f = fit.dfModel > 0 ? (fit.ssr / fit.dfModel) / fit.mse : std::nan("");
  fit.pF = fit.dfModel > 0 ? fTestPValue(fit.f, fit.dfModel, fit.dfResidual) : std::nan("");
  fit.fitted.assign(fitted.data(), fitted.data() + n);
  fit.residuals.assign(resid.data(), resid.data() + n);

  for (Eigen::Index j = 0; j < p; ++j) {
    Coefficient c;
    c.term = terms[static_cast<std::size_t>(j)];
    c.estimate = betaScaled(j) / scale(j);
    c.stdError = std::sqrt(fit.mse * covScaled(j, j)) / scale(j);
    c.t = c.estimate / c.stdError;
    c.p = tTestPValue(c.t, fit.dfResidual);
    fit.coefficients.push_back(c);
  }

  // ANOVA: the model, each term (adjusted, one degree of freedom: t^2 MSE), the residual split
  // into lack of fit and pure error when points are replicated, the total about the mean.
  auto row = [](std::string source, double df, double ss, double msDen, double dfDen) {
    AnovaRow a{std::move(source), df,          ss, df > 0 ? ss / df : std::nan(""),
               std::nan(""),      std::nan("")};
    if (df > 0 && dfDen > 0 && msDen > 0) {
      a.f = a.ms / msDen;
      a.p = fTestPValue(a.f, df, dfDen);
    }
    return a;
  };
  fit.anova.push_back(row("Model", fit.dfModel, fit.ssr, fit.mse, fit.dfResidual));
  for (const auto& c : fit.coefficients)
    if (!c.term.isIntercept())
      fit.anova.push_back(
          row("  " + c.term.name(factors), 1, c.t * c.t * fit.mse, fit.mse, fit.dfResidual));
  fit.anova.push_back(row("Residual", fit.dfResidual, fit.sse, 0, 0));
  std::map<std::vector<double>, std::vector<double>> groups;
  for (Eigen::Index i = 0; i < n; ++i) {
    std::vector<double> key;
    for (Eigen::Index j = 0; j < x.cols(); ++j) key.push_back(x(i, j));
    groups[key].push_back(y(i));
  }
  double ssPure = 0.0;
  int dfPure = 0;
  for (const auto& [key, ys] : groups) {
    if (ys.size() < 2) continue;
    double m0 = 0.0;
    for (double v : ys) m0 += v;
    m0 /= static_cast<double>(ys.size());
    for (double v : ys) ssPure += (v - m0) * (v - m0);
    dfPure += static_cast<int>(ys.size()) - 1;
  }
  const int dfLack = fit.dfResidual - dfPure;
  if (dfPure > 0 && dfLack > 0) {
    fit.anova.push_back(row("  Lack of fit", dfLack, fit.sse - ssPure, ssPure / dfPure, dfPure));
    fit.anova.push_back(row("  Pure error", dfPure, ssPure, 0, 0));
  }
  fit.anova.push_back(row("Total", static_cast<double>(n - 1), fit.sst, 0, 0));
  return fit;
}

std::vector<Term> estimableTerms(const Eigen::MatrixXd& x, const std::vector<Term>& terms) {
  std::vector<Term> kept;
  Eigen::MatrixXd m(x.rows(), 0);
  for (const auto& t : terms) {
    Eigen::VectorXd column(x.rows());
    for (Eigen::Index i = 0; i < x.rows(); ++i) {
      const Eigen::VectorXd row = x.row(i).transpose();
      column(i) = t.eval(row.data());
    }
    const double norm = column.norm();
    if (norm == 0.0) continue;
    Eigen::MatrixXd trial(x.rows(), m.cols() + 1);
    trial << m, column / norm;
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(trial);
    qr.setThreshold(1e-11);
    if (qr.rank() == trial.cols()) {
      m = trial;
      kept.push_back(t);
    }
  }
  return kept;
}

Fit backwardElimination(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                        const std::vector<Term>& terms, const std::vector<std::string>& factors,
                        double alpha) {
  std::vector<Term> current = terms;
  std::vector<Coefficient> removed;
  for (;;) {
    Fit fit = fitLeastSquares(x, y, current, factors);
    const Coefficient* worst = nullptr;
    for (const auto& c : fit.coefficients)
      if (!c.term.isIntercept() && std::isfinite(c.p) && c.p > alpha && (!worst || c.p > worst->p))
        worst = &c;
    if (!worst) {
      fit.eliminated = removed;
      return fit;
    }
    removed.push_back(*worst);
    current.erase(std::find(current.begin(), current.end(), worst->term));
  }
}

}  // namespace discsim::doe
