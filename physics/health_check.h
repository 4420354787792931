// SPDX-License-Identifier: MIT
// Numerical guards of a run: called after every step, they stop a run whose state has become
// garbage before it writes a summary that looks like a result.
//
// Events (the first one found is reported):
//   NonFinite     a bead's position, velocity or angular velocity became NaN or infinite (World
//                 retires it and counts it in StepDiagnostics::nonFinite).
//   Escaped       a bead left the pan through a wall rather than over the lip: World retired it
//                 (StepDiagnostics::beadsLost, DiscGeometry::contains) with its centre on the far
//                 side of the base plane (pan z < 0: it passed through the base, its overlap was
//                 above its radius), or outside the rim's outer face while more than a radius
//                 below the lip (pan z < L - r: it went through the rim). A bead retired at or
//                 above the lip spilled over it: that is the "lost" of the summary, a physical
//                 outcome, not an escape.
//   EnergyBlowUp  a bead's kinetic energy (translational + rotational) above
//                   E_b = S m (v_rim^2 + 2 g H),   S = 10,
//                 or the bed's total above the sum of E_b. v_rim = Omega R is the fastest the
//                 pan's wall moves (Omega: the larger of the current and the run's spin speed);
//                 H = L + 2D bounds the fall of a bead that is still in the pan (DiscGeometry::
//                 contains keeps beads up to L + D along the axis, the pan's own extent adds D).
//                 Physically a bead can at most be thrown at twice the wall speed (an elastic
//                 bounce off the moving wall) plus the speed of a fall through H: translational
//                 KE <= m (4 v_rim^2 + 2 g H) <= 4 m (v_rim^2 + 2 g H), rotational <= 2/5 of it
//                 (rolling), so E_b <= 5.6 m (v_rim^2 + 2 g H) for any real motion. S = 10 leaves
//                 a factor ~2 above that bound, and a real bed stays orders of magnitude below
//                 it (the bench/conditions runs report the ratio); an instability grows
//                 exponentially, so the margin costs a few steps, not a garbage run.
//   Overlap       a contact's overlap / d above maxOverlapRatio (default 0.20; the study's beads
//                 stay below 1 %, bench/conditions requires < 5 %): the contact law is far
//                 outside its range (dt too large for the stiffness or the impact speed).
//
// The report names the bead, its position and velocity, its deepest contact (partner bead or
// pan feature and overlap / d) and the time step against its stability limits
// (World::timeStepCheck). Reads the ParticleStore, the neighbour list, the pan geometry and the
// step diagnostics only; it never changes the World. Between fused steps (World::advanceSteps)
// the events are found from the step's diagnostics and the retired beads (those keep the step's
// state) as between whole steps; a report's other positions and velocities are then those of
// half a step later (World::halfStepAhead: x at t + dt, v at t + dt/2).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "physics/world.h"

namespace discsim {

struct HealthLimits {
  double energySafety = 10.0;    ///< S of the kinetic energy bound
  double maxOverlapRatio = 0.2;  ///< overlap / d
};

enum class HealthEvent { None, NonFinite, Escaped, EnergyBlowUp, Overlap };
const char* healthEventName(HealthEvent e);

struct HealthReport {
  HealthEvent event = HealthEvent::None;
  long bead = -1;                                      ///< index in the ParticleStore, -1 = none
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< (unit: m)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< (unit: m/s)
  std::string partner;        ///< deepest contact: "bead 17", "pan base", "" = none
  double overlapRatio = 0.0;  ///< its overlap / d
  std::string message;        ///< the whole diagnostic, one paragraph
  explicit operator bool() const { return event != HealthEvent::None; }
};

class HealthCheck {
 public:
  /// `spinSpeed` is the run's pan speed (unit: rad/s), for the energy bound before it spins.
  /// Beads already retired (a resumed run) count as seen.
  HealthCheck(const World& world, double spinSpeed, HealthLimits limits = {});

  /// Checks the state after a step; event None when healthy. A bead that spilled over the lip
  /// is accepted and remembered.
  HealthReport check(const World& world);

  /// E_b of one bead of mass m (unit: kg) at the current pan speed (unit: J).
  double beadEnergyBound(const World& world, double mass) const;
  /// The sum of E_b over the beads (unit: J).
  double energyBound(const World& world) const;

 private:
  HealthReport report(const World& world, HealthEvent e, long bead, const std::string& what);
  HealthReport classifyRetired(const World& world);

  HealthLimits limits_;
  double spinSpeed_;
  std::vector<std::uint8_t> seen_;  ///< lost flags already accounted for, by bead id
  int seenLost_ = 0, seenNonFinite_ = 0;
};

}  // namespace discsim
