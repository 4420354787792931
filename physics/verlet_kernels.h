// SPDX-License-Identifier: MIT
// The two half-steps of velocity Verlet over a range of beads, written over plain arrays so that
// the compiler vectorises them (built for SSE2, AVX2 and AVX-512, picked at run time). Each is
// the per-bead update of World::integrateFirstHalf / finishBeads, operation for
// operation, so the results are bit-identical to the scalar loops they replace:
//
//   first half:  v += (dt/2) F/m,  x += dt v,  w += (dt/2) T/I,  edem rolling budget on w
//   second half: v += (dt/2) F/m,  w += (dt/2) T/I,  edem rolling budget on w; then each bead's
//                kinetic energy (m |v|^2 + I |w|^2) / 2, its m g.x and its kinetic energy over m
//                (World's energy sums), in the vector loop rather than a scalar one after it
//
// (fixed beads, 1/m = 0, and rotation-locked ones, 1/I = 0, keep their zero velocities). The
// edem budget (rolling_friction.h, applyEdemBudget) takes b (dt/2) / I off |w|, stopping at zero.
// Vectors are the x, y, z triplets of std::vector<Eigen::Vector3d> storage (3 doubles per bead);
// the sums are read from ParticleStore::Load's 8 doubles a bead.
#pragma once

#include <cstddef>
#include <cstdint>

namespace discsim::verlet {

struct BeadArrays {
  double* position;         ///< (N x 3) (unit: m)
  double* velocity;         ///< (N x 3) (unit: m/s)
  double* angularVelocity;  ///< (N x 3) (unit: rad/s)
  /// (N x 8) each bead's sums (ParticleStore::Load): the force at 8 i (unit: N), the torque at
  /// 8 i + 3 (unit: N m), the edem rolling torque magnitude at 8 i + 6 (unit: N m)
  const double* load;
  const double* invMass;          ///< (N) (unit: 1/kg)
  const double* invInertia;       ///< (N) (unit: 1/(kg m^2))
  const double* positionAtBuild;  ///< (N x 3) positions at the last neighbour-list build (unit: m)
  const double* mass;             ///< (N) (unit: kg)
  const double* inertia;          ///< (N) (unit: kg m^2)
};

/// Per-bead energy terms of the second half-step, for beads [begin, end) at [i - begin]. Every
/// bead gets them, lost ones too (their values are not meaningful and are not used).
struct BeadEnergies {
  double* kinetic;     ///< (m |v|^2 + I |w|^2) / 2 (unit: J)
  double* gravityDot;  ///< m g.x: the potential energy is minus its sum (unit: J)
  double* specific;    ///< kinetic / m (unit: J/kg)
};

/// The pan's shape for the "still inside" test (DiscGeometry::contains).
struct PanBounds {
  double origin[3];            ///< centre of the base (unit: m)
  double e1[3], e2[3], e3[3];  ///< pan frame axes (unit vectors)
  double heightLimit;          ///< depth + 2 R (unit: m)
  double outerRadius2;         ///< (R + 2 lip radius)^2 (unit: m^2)
};

/// First half-step for beads [begin, end); displacement2[i - begin] receives |x - x_build|^2
/// (unit: m^2) and speed2[i - begin] |v|^2 of the velocity the bead drifted with, so that the
/// step moved it by dt |v| (unit: m^2/s^2).
void firstHalf(const BeadArrays& a, std::size_t begin, std::size_t end, double dt, bool edem,
               double* displacement2, double* speed2);

/// Second half-step for beads [begin, end) that are not lost; status[i] receives 0, or 1 when
/// the bead's state is no longer finite, or 2 when a moving bead has left the pan (pan may be
/// null: no pan). Lost beads are left alone with status 0. `energies` receives each bead's terms
/// after the step, computed as World's scalar sums did (the same operations, so the same bits),
/// with `gravity` (unit: m/s^2).
void secondHalf(const BeadArrays& a, const std::uint8_t* lost, const PanBounds* pan,
                std::size_t begin, std::size_t end, double dt, bool edem, std::uint8_t* status,
                const double gravity[3], const BeadEnergies& energies);

}  // namespace discsim::verlet
