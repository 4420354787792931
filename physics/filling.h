// SPDX-License-Identifier: MIT
// Filling the pan: bead count from the filling degree, and insertion without overlap.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "physics/disc_geometry.h"

namespace discsim {

/// N = FD (pi D^2 L / 4) phi / (pi d^3 / 6): the filling degree FD (fraction, not %) as bulk bed
/// volume over the pan's inner volume, with bulk solid fraction phi (rotating-disc study s. 1).
long beadsForFillDegree(double fillFraction, const DiscSpec& disc, double solidFraction,
                        double beadDiameter);

/// N bead centres inside the pan, none overlapping each other or the walls: the sites of a
/// cubic lattice of spacing d (1 + gap) in the pan frame, the lowest N (in world z), numbered
/// along a Z-order curve of the lattice (neighbours close in index), each
/// jittered by less than gap d / 2 (deterministic for a given seed). Throws std::invalid_argument
/// if the pan cannot hold N beads that way.
std::vector<Eigen::Vector3d> fillPan(const DiscGeometry& disc, long count, double beadRadius,
                                     double gap, std::uint64_t seed);

}  // namespace discsim
