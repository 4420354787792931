// The response-surface regression: the NIST StRD certified values of the Longley data set
// (a textbook least-squares benchmark), p-values against an independent computation of the
// incomplete beta function, recovery of known coefficients from noisy synthetic CCD data with
// removal of the zero terms, lack of fit with replicates, aliased terms refused.
#include "doe/regression.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "doe/design.h"
#include "doe/stats.h"

namespace {

using namespace discsim::doe;

// Longley, J. W. (1967), "An appraisal of least squares programs for the electronic computer
// from the point of view of the user", JASA 62, 819-841. Data and certified values: NIST
// Statistical Reference Datasets, Linear Least Squares Regression, "Longley" (higher difficulty).
// Columns: y (total employment), x1 GNP deflator, x2 GNP, x3 unemployed, x4 armed forces,
// x5 population 14 and over, x6 year.
const double kLongley[16][7] = {
    {60323, 83.0, 234289, 2356, 1590, 107608, 1947},
    {61122, 88.5, 259426, 2325, 1456, 108632, 1948},
    {60171, 88.2, 258054, 3682, 1616, 109773, 1949},
    {61187, 89.5, 284599, 3351, 1650, 110929, 1950},
    {63221, 96.2, 328975, 2099, 3099, 112075, 1951},
    {63639, 98.1, 346999, 1932, 3594, 113270, 1952},
    {64989, 99.0, 365385, 1870, 3547, 115094, 1953},
    {63761, 100.0, 363112, 3578, 3350, 116219, 1954},
    {66019, 101.2, 397469, 2904, 3048, 117388, 1955},
    {67857, 104.6, 419180, 2822, 2857, 118734, 1956},
    {68169, 108.4, 442769, 2936, 2798, 120445, 1957},
    {66513, 110.8, 444546, 4681, 2637, 121950, 1958},
    {68655, 112.6, 482704, 3813, 2552, 123366, 1959},
    {69564, 114.2, 502601, 3931, 2514, 125368, 1960},
    {69331, 115.7, 518173, 4806, 2572, 127852, 1961},
    {70551, 116.9, 554894, 4007, 2827, 130081, 1962},
};

// NIST certified values.
const double kCertifiedBeta[7] = {-3482258.63459582, 15.0618722713733,  -0.358191792925910e-1,
                                  -2.02022980381683, -1.03322686717359, -0.511041056535807e-1,
                                  1829.15146461355};
const double kCertifiedSe[7] = {890420.383607373,  84.9149257747669,  0.334910077722432e-1,
                                0.488399681651699, 0.214274163161675, 0.226073200069370,
                                455.478499142212};
constexpr double kCertifiedResidualSd = 304.854073561965;
constexpr double kCertifiedR2 = 0.995479004577296;
constexpr double kCertifiedSsRegression = 184172401.944494;
constexpr double kCertifiedSsResidual = 836424.055505915;
constexpr double kCertifiedF = 330.285339234588;

std::vector<Term> linearTerms(int k) {
  std::vector<Term> t;
  for (const auto& term : secondOrderTerms(k))
    if (term.degree() <= 1) t.push_back(term);
  return t;
}

Fit longleyFit() {
  Eigen::MatrixXd x(16, 6);
  Eigen::VectorXd y(16);
  for (int i = 0; i < 16; ++i) {
    y(i) = kLongley[i][0];
    for (int j = 0; j < 6; ++j) x(i, j) = kLongley[i][j + 1];
  }
  return fitLeastSquares(x, y, linearTerms(6), {"x1", "x2", "x3", "x4", "x5", "x6"});
}

// Regularised incomplete beta I_x(a, b) by its continued fraction (modified Lentz), written
// independently of Boost, for the p-value cross-check: P(|T_nu| >= t) = I_{nu/(nu+t^2)}(nu/2, 1/2)
// and P(F(d1, d2) >= f) = I_{d2/(d2+d1 f)}(d2/2, d1/2).
double betaContinuedFraction(double a, double b, double x) {
  const double tiny = 1e-300;
  double c = 1.0, d = 1.0 - (a + b) * x / (a + 1.0);
  if (std::fabs(d) < tiny) d = tiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m < 10000; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((a - 1.0 + m2) * (a + m2));
    d = 1.0 + aa * d;
    c = 1.0 + aa / c;
    d = 1.0 / (std::fabs(d) < tiny ? tiny : d);
    c = std::fabs(c) < tiny ? tiny : c;
    h *= d * c;
    aa = -(a + m) * (a + b + m) * x / ((a + m2) * (a + 1.0 + m2));
    d = 1.0 + aa * d;
    c = 1.0 + aa / c;
    d = 1.0 / (std::fabs(d) < tiny ? tiny : d);
    c = std::fabs(c) < tiny ? tiny : c;
    const double delta = d * c;
    h *= delta;
    if (std::fabs(delta - 1.0) < 1e-16) break;
  }
  return h;
}

