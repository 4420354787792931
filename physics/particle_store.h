// SPDX-License-Identifier: MIT
// Per-particle state, structure of arrays, double precision (SI units).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace discsim {

struct ParticleStore {
  // Hot arrays, used every step.
  std::vector<Eigen::Vector3d> position;         ///< centre (unit: m)                 (N x 3)
  std::vector<Eigen::Vector3d> velocity;         ///< (unit: m/s)                      (N x 3)
  std::vector<Eigen::Vector3d> angularVelocity;  ///< (unit: rad/s)                    (N x 3)
  std::vector<Eigen::Vector3d> force;            ///< total force (unit: N)            (N x 3)
  std::vector<Eigen::Vector3d> torque;           ///< total torque (unit: N m)         (N x 3)
  std::vector<double> radius;                    ///< (unit: m)                        (N x 1)
  std::vector<double> mass;                      ///< (unit: kg)                       (N x 1)
  std::vector<double> invMass;                   ///< 1/m, 0 = fixed (unit: 1/kg)      (N x 1)
  std::vector<double> inertia;                   ///< (2/5) m R^2 (unit: kg m^2)       (N x 1)
  std::vector<double> invInertia;                ///< 1/I, 0 = rotation locked         (N x 1)
  std::vector<double> rollingBudget;  ///< edem rolling torque magnitude (unit: N m)   (N x 1)
  // Cold arrays.
  std::vector<std::uint8_t> lost;  ///< 1 once the bead has left the pan and was retired (N x 1)
  /// The bead's number: its index when it was added. World may re-sort the arrays so that beads
  /// close in space sit close in memory (WorldSettings::reorderInterval); the id goes with the
  /// bead, so outputs that follow beads in time use it.                                (N x 1)
  std::vector<int> id;

  std::size_t size() const { return position.size(); }

  /// Room for n beads in every array, so that adding them one by one leaves no slack (the
  /// arrays would otherwise grow by doubling: up to twice the memory).
  void reserve(std::size_t n);
  /// Adds a solid sphere of the given radius (m) and density (kg/m^3); returns its index.
  std::size_t add(const Eigen::Vector3d& x, double r, double density,
                  const Eigen::Vector3d& v = Eigen::Vector3d::Zero());
  /// Makes particle i immovable (infinite mass and inertia), e.g. the fixed bead of a drop test.
  void fix(std::size_t i);
  /// Blocks the rotation of particle i (infinite inertia), e.g. the sliding block of an incline
  /// test.
  void lockRotation(std::size_t i);
  /// Re-sorts every array: the bead at index oldOfNew[k] moves to index k (a permutation).
  void permute(const std::vector<int>& oldOfNew);
  /// The index of each bead id: indexOfId()[id[i]] == i.
  std::vector<int> indexOfId() const;
};

/// FNV-1a over the raw bytes of the beads' positions, velocities and angular velocities: equal
/// hashes mean bit-identical trajectories (across thread counts, builds or code changes).
std::uint64_t stateHash(const ParticleStore& p);

}  // namespace discsim
