// SPDX-License-Identifier: MIT
// A disc case in SI units and the study's protocol steps that build on World: fill the pan
// without overlap, settle the bed with the pan at rest, then spin it.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>

#include "physics/world.h"

namespace discsim {

struct DiscCase {
  DiscSpec disc;                          ///< pan geometry, inclination (rad)
  double fillFraction = 0.05;             ///< FD as a fraction of the pan volume (0.05 = 5 %)
  double solidFraction = 0.60;            ///< bulk solid fraction phi of the bed
  double beadDiameter = 6.35e-3;          ///< (unit: m)
  double spinSpeed = 2.0943951023931953;  ///< Omega after settling (unit: rad/s); 20 rpm
  MaterialSet materials = studyMeasuredSet();
  /// dt, gravity, skin, rolling model; the beads are re-sorted in space every 16 list builds
  WorldSettings world = [] {
    WorldSettings s;
    s.reorderInterval = 16;
    return s;
  }();
  double insertionGap = 0.10;             ///< lattice spacing d (1 + gap) at insertion
  std::uint64_t seed = 1;                 ///< insertion jitter
  double maxSettleTime = 2.0;             ///< cap on the settling phase (unit: s)
  double minSettleTime = 0.0;             ///< settle at least this long (unit: s)
  double settledKineticPerBead = 1.0e-8;  ///< settled when KE / N below this (unit: J)
};

/// A world holding the pan and N = beadsForFillDegree(...) beads placed without overlap.
std::unique_ptr<World> makeDiscWorld(const DiscCase& c);

/// Steps with the pan at rest until KE per bead stays below the threshold over 0.05 s (and at
/// least minSettleTime has passed) or the cap is reached; returns the settling time (s), a whole
/// number of steps: the cap and the minimum are rounded to whole steps and met exactly (the last
/// window is cut short to end at the cap).
/// progress(t) is called every ~0.05 s, between whole steps; afterStep after every step (e.g. a
/// health check; it may throw to stop the settling), between fused steps (World::advanceSteps):
/// it may read the diagnostics, while the beads are half a step ahead (World::halfStepAhead).
double settleBed(World& world, const DiscCase& c,
                 const std::function<void(const World&)>& progress = {},
                 const std::function<void(const World&)>& afterStep = {});

}  // namespace discsim
