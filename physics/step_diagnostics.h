// SPDX-License-Identifier: MIT
// What each step reports: numerical health, energy, contacts and where the time went.
#pragma once

#include <Eigen/Core>

namespace discsim {

struct StepDiagnostics {
  long step = 0;      ///< steps taken
  double time = 0.0;  ///< simulated time (unit: s)
  // Health.
  double maxOverlapRatio = 0.0;      ///< largest overlap / diameter this step (pp and pw)
  double maxOverlapRatioEver = 0.0;  ///< largest since the start
  int beadsLost = 0;                 ///< beads that left the pan (retired), total
  int nonFinite = 0;                 ///< beads whose state became NaN or infinite, total
  // Energy (unit: J).
  double kineticEnergy = 0.0;    ///< translational + rotational
  double potentialEnergy = 0.0;  ///< gravitational, -sum m g . x
  /// Largest kinetic energy per unit mass of an active bead (unit: J/kg) and its index (-1 =
  /// none): the per-bead energy guard reads it instead of scanning the beads.
  double maxSpecificKinetic = 0.0;
  long maxSpecificKineticBead = -1;
  double activeMass = 0.0;     ///< mass of the beads not retired (unit: kg)
  double elasticEnergy = 0.0;  ///< Hertz + tangential springs (only if tracked)
  // Contacts this step.
  int contactsPP = 0;       ///< particle-particle contacts
  int contactsPW = 0;       ///< particle-wall contacts
  double maxForcePP = 0.0;  ///< largest pp contact force magnitude (unit: N)
  Eigen::Vector3d maxForcePPPoint = Eigen::Vector3d::Zero();  ///< its contact point (unit: m)
  double maxForcePW = 0.0;  ///< largest pw contact force magnitude (unit: N)
  // Neighbour list.
  long listBuilds = 0;                 ///< Verlet list rebuilds
  long reorders = 0;                   ///< spatial re-sorts of the bead arrays
  double candidatePairsPerBead = 0.0;  ///< pairs in the Verlet list / beads
  double cachePairsPerBead = 0.0;      ///< bead pairs in Bullet's pair cache / beads
  // Wall-clock time per stage (unit: s, cumulative).
  double broadphaseSeconds = 0.0;
  double forceSeconds = 0.0;
  double integrationSeconds = 0.0;

  double totalEnergy() const { return kineticEnergy + potentialEnergy + elasticEnergy; }
};

}  // namespace discsim
