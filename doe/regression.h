// SPDX-License-Identifier: MIT
// Response-surface regression in coded variables: least squares on polynomial terms (linear,
// square, two-factor interactions, optional cubic terms), t-tests of every coefficient, backward
// elimination at a significance level, ANOVA, and the fitted equation written in coded form.
//
// Least squares by column-pivoting Householder QR (Eigen) on the model matrix; the covariance of
// the estimates is MSE (X'X)^-1 = MSE R^-1 R^-T (with the pivoting), so the ill-conditioned normal
// equations are never formed. A model matrix of lower rank than its terms (aliased terms) is an
// error naming the terms.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

namespace discsim::doe {

/// A monomial in the coded factors: x_0^powers[0] x_1^powers[1] ...; all zero = the intercept.
struct Term {
  std::vector<int> powers;

  bool isIntercept() const;
  int degree() const;
  /// "FD", "FD^2", "FD*AI", "FD^2*AI"; "1" for the intercept.
  std::string name(const std::vector<std::string>& factors) const;
  double eval(const double* x) const;
  bool operator==(const Term& other) const = default;
};

/// Intercept, the k linear terms, the k squares, the k(k-1)/2 two-factor interactions, in that
/// order (the order of the study's equations).
std::vector<Term> secondOrderTerms(int k);
/// The cubic terms a 3^k factorial can estimate beside the second-order ones: x_i^2 x_j (i != j)
/// and x_i x_j x_l (pure cubes are aliased with the linear terms on three levels).
std::vector<Term> cubicTerms(int k);

struct Coefficient {
  Term term;
  double estimate = 0, stdError = 0, t = 0, p = 0;  ///< p: two-sided t-test of estimate = 0
};

struct AnovaRow {
  std::string source;
  double df = 0, ss = 0, ms = 0;
  double f = 0, p = 0;  ///< NaN where no test applies
};

struct Fit {
  std::vector<std::string> factors;
  std::vector<Coefficient> coefficients;
  /// Terms removed by backward elimination, in order, with their p-value when removed.
  std::vector<Coefficient> eliminated;
  int n = 0, dfModel = 0, dfResidual = 0;
  double sse = 0, ssr = 0, sst = 0, mse = 0;
  double r2 = 0, adjR2 = 0, f = 0, pF = 0;  ///< overall F-test of the model against the mean
  std::vector<double> fitted, residuals;
  /// Model, one row per term (adjusted SS = t^2 MSE), Residual (with Lack of fit and Pure error
  /// when there are replicated points), Total.
  std::vector<AnovaRow> anova;

  /// The model's value at coded point `x` (size = factors).
  double predict(const std::vector<double>& x) const;
  /// "y = 2.31 + 0.52 FD - 0.13 AI^2 + 0.04 FD*AI" with `digits` significant digits.
  std::string equation(const std::string& response, int digits = 4) const;
};

/// Least squares of `y` on `terms` evaluated at the rows of `x` (n runs x k coded factors).
/// Throws std::invalid_argument when there are fewer runs than terms or terms are aliased.
Fit fitLeastSquares(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                    const std::vector<Term>& terms, const std::vector<std::string>& factors);

/// The terms, in order, that add to the rank of the model matrix at the rows of `x` (the others
/// are aliased with earlier ones: not estimable from these runs).
std::vector<Term> estimableTerms(const Eigen::MatrixXd& x, const std::vector<Term>& terms);

/// Fits `terms`, then repeatedly removes the non-intercept term with the largest p-value while it
/// exceeds `alpha`, refitting each time (the intercept always stays).
Fit backwardElimination(const Eigen::MatrixXd& x, const Eigen::VectorXd& y,
                        const std::vector<Term>& terms, const std::vector<std::string>& factors,
                        double alpha = 0.05);

}  // namespace discsim::doe
