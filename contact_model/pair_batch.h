// SPDX-License-Identifier: MIT
// The particle-particle contact law of contact_law.h (evaluateContact) over a batch of contacts
// held as structure of arrays, so that the compiler evaluates several contacts per instruction
// (2 doubles with SSE2, 4 with AVX2, 8 with AVX-512; the AVX variants are picked at run time).
//
// Same equations, same operations in the same order as evaluateContact and its sub-models, so
// each lane's result is bit-identical to the scalar law (IEEE add, multiply, divide and square
// root are exactly rounded, and the build disables contraction into fused multiply-adds):
//
//   d = x_i - x_j, |d| < r_i + r_j:   n = d / |d|, delta = r_i + r_j - |d|,
//   a_i = r_i - delta/2, a_j = r_j - delta/2, R* = r_i r_j / (r_i + r_j), m* = 1/(1/m_i + 1/m_j)
//   v_rel = (v_i - a_i w_i x n) - (v_j + a_j w_j x n)
//   then hertz_normal.h, viscous_damping.h, mindlin_tangential.h and rolling_friction.h.
//
// The conditionals of the scalar law (Coulomb sliding, the rolling limits) become selects: each
// lane computes both branches and keeps the one the scalar code would have taken.
#pragma once

#include "contact_model/contact_law.h"
#include "contact_model/rolling_friction.h"

namespace discsim {

/// Up to kLanes contacts in structure-of-arrays form. Inputs are gathered by the caller;
/// evaluatePairBatch / evaluateWallBatch fill the outputs and advance the histories in place.
struct alignas(64) PairBatch {
  static constexpr int kLanes = 64;
  int count = 0;
  // Inputs.
  double dx[kLanes], dy[kLanes], dz[kLanes];     ///< x_i - x_j (unit: m)
  double radiusI[kLanes], radiusJ[kLanes];       ///< (unit: m)
  double invMassSum[kLanes];                     ///< 1/m_i + 1/m_j (unit: 1/kg), > 0
  double invInertiaSum[kLanes];                  ///< 1/I_i + 1/I_j (unit: 1/(kg m^2))
  double vix[kLanes], viy[kLanes], viz[kLanes];  ///< v_i (unit: m/s)
  double vjx[kLanes], vjy[kLanes], vjz[kLanes];  ///< v_j (unit: m/s)
  double wix[kLanes], wiy[kLanes], wiz[kLanes];  ///< omega_i (unit: rad/s)
  double wjx[kLanes], wjy[kLanes], wjz[kLanes];  ///< omega_j (unit: rad/s)
  // Wall contacts only: the geometry and kinematics World::wallContact computes (with nx, ny, nz,
  // overlap, armI and effectiveRadius below as inputs, and radiusJ, invMassSum, v_i, v_j unused).
  double effectiveMass[kLanes];                  ///< m_i (unit: kg)
  double vrx[kLanes], vry[kLanes], vrz[kLanes];  ///< v_rel at the contact point (unit: m/s)
  // History, in and out.
  double sx[kLanes], sy[kLanes], sz[kLanes];  ///< xi, tangential spring (unit: m)
  double qx[kLanes], qy[kLanes], qz[kLanes];  ///< epsd2 spring torque (unit: N m), epsd2 only
  // Outputs.
  double nx[kLanes], ny[kLanes], nz[kLanes];     ///< unit normal from j to i
  double overlap[kLanes];                        ///< delta (unit: m)
  double armI[kLanes];                           ///< centre of i to contact point (unit: m)
  double effectiveRadius[kLanes];                ///< R* (unit: m)
  double fx[kLanes], fy[kLanes], fz[kLanes];     ///< force on i; j gets -F (unit: N)
  double tix[kLanes], tiy[kLanes], tiz[kLanes];  ///< torque on i (unit: N m)
  double tjx[kLanes], tjy[kLanes], tjz[kLanes];  ///< torque on j (unit: N m)
  double budgetI[kLanes], budgetJ[kLanes];       ///< edem rolling torque magnitudes (unit: N m)
  double force2[kLanes];                         ///< |F|^2 (unit: N^2)
};

/// Evaluates contacts [0, batch.count) of the batch with the pair parameters and time step dt
/// (unit: s) under the given rolling model.
void evaluatePairBatch(const PairParams& params, double dt, rolling::Model model, PairBatch& batch);

/// The same law for bead-wall contacts whose geometry and relative velocity are given (armJ = 0,
/// the wall's angular velocity in wjx..wjz, 1/I_i in invInertiaSum).
void evaluateWallBatch(const PairParams& params, double dt, rolling::Model model, PairBatch& batch);

}  // namespace discsim
