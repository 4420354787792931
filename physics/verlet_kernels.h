// SPDX-License-Identifier: MIT
// The two half-steps of velocity Verlet over a range of beads, written over plain arrays so that
// the compiler vectorises them (built for SSE2, AVX2 and AVX-512, picked at run time). Each is
// the per-bead update of World::integrateFirstHalf / integrateSecondHalf, operation for
// operation, so the results are bit-identical to the scalar loops they replace:
//
//   first half:  v += (dt/2) F/m,  x += dt v,  w += (dt/2) T/I,  edem rolling budget on w
//   second half: v += (dt/2) F/m,  w += (dt/2) T/I,  edem rolling budget on w
//
// (fixed beads, 1/m = 0, and rotation-locked ones, 1/I = 0, keep their zero velocities). The
// edem budget (rolling_friction.h, applyEdemBudget) takes b (dt/2) / I off |w|, stopping at zero.
// Vectors are the x, y, z triplets of std::vector<Eigen::Vector3d> storage (3 doubles per bead).
#pragma once

#include <cstddef>
#include <cstdint>

namespace discsim::verlet {

struct BeadArrays {
  double* position;               ///< (N x 3) (unit: m)
  double* velocity;               ///< (N x 3) (unit: m/s)
  double* angularVelocity;        ///< (N x 3) (unit: rad/s)
  const double* force;            ///< (N x 3) (unit: N)
  const double* torque;           ///< (N x 3) (unit: N m)
  const double* invMass;          ///< (N) (unit: 1/kg)
  const double* invInertia;       ///< (N) (unit: 1/(kg m^2))
  const double* rollingBudget;    ///< (N) edem rolling torque magnitude (unit: N m)
  const double* positionAtBuild;  ///< (N x 3) positions at the last neighbour-list build (unit: m)
};

/// The pan's shape for the "still inside" test (DiscGeometry::contains).
struct PanBounds {
  double origin[3];            ///< centre of the base (unit: m)
  double e1[3], e2[3], e3[3];  ///< pan frame axes (unit vectors)
  double heightLimit;          ///< depth + 2 R (unit: m)
  double outerRadius2;         ///< (R + 2 lip radius)^2 (unit: m^2)
};

/// First half-step for beads [begin, end); displacement2[i - begin] receives |x - x_build|^2
/// (unit: m^2).
void firstHalf(const BeadArrays& a, std::size_t begin, std::size_t end, double dt, bool edem,
               double* displacement2);

/// Second half-step for beads [begin, end) that are not lost; status[i] receives 0, or 1 when
/// the bead's state is no longer finite, or 2 when a moving bead has left the pan (pan may be
/// null: no pan). Lost beads are left alone with status 0.
void secondHalf(const BeadArrays& a, const std::uint8_t* lost, const PanBounds* pan,
                std::size_t begin, std::size_t end, double dt, bool edem, std::uint8_t* status);

}  // namespace discsim::verlet
