// SPDX-License-Identifier: MIT
#include "physics/time_step.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "contact_model/mixing.h"

namespace discsim {

double rayleighTime(const Material& m, double radius) {
  return std::numbers::pi * radius * std::sqrt(m.density / m.shearModulus) /
         (0.1631 * m.poissonRatio + 0.8766);
}

double hertzMaxOverlap(double effectiveYoungs, double effectiveRadius, double effectiveMass,
                       double speed) {
  return std::pow(
      15.0 * effectiveMass * speed * speed / (16.0 * effectiveYoungs * std::sqrt(effectiveRadius)),
      0.4);
}

double hertzContactTime(double effectiveYoungs, double effectiveRadius, double effectiveMass,
                        double speed) {
  return 2.943 * hertzMaxOverlap(effectiveYoungs, effectiveRadius, effectiveMass, speed) / speed;
}

TimeStepCheck checkTimeStep(const MaterialSet& ms, double radius, double impactSpeed,
                            double timeStep) {
  TimeStepCheck c;
  c.timeStep = timeStep;
  c.rayleighLimit = 0.2 * rayleighTime(ms.particle, radius);
  const Material& p = ms.particle;
  const double mass = p.density * (4.0 / 3.0) * std::numbers::pi * radius * radius * radius;
  const double ePP =
      mixing::effectiveYoungs(p.youngsModulus(), p.poissonRatio, p.youngsModulus(), p.poissonRatio);
  const double ePW = mixing::effectiveYoungs(p.youngsModulus(), p.poissonRatio,
                                             ms.wall.youngsModulus(), ms.wall.poissonRatio);
  const double tPP = hertzContactTime(ePP, 0.5 * radius, 0.5 * mass, impactSpeed);
  const double tPW = hertzContactTime(ePW, radius, mass, impactSpeed);
  c.contactTime = std::min(tPP, tPW);
  c.contactLimit = c.contactTime / 20.0;
  c.ok = timeStep > 0.0 && timeStep <= c.rayleighLimit && timeStep <= c.contactLimit;
  char buffer[320];
  std::snprintf(buffer, sizeof buffer,
                "dt = %.3g s; 20%% of Rayleigh time = %.3g s (dt = %.1f%% of T_R); Hertz contact "
                "time at %.2g m/s = %.3g s (%.1f steps per contact, need >= 20)",
                timeStep, c.rayleighLimit, 100.0 * timeStep / (5.0 * c.rayleighLimit), impactSpeed,
                c.contactTime, c.contactTime / timeStep);
  c.message = buffer;
  return c;
}

}  // namespace discsim
