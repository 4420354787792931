// SPDX-License-Identifier: MIT
// Time-step limits of a Hertzian DEM run.
//
//   Rayleigh time   T_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766)   (Li, Xu & Thornton 2005;
//                   the study's dt is quoted against 20 % of it)
//   Hertz contact   t_c = 2.943 delta_max / v,  delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5)
//                   (Johnson 1985 section 11.4; Chung & Ooi 2011)
#pragma once

#include <string>

#include "contact_model/materials.h"

namespace discsim {

double rayleighTime(const Material& m, double radius);
double hertzContactTime(double effectiveYoungs, double effectiveRadius, double effectiveMass,
                        double speed);
double hertzMaxOverlap(double effectiveYoungs, double effectiveRadius, double effectiveMass,
                       double speed);

struct TimeStepCheck {
  double timeStep = 0.0;       ///< dt (unit: s)
  double rayleighLimit = 0.0;  ///< 0.2 T_R (unit: s)
  double contactTime = 0.0;    ///< shortest Hertz contact time at the impact speed (unit: s)
  double contactLimit = 0.0;   ///< t_c / 20 (unit: s)
  bool ok = true;
  std::string message;  ///< human-readable summary
};

/// Checks dt against 20 % of the Rayleigh time and against 1/20 of the shortest Hertz contact
/// time (pp and pw) at impactSpeed (m/s), for beads of the given radius (m).
TimeStepCheck checkTimeStep(const MaterialSet& materials, double radius, double impactSpeed,
                            double timeStep);

}  // namespace discsim
