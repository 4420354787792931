// Small closed forms shared by the physics tests, computed from the materials independently of
// the engine (so a test compares the engine with theory, not with itself).
#pragma once

#include <cmath>
#include <numbers>

#include "contact_model/materials.h"

namespace discsim::testutil {

/// Radius of the study's glass beads, d = 6.35 mm (unit: m).
inline constexpr double kBeadRadius = 3.175e-3;

/// Mass of a solid sphere (unit: kg).
inline double sphereMass(double radius, double density) {
  return density * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
}

/// 1/E* = (1 - nu_i^2)/E_i + (1 - nu_j^2)/E_j (unit: Pa).
inline double effectiveYoungs(const Material& a, const Material& b) {
  return 1.0 / ((1.0 - a.poissonRatio * a.poissonRatio) / a.youngsModulus() +
                (1.0 - b.poissonRatio * b.poissonRatio) / b.youngsModulus());
}

/// Hertz overlap that carries a static load F: F = (4/3) E* sqrt(R*) delta^(3/2) (unit: m).
inline double hertzStaticOverlap(double load, double effectiveYoungs, double effectiveRadius) {
  return std::pow(3.0 * load / (4.0 * effectiveYoungs * std::sqrt(effectiveRadius)), 2.0 / 3.0);
}

/// Elastic Hertz force at overlap delta (unit: N).
inline double hertzForce(double delta, double effectiveYoungs, double effectiveRadius) {
  return 4.0 / 3.0 * effectiveYoungs * std::sqrt(effectiveRadius) * std::pow(delta, 1.5);
}

}  // namespace discsim::testutil