double incompleteBeta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) +
                                a * std::log(x) + b * std::log1p(-x));
  if (x < (a + 1.0) / (a + b + 2.0)) return front * betaContinuedFraction(a, b, x) / a;
  return 1.0 - front * betaContinuedFraction(b, a, 1.0 - x) / b;
}

TEST(Regression, LongleyMatchesTheNistCertifiedValues) {
  const Fit f = longleyFit();
  ASSERT_EQ(f.coefficients.size(), 7u);
  for (int j = 0; j < 7; ++j) {
    EXPECT_NEAR(f.coefficients[static_cast<std::size_t>(j)].estimate, kCertifiedBeta[j],
                1e-7 * std::fabs(kCertifiedBeta[j]))
        << j;
    EXPECT_NEAR(f.coefficients[static_cast<std::size_t>(j)].stdError, kCertifiedSe[j],
                1e-7 * kCertifiedSe[j])
        << j;
  }
  EXPECT_EQ(f.dfResidual, 9);
  EXPECT_EQ(f.dfModel, 6);
  EXPECT_NEAR(std::sqrt(f.mse), kCertifiedResidualSd, 1e-8 * kCertifiedResidualSd);
  EXPECT_NEAR(f.r2, kCertifiedR2, 1e-10);
  // Adjusted R^2 = 1 - (1 - R^2)(n - 1)/(n - p).
  EXPECT_NEAR(f.adjR2, 1 - (1 - kCertifiedR2) * 15.0 / 9.0, 1e-10);
  EXPECT_NEAR(f.ssr, kCertifiedSsRegression, 1e-8 * kCertifiedSsRegression);
  EXPECT_NEAR(f.sse, kCertifiedSsResidual, 1e-7 * kCertifiedSsResidual);
  EXPECT_NEAR(f.f, kCertifiedF, 1e-7 * kCertifiedF);
  // ANOVA rows: model, six terms, residual, total; SS add up.
  ASSERT_EQ(f.anova.size(), 9u);
  EXPECT_EQ(f.anova.front().source, "Model");
  EXPECT_NEAR(f.anova.front().f, kCertifiedF, 1e-7 * kCertifiedF);
  EXPECT_NEAR(f.anova[7].ss + f.anova.front().ss, f.anova[8].ss, 1e-9 * f.anova[8].ss);
}

TEST(Regression, PValuesMatchAnIndependentIncompleteBeta) {
  const Fit f = longleyFit();
  for (const auto& c : f.coefficients) {
    const double nu = f.dfResidual;
    const double independent = incompleteBeta(nu / 2, 0.5, nu / (nu + c.t * c.t));
    EXPECT_NEAR(c.p, independent, 1e-10 * std::max(independent, 1e-3)) << c.term.name({});
    EXPECT_GT(c.p, 0.0);
    EXPECT_LT(c.p, 1.0);
  }
  const double pF = incompleteBeta(f.dfResidual / 2.0, f.dfModel / 2.0,
                                   f.dfResidual / (f.dfResidual + f.dfModel * f.f));
  EXPECT_NEAR(f.pF, pF, 1e-8 * pF);
  EXPECT_LT(f.pF, 1e-9);  // the model is highly significant
  // The t quantile inverts the p-value.
  EXPECT_NEAR(tTestPValue(tCritical(0.05, 9), 9), 0.05, 1e-12);
  EXPECT_NEAR(tTestPValue(2.0, 10), incompleteBeta(5, 0.5, 10.0 / 14.0), 1e-12);
  EXPECT_NEAR(fTestPValue(3.0, 4, 12), incompleteBeta(6, 2, 12.0 / 24.0), 1e-12);
}

