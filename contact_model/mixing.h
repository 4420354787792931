// SPDX-License-Identifier: MIT
// Mixing rules: the equivalent properties of a contact between bodies i and j.
//
//   1/R* = 1/R_i + 1/R_j            (wall: R* = R_i, or the curvature-corrected value)
//   1/m* = 1/m_i + 1/m_j            (wall or fixed body: m* = m_i)
//   1/E* = (1 - nu_i^2)/E_i + (1 - nu_j^2)/E_j
//   1/G* = (2 - nu_i)/G_i + (2 - nu_j)/G_j   [= 2(2-nu)(1+nu)/E per body]
//
// Source: Hertz (1882) and Mindlin (1949) as restated in the rotating-disc study (KONA 2024,
// doi 10.14356/kona.2024016) section 2; Johnson, "Contact Mechanics" (1985) ch. 4 and 7.
// An infinitely stiff body (E = G = +inf) contributes 0 to the sums, so a rigid plane gives
// E* = E_i/(1 - nu_i^2) as in Chung & Ooi (2011) test 2.
// For a sphere inside a concave cylinder of radius Rc (the pan's rim), the relative principal
// curvatures are 1/R_i (along the axis) and 1/R_i - 1/Rc (around it); Hertz's elliptical contact
// is represented by the equivalent radius R* = 1/sqrt(k1 k2) (Johnson eq. 4.25 with the
// geometric-mean radius), i.e. R* = R_i / sqrt(1 - R_i/Rc).
#pragma once

#include <cmath>

namespace discsim::mixing {

/// Equivalent radius of two convex spheres (unit: m).
inline double effectiveRadius(double radiusI, double radiusJ) {
  return radiusI * radiusJ / (radiusI + radiusJ);
}

/// Equivalent radius of a sphere inside a concave cylinder of radius cylinderRadius (unit: m).
inline double effectiveRadiusInConcaveCylinder(double sphereRadius, double cylinderRadius) {
  return sphereRadius / std::sqrt(1.0 - sphereRadius / cylinderRadius);
}

/// Equivalent mass from inverse masses (unit: kg); an inverse mass of 0 is a fixed body.
inline double effectiveMass(double invMassI, double invMassJ) {
  return 1.0 / (invMassI + invMassJ);
}

/// Equivalent Young's modulus E* (unit: Pa).
inline double effectiveYoungs(double youngsI, double poissonI, double youngsJ, double poissonJ) {
  return 1.0 / ((1.0 - poissonI * poissonI) / youngsI + (1.0 - poissonJ * poissonJ) / youngsJ);
}

/// Equivalent shear modulus G* (unit: Pa).
inline double effectiveShear(double shearI, double poissonI, double shearJ, double poissonJ) {
  return 1.0 / ((2.0 - poissonI) / shearI + (2.0 - poissonJ) / shearJ);
}

}  // namespace discsim::mixing
