// SPDX-License-Identifier: MIT
// The distributions the fit's tests need (Student's t, Fisher's F), from Boost.Math.
#pragma once

namespace discsim::doe {

/// Two-sided p-value of a t statistic with `df` degrees of freedom: P(|T| >= |t|).
double tTestPValue(double t, double df);
/// Upper-tail p-value of an F statistic: P(F(df1, df2) >= f).
double fTestPValue(double f, double df1, double df2);
/// The two-sided critical t for significance level `alpha`: P(|T| >= t) = alpha.
double tCritical(double alpha, double df);

}  // namespace discsim::doe
