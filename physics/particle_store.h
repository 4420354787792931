// SPDX-License-Identifier: MIT
// Per-particle state, structure of arrays, double precision (SI units).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace discsim {

struct ParticleStore {
  // Hot arrays, used every step.
  std::vector<Eigen::Vector3d> position;         ///< centre (unit: m)                 (N x 3)
  std::vector<Eigen::Vector3d> velocity;         ///< (unit: m/s)                      (N x 3)
  std::vector<Eigen::Vector3d> angularVelocity;  ///< (unit: rad/s)                    (N x 3)
  std::vector<double> radius;                    ///< (unit: m)                        (N x 1)
  std::vector<double> mass;                      ///< (unit: kg)                       (N x 1)
  std::vector<double> invMass;                   ///< 1/m, 0 = fixed (unit: 1/kg)      (N x 1)
  std::vector<double> inertia;                   ///< (2/5) m R^2 (unit: kg m^2)       (N x 1)
  std::vector<double> invInertia;                ///< 1/I, 0 = rotation locked         (N x 1)
  /// A bead's sums over its contacts and gravity for the step, on one cache line of its own: a
  /// contact adds its share to its partner's sums (scattered through the arrays in a large bed)
  /// with one line read and written, where three arrays of 24, 24 and 8 bytes a bead took two to
  /// five (a 24-byte vector straddles two lines 3 times in 8).
  struct alignas(64) Load {
    Eigen::Vector3d force = Eigen::Vector3d::Zero();   ///< total force (unit: N)
    Eigen::Vector3d torque = Eigen::Vector3d::Zero();  ///< total torque (unit: N m)
    double rollingBudget = 0.0;  ///< edem rolling torque magnitude (unit: N m)
  };
  std::vector<Load> load;  ///< (N x 64 bytes)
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

static_assert(sizeof(ParticleStore::Load) == 64 && std::is_standard_layout_v<ParticleStore::Load>);
// The half-steps read the sums as doubles at these offsets (verlet::BeadArrays).
static_assert(offsetof(ParticleStore::Load, force) == 0 &&
              offsetof(ParticleStore::Load, torque) == 3 * sizeof(double) &&
              offsetof(ParticleStore::Load, rollingBudget) == 6 * sizeof(double));

/// FNV-1a over the raw bytes of the beads' positions, velocities and angular velocities: equal
/// hashes mean bit-identical trajectories (across thread counts, builds or code changes).
std::uint64_t stateHash(const ParticleStore& p);

}  // namespace discsim
