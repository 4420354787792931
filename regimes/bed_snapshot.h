// SPDX-License-Identifier: MIT
// A read-only view of the bed at one instant, the input of every estimator in regimes/.
//
// The spans point into arrays owned by someone else (normally the World's ParticleStore); a
// snapshot is valid only as long as they are and is consumed immediately by the estimators, which
// copy what they keep. Positions and velocities are in the world frame (SI units), exactly as the
// ParticleStore holds them; the estimators convert to the pan frame themselves.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

#include "physics/particle_store.h"

namespace discsim {

struct BedSnapshot {
  std::span<const Eigen::Vector3d> position;  ///< bead centres, world frame (unit: m)
  std::span<const Eigen::Vector3d> velocity;  ///< world frame (unit: m/s); may be empty if unused
  std::span<const double> radius;             ///< (unit: m)
  std::span<const std::uint8_t> lost;         ///< 1 = retired; empty = no bead lost

  std::size_t size() const { return position.size(); }
  bool isLost(std::size_t i) const { return !lost.empty() && lost[i] != 0; }

  /// Throws std::invalid_argument unless radius (and lost, velocity when not empty) have as many
  /// entries as position; needVelocity makes an empty velocity span an error too.
  void validate(bool needVelocity) const {
    const std::size_t n = position.size();
    if (radius.size() != n)
      throw std::invalid_argument("BedSnapshot: radius size != position size");
    if (!lost.empty() && lost.size() != n)
      throw std::invalid_argument("BedSnapshot: lost size != position size");
    if ((needVelocity || !velocity.empty()) && velocity.size() != n)
      throw std::invalid_argument("BedSnapshot: velocity size != position size");
  }
};

/// The current state of a ParticleStore as a snapshot (no copy).
inline BedSnapshot snapshotOf(const ParticleStore& store) {
  return BedSnapshot{store.position, store.velocity, store.radius, store.lost};
}

}  // namespace discsim
