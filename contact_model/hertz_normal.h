// SPDX-License-Identifier: MIT
// Hertz normal contact of two elastic spheres.
//
//   F_n = (4/3) E* sqrt(R*) delta^(3/2)       elastic normal force
//   S_n = dF_n/d delta = 2 E* sqrt(R* delta)  normal stiffness
//   U_n = (8/15) E* sqrt(R*) delta^(5/2)      stored elastic energy
//
// Source: H. Hertz, "Ueber die Beruehrung fester elastischer Koerper", J. reine angew. Math. 92
// (1882) 156-171; Johnson, "Contact Mechanics" (1985) eq. 4.23. As used by the rotating-disc
// study (KONA 2024, doi 10.14356/kona.2024016), whose printed table writes the stiffness with
// sqrt(R*) delta; the standard sqrt(R* delta) form is implemented here.
#pragma once

#include <cmath>

namespace discsim::hertz {

struct NormalResult {
  double force;      ///< elastic normal force F_n (unit: N), >= 0
  double stiffness;  ///< S_n (unit: N/m)
};

/// Elastic Hertz force and stiffness at overlap delta (unit: m, delta >= 0).
/// The same from the contact radius a = sqrt(R* delta) (unit: m), which the tangential
/// stiffness shares (contact_law.h computes it once per contact).
inline NormalResult normalFromContactRadius(double effectiveYoungs, double contactRadius,
                                            double delta) {
  return {(4.0 / 3.0) * effectiveYoungs * contactRadius * delta,
          2.0 * effectiveYoungs * contactRadius};
}

inline NormalResult normal(double effectiveYoungs, double effectiveRadius, double delta) {
  return normalFromContactRadius(effectiveYoungs, std::sqrt(effectiveRadius * delta), delta);
}

/// Elastic energy stored at overlap delta (unit: J).
inline double energy(double effectiveYoungs, double effectiveRadius, double delta) {
  return (8.0 / 15.0) * effectiveYoungs * std::sqrt(effectiveRadius) * std::pow(delta, 2.5);
}

}  // namespace discsim::hertz
