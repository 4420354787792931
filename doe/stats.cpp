// SPDX-License-Identifier: MIT
#include "stats.h"

#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>

namespace discsim::doe {

double tTestPValue(double t, double df) {
  if (!(df > 0.0) || !std::isfinite(t)) return std::isinf(t) ? 0.0 : std::nan("");
  const boost::math::students_t dist(df);
  return 2.0 * boost::math::cdf(boost::math::complement(dist, std::fabs(t)));
}

double fTestPValue(double f, double df1, double df2) {
  if (!(df1 > 0.0) || !(df2 > 0.0) || std::isnan(f)) return std::nan("");
  if (std::isinf(f)) return 0.0;
  if (f <= 0.0) return 1.0;
  const boost::math::fisher_f dist(df1, df2);
  return boost::math::cdf(boost::math::complement(dist, f));
}

double tCritical(double alpha, double df) {
  if (!(df > 0.0)) return std::numeric_limits<double>::infinity();
  const boost::math::students_t dist(df);
  return boost::math::quantile(boost::math::complement(dist, 0.5 * alpha));
}

}  // namespace discsim::doe
