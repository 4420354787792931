// SPDX-License-Identifier: MIT
// Virtual versions of the rotating-disc study's parameter measurements (study section 4):
//   drop test     - a bead released 50 mm above a plate (pw) or above a fixed bead (pp);
//                   e = V1 / V0 from the speeds at the first touch and at separation;
//   incline test  - a bead whose rotation is blocked rests on a plate that is tilted slowly;
//                   mu_s = tan(Phi) at the onset of sliding (a free sphere would roll first);
//                   the tilt is applied by turning gravity in the plate frame, which is the same
//                   quasi-static load without the plate's own rotation;
//   roll test     - a bead released at rest at height h0 on a ramp rolls onto a flat plate and
//                   stops; mu_R = h0 / D_r with D_r the horizontal distance from release to rest
//                   (rolling friction acts on the ramp too, and on a ramp of angle a it
//                   dissipates mu_R m g cos(a) per unit length, i.e. mu_R m g per unit of
//                   horizontal run, so the horizontal distance is the one that recovers mu_R).
// pp versions use a plate of the bead material with the pp parameter set.
#pragma once

#include "contact_model/materials.h"
#include "contact_model/rolling_friction.h"

namespace discsim {

struct CalibrationSettings {
  double timeStep = 4.0e-5;  ///< (unit: s)
  rolling::Model rollingModel = rolling::Model::Edem;
  double beadRadius = 3.175e-3;   ///< (unit: m)
  bool particleParticle = false;  ///< pp (glass counterpart) instead of pw (wall plate)
};

struct DropResult {
  double impactSpeed = 0.0;   ///< V0 (unit: m/s)
  double reboundSpeed = 0.0;  ///< V1 (unit: m/s)
  double restitution = 0.0;   ///< V1 / V0
};
/// Drop from `height` (m, gap between the bead and the target).
DropResult dropTest(const MaterialSet& materials, const CalibrationSettings& settings,
                    double height = 0.05);

struct InclineResult {
  double slideAngle = 0.0;      ///< Phi at the onset of sliding (unit: rad)
  double staticFriction = 0.0;  ///< tan(Phi)
};
/// Tilts at `tiltRate` (rad/s) until the bead slides (speed above 1 mm/s).
InclineResult inclineTest(const MaterialSet& materials, const CalibrationSettings& settings,
                          double tiltRate = 0.05);

struct RollResult {
  double releaseHeight = 0.0;    ///< h0 (unit: m)
  double distance = 0.0;         ///< D_r, horizontal (unit: m)
  double rollingFriction = 0.0;  ///< h0 / D_r
  double time = 0.0;             ///< until rest (unit: s)
};
/// Ramp of angle `rampAngle` (rad) from which the bead starts at rest with its lowest point
/// `releaseHeight` (m) above the flat plate.
RollResult rollTest(const MaterialSet& materials, const CalibrationSettings& settings,
                    double releaseHeight = 0.01, double rampAngle = 0.0872664626);

}  // namespace discsim
