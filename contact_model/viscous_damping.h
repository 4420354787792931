// SPDX-License-Identifier: MIT
// Viscous damping of the Hertz-Mindlin model, from the coefficient of restitution.
//
//   beta = ln e / sqrt(ln^2 e + pi^2)            (beta <= 0)
//   c    = -2 sqrt(5/6) beta sqrt(S m*)          (>= 0)
//   F^d  = -c v_rel                              opposing the relative velocity component
//
// used for the normal part with S = S_n and for the tangential part with S = S_t. Since
// S_t / S_n = 8 G* a / (2 E* a) = 4 G* / E* for every overlap, c_t = c_n sqrt(4 G* / E*): one
// square root per contact instead of two (tangentialRatio).
// Source: Tsuji, Tanaka & Ishida, Powder Technol. 71 (1992) 239-250 (the sqrt(5/6) factor of the
// Hertzian model); EDEM's Hertz-Mindlin (no slip) model as restated in the rotating-disc study
// (KONA 2024, doi 10.14356/kona.2024016) section 2.
// With the damping force added unclipped to the Hertz force (contact_law.h) a normal impact
// rebounds with the input e at every e (Chung & Ooi test 3 in chung_ooi_test.cpp); clipping the
// total normal force at zero would raise it (0.054 -> 0.217, 0.5 -> 0.550).
#pragma once

#include <cmath>
#include <numbers>

namespace discsim::damping {

/// beta(e) for e in (0, 1]; beta = 0 at e = 1.
inline double betaFromRestitution(double restitution) {
  const double logE = std::log(restitution);
  return logE / std::sqrt(logE * logE + std::numbers::pi * std::numbers::pi);
}

/// Damping coefficient c (unit: N s/m) for stiffness S (N/m) and equivalent mass m* (kg).
inline double coefficient(double beta, double stiffness, double effectiveMass) {
  static constexpr double kTwoSqrtFiveSixths = 1.8257418583505538;  // 2 sqrt(5/6)
  return -kTwoSqrtFiveSixths * beta * std::sqrt(stiffness * effectiveMass);
}

/// c_t / c_n = sqrt(S_t / S_n) = 2 sqrt(G* / E*) (dimensionless), the same at every overlap.
inline double tangentialRatio(double effectiveYoungs, double effectiveShear) {
  return effectiveYoungs > 0.0 ? 2.0 * std::sqrt(effectiveShear / effectiveYoungs) : 0.0;
}

}  // namespace discsim::damping