// y = 10 + 2 A - 1.5 B + 0.8 A^2 + 1.2 A*B + noise(0.1) on a rotatable 3-factor CCD with six
// centre points (20 runs); C, B^2, C^2, A*C, B*C are zero.
struct Synthetic {
  Eigen::MatrixXd x;
  std::vector<Term> terms = secondOrderTerms(3);
  std::vector<double> truth = std::vector<double>(10, 0.0);

  Synthetic() {
    std::vector<Factor> f(3, Factor{"", "", "", 0, 1, {}});
    const Design d = centralComposite(f, twoLevelFactorial(3), rotatableAlpha(8), 6);
    x.resize(static_cast<Eigen::Index>(d.runs.size()), 3);
    for (std::size_t i = 0; i < d.runs.size(); ++i)
      for (int j = 0; j < 3; ++j)
        x(static_cast<Eigen::Index>(i), j) = d.runs[i].coded[static_cast<std::size_t>(j)];
    // terms: 1, A, B, C, A^2, B^2, C^2, AB, AC, BC
    truth[0] = 10, truth[1] = 2, truth[2] = -1.5, truth[4] = 0.8, truth[7] = 1.2;
  }
  Eigen::VectorXd response(std::mt19937& rng, double sigma) const {
    std::normal_distribution<double> noise(0.0, sigma);
    Eigen::VectorXd y(x.rows());
    for (Eigen::Index i = 0; i < x.rows(); ++i) {
      const Eigen::VectorXd row = x.row(i).transpose();
      y(i) = noise(rng);
      for (std::size_t t = 0; t < terms.size(); ++t) y(i) += truth[t] * terms[t].eval(row.data());
    }
    return y;
  }
};

TEST(Regression, RecoversKnownCoefficientsAndRemovesTheZeroTerms) {
  const Synthetic s;
  const std::vector<std::string> names = {"A", "B", "C"};
  std::mt19937 rng(20261213);
  const int replicates = 300;
  std::vector<int> kept(s.terms.size(), 0), covered(s.terms.size(), 0);
  std::vector<double> meanFull(s.terms.size(), 0.0);
  for (int r = 0; r < replicates; ++r) {
    const Eigen::VectorXd y = s.response(rng, 0.1);
    const Fit full = fitLeastSquares(s.x, y, s.terms, names);
    const double tc = tCritical(0.05, full.dfResidual);
    for (std::size_t t = 0; t < s.terms.size(); ++t) {
      const auto& c = full.coefficients[t];
      meanFull[t] += c.estimate / replicates;
      covered[t] += std::fabs(c.estimate - s.truth[t]) <= tc * c.stdError;
    }
    const Fit reduced = backwardElimination(s.x, y, s.terms, names, 0.05);
    for (const auto& c : reduced.coefficients)
      for (std::size_t t = 0; t < s.terms.size(); ++t)
        if (c.term == s.terms[t]) ++kept[t];
    EXPECT_EQ(reduced.coefficients.size() + reduced.eliminated.size(), s.terms.size());
  }
  for (std::size_t t = 0; t < s.terms.size(); ++t) {
    const std::string name = s.terms[t].name(names);
    if (s.truth[t] != 0.0) {
      EXPECT_EQ(kept[t], replicates) << name << ": a real effect was eliminated";
    } else {
      // A zero term survives only as a type I error: about alpha of the time.
      EXPECT_LT(kept[t], replicates * 0.12) << name;
    }
    // Unbiased (the mean of 300 estimates lies within ~4 standard errors of the mean) and the
    // 95 % intervals cover the truth about 95 % of the time (binomial sd 1.3 %).
    EXPECT_NEAR(meanFull[t], s.truth[t], 4 * 0.1 / std::sqrt(replicates)) << name;
    EXPECT_NEAR(covered[t] / static_cast<double>(replicates), 0.95, 0.05) << name;
  }
  // One data set in full: the reduced model holds exactly the five real terms.
  std::mt19937 one(7);
  const Fit f = backwardElimination(s.x, s.response(one, 0.01), s.terms, names, 0.05);
  std::vector<std::string> terms;
  for (const auto& c : f.coefficients) terms.push_back(c.term.name(names));
  EXPECT_EQ(terms, (std::vector<std::string>{"1", "A", "B", "A^2", "A*B"})) << f.equation("y");
  for (const auto& c : f.coefficients)
    for (std::size_t t = 0; t < s.terms.size(); ++t)
      if (c.term == s.terms[t]) {
        EXPECT_NEAR(c.estimate, s.truth[t], 5 * c.stdError);
      }
  EXPECT_GT(f.r2, 0.999);
  EXPECT_EQ(f.equation("y", 2).substr(0, 8), "y = 10 +");
  // Six centre points: the residual splits into lack of fit and pure error.
  bool lack = false, pure = false;
  double ssLack = 0, ssPure = 0;
  for (const auto& a : f.anova) {
    if (a.source == "  Lack of fit") {
      lack = true;
      ssLack = a.ss;
    }
    if (a.source == "  Pure error") {
      pure = true;
      ssPure = a.ss;
      EXPECT_EQ(a.df, 5);
    }
  }
  EXPECT_TRUE(lack && pure);
  EXPECT_NEAR(ssLack + ssPure, f.sse, 1e-12 * f.sst);
}

