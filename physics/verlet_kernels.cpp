// SPDX-License-Identifier: MIT
#include "physics/verlet_kernels.h"

#include <cmath>

#include "contact_model/cpu_dispatch.h"

namespace discsim::verlet {

namespace {

// Fixed beads (1/m = 0) and rotation-locked ones (1/I = 0) need no branch: their kicks are
// v + 0 F = v and w + 0 T = w (their velocities are zero and their forces finite). A per-bead
// condition applied to the x, y, z triplets would keep GCC from vectorising the loop, so the
// edem budget is applied as one scale factor per bead.

/// The factor applyEdemBudget scales w by: 1 without rolling contacts, 0 when the budget stops
/// the bead, else (|w| - b dt/2 / I) / |w|.
[[gnu::always_inline]] inline double budgetScale(double wx, double wy, double wz, double invInertia,
                                                 double budget, double half) {
  const double reduction = budget * invInertia * half;
  const double speed = std::sqrt((wx * wx + wy * wy) + wz * wz);
  const double factor = (speed - reduction) / speed;
  return reduction == 0.0 ? 1.0 : (speed <= reduction ? 0.0 : factor);
}

// The arrays never overlap: restrict parameters let the compiler vectorise without run-time
// alias checks.
template <bool kEdem>
[[gnu::always_inline]] inline void firstHalfBody(
    double* __restrict x, double* __restrict v, double* __restrict w, const double* __restrict f,
    const double* __restrict t, const double* __restrict x0, const double* __restrict invMass,
    const double* __restrict invInertia, const double* __restrict budget, double* __restrict out,
    double* __restrict speed2, std::size_t begin, std::size_t end, double dt) {
  const double half = 0.5 * dt;
  for (std::size_t i = begin; i < end; ++i) {
    const std::size_t c = 3 * i, s8 = 8 * i;  // s8: the bead's sums (f, t and budget: 8 i)
    const double k = half * invMass[i];
    const double vx = v[c] + k * f[s8], vy = v[c + 1] + k * f[s8 + 1],
                 vz = v[c + 2] + k * f[s8 + 2];
    const double px = x[c] + dt * vx, py = x[c + 1] + dt * vy, pz = x[c + 2] + dt * vz;
    v[c] = vx;
    v[c + 1] = vy;
    v[c + 2] = vz;
    x[c] = px;
    x[c + 1] = py;
    x[c + 2] = pz;
    const double dx = px - x0[c], dy = py - x0[c + 1], dz = pz - x0[c + 2];
    out[i - begin] = (dx * dx + dy * dy) + dz * dz;
    speed2[i - begin] = (vx * vx + vy * vy) + vz * vz;
    const double q = half * invInertia[i];
    const double wx = w[c] + q * t[s8], wy = w[c + 1] + q * t[s8 + 1],
                 wz = w[c + 2] + q * t[s8 + 2];
    const double s = kEdem ? budgetScale(wx, wy, wz, invInertia[i], budget[s8], half) : 1.0;
    // (+ 0.0: a stopped bead's w is +0, as setZero leaves it, never -0.)
    w[c] = wx * s + 0.0;
    w[c + 1] = wy * s + 0.0;
    w[c + 2] = wz * s + 0.0;
  }
}

/// 1 if x is finite, else 0 (NaN compares false). An unsigned, so that nine of them combine
/// with & (no short-circuit branches in the vector loop) without bool operands.
inline unsigned finite(double x) { return std::fabs(x) <= 1.7976931348623157e308 ? 1u : 0u; }

template <bool kEdem>
[[gnu::always_inline]] inline void secondHalfBody(
    const double* __restrict x, double* __restrict v, double* __restrict w,
    const double* __restrict f, const double* __restrict t, const double* __restrict invMass,
    const double* __restrict invInertia, const double* __restrict budget,
    const std::uint8_t* __restrict retired, std::uint8_t* __restrict out, const PanBounds* pan,
    const double* __restrict mass, const double* __restrict inertia, const double* gravity,
    double* __restrict kinetic, double* __restrict gravityDot, double* __restrict specific,
    std::size_t begin, std::size_t end, double dt) {
  const double half = 0.5 * dt;
  const bool hasPan = pan != nullptr;
  const PanBounds bounds = hasPan ? *pan : PanBounds{};
  const double gx = gravity[0], gy = gravity[1], gz = gravity[2];
  for (std::size_t i = begin; i < end; ++i) {
    const std::size_t c = 3 * i, s8 = 8 * i;  // s8: the bead's sums (f, t and budget: 8 i)
    const double k = half * invMass[i];
    const double vx = v[c] + k * f[s8], vy = v[c + 1] + k * f[s8 + 1],
                 vz = v[c + 2] + k * f[s8 + 2];
    v[c] = vx;
    v[c + 1] = vy;
    v[c + 2] = vz;
    const double q = half * invInertia[i];
    double wx = w[c] + q * t[s8], wy = w[c + 1] + q * t[s8 + 1], wz = w[c + 2] + q * t[s8 + 2];
    const double s = kEdem ? budgetScale(wx, wy, wz, invInertia[i], budget[s8], half) : 1.0;
    wx = wx * s + 0.0;
    wy = wy * s + 0.0;
    wz = wz * s + 0.0;
    w[c] = wx;
    w[c + 1] = wy;
    w[c + 2] = wz;
    const bool allFinite = (finite(x[c]) & finite(x[c + 1]) & finite(x[c + 2]) & finite(vx) &
                            finite(vy) & finite(vz) & finite(wx) & finite(wy) & finite(wz)) != 0;
    // DiscGeometry::contains: pan-frame coordinates of x.
    const double ox = x[c] - bounds.origin[0], oy = x[c + 1] - bounds.origin[1],
                 oz = x[c + 2] - bounds.origin[2];
    const double lx = (ox * bounds.e1[0] + oy * bounds.e1[1]) + oz * bounds.e1[2];
    const double ly = (ox * bounds.e2[0] + oy * bounds.e2[1]) + oz * bounds.e2[2];
    const double lz = (ox * bounds.e3[0] + oy * bounds.e3[1]) + oz * bounds.e3[2];
    const bool inside =
        (lz >= 0.0) & (lz <= bounds.heightLimit) & (lx * lx + ly * ly <= bounds.outerRadius2);
    const bool escaped = hasPan & (invMass[i] > 0.0) & !inside;
    const std::uint8_t code = !allFinite ? 1 : (escaped ? 2 : 0);
    out[i] = retired[i] == 0 ? code : 0;
    // World's energy terms, operation for operation as Eigen evaluated them there:
    // 0.5 * m * v.squaredNorm() + 0.5 * I * w.squaredNorm(), m * g.dot(x), and e / m
    // (squaredNorm and dot sum as (x + y) + z).
    const double e = 0.5 * mass[i] * ((vx * vx + vy * vy) + vz * vz) +
                     0.5 * inertia[i] * ((wx * wx + wy * wy) + wz * wz);
    kinetic[i - begin] = e;
    gravityDot[i - begin] = mass[i] * ((gx * x[c] + gy * x[c + 1]) + gz * x[c + 2]);
    specific[i - begin] = e / mass[i];
  }
}

}  // namespace

namespace {
DISCSIM_CLONES void firstHalfEdem(const BeadArrays& a, std::size_t b, std::size_t e, double dt,
                                  double* d2, double* v2) {
  firstHalfBody<true>(a.position, a.velocity, a.angularVelocity, a.load, a.load + 3,
                      a.positionAtBuild, a.invMass, a.invInertia, a.load + 6, d2, v2, b, e, dt);
}
DISCSIM_CLONES void firstHalfPlain(const BeadArrays& a, std::size_t b, std::size_t e, double dt,
                                   double* d2, double* v2) {
  firstHalfBody<false>(a.position, a.velocity, a.angularVelocity, a.load, a.load + 3,
                       a.positionAtBuild, a.invMass, a.invInertia, a.load + 6, d2, v2, b, e, dt);
}
DISCSIM_CLONES void secondHalfEdem(const BeadArrays& a, const std::uint8_t* lost,
                                   const PanBounds* pan, std::size_t b, std::size_t e, double dt,
                                   std::uint8_t* status, const double* g, const BeadEnergies& u) {
  secondHalfBody<true>(a.position, a.velocity, a.angularVelocity, a.load, a.load + 3, a.invMass,
                       a.invInertia, a.load + 6, lost, status, pan, a.mass, a.inertia, g, u.kinetic,
                       u.gravityDot, u.specific, b, e, dt);
}
DISCSIM_CLONES void secondHalfPlain(const BeadArrays& a, const std::uint8_t* lost,
                                    const PanBounds* pan, std::size_t b, std::size_t e, double dt,
                                    std::uint8_t* status, const double* g, const BeadEnergies& u) {
  secondHalfBody<false>(a.position, a.velocity, a.angularVelocity, a.load, a.load + 3, a.invMass,
                        a.invInertia, a.load + 6, lost, status, pan, a.mass, a.inertia, g,
                        u.kinetic, u.gravityDot, u.specific, b, e, dt);
}
}  // namespace

void firstHalf(const BeadArrays& a, std::size_t begin, std::size_t end, double dt, bool edem,
               double* displacement2, double* speed2) {
  if (edem)
    firstHalfEdem(a, begin, end, dt, displacement2, speed2);
  else
    firstHalfPlain(a, begin, end, dt, displacement2, speed2);
}

void secondHalf(const BeadArrays& a, const std::uint8_t* lost, const PanBounds* pan,
                std::size_t begin, std::size_t end, double dt, bool edem, std::uint8_t* status,
                const double gravity[3], const BeadEnergies& energies) {
  if (edem)
    secondHalfEdem(a, lost, pan, begin, end, dt, status, gravity, energies);
  else
    secondHalfPlain(a, lost, pan, begin, end, dt, status, gravity, energies);
}

}  // namespace discsim::verlet