TEST(Regression, AliasedTermsAndTooFewRunsAreRefused) {
  // A 2^3 factorial cannot separate the squares from the intercept.
  Eigen::MatrixXd x(8, 3);
  const auto cube = twoLevelFactorial(3);
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 3; ++j)
      x(i, j) = cube[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
  Eigen::VectorXd y = Eigen::VectorXd::LinSpaced(8, 1, 8);
  std::vector<Term> terms = secondOrderTerms(3);
  terms.resize(7);  // 1, A, B, C, A^2, B^2, C^2
  try {
    fitLeastSquares(x, y, terms, {"A", "B", "C"});
    FAIL() << "aliased squares accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("aliased"), std::string::npos) << e.what();
  }
  // The estimable subset of the full second-order model on the cube: all but the squares.
  std::vector<std::string> estimable;
  for (const auto& t : estimableTerms(x, secondOrderTerms(3)))
    estimable.push_back(t.name({"A", "B", "C"}));
  EXPECT_EQ(estimable, (std::vector<std::string>{"1", "A", "B", "C", "A*B", "A*C", "B*C"}));
  EXPECT_THROW(fitLeastSquares(x.topRows(5), y.head(5), secondOrderTerms(3), {"A", "B", "C"}),
               std::invalid_argument);
  // Cubic terms on a 3^3 factorial are estimable (27 runs, 17 terms).
  Eigen::MatrixXd x3(27, 3);
  Eigen::VectorXd y3(27);
  for (int i = 0; i < 27; ++i) {
    x3(i, 0) = i / 9 - 1, x3(i, 1) = (i / 3) % 3 - 1, x3(i, 2) = i % 3 - 1;
    y3(i) = 1 + x3(i, 0) * x3(i, 0) * x3(i, 1) + 0.5 * x3(i, 0) * x3(i, 1) * x3(i, 2) +
            0.001 * std::sin(i);
  }
  std::vector<Term> all = secondOrderTerms(3);
  for (const auto& t : cubicTerms(3)) all.push_back(t);
  ASSERT_EQ(all.size(), 17u);
  const Fit f3 = fitLeastSquares(x3, y3, all, {"A", "B", "C"});
  for (const auto& c : f3.coefficients) {
    const std::string n = c.term.name({"A", "B", "C"});
    if (n == "A^2*B") {
      EXPECT_NEAR(c.estimate, 1.0, 1e-2);
    }
    if (n == "A*B*C") {
      EXPECT_NEAR(c.estimate, 0.5, 1e-2);
    }
  }
}

}  // namespace
