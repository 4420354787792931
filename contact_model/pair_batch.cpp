// SPDX-License-Identifier: MIT
#include "contact_model/pair_batch.h"

#include <cmath>

#include "contact_model/cpu_dispatch.h"

namespace discsim {

namespace {

// Every expression below mirrors one of evaluateContact (contact_law.h) and its sub-models,
// operation for operation: Eigen's 3-vector dot product and squared norm sum as
// (x0 y0 + x1 y1) + x2 y2, and its cross product is the textbook one.
template <rolling::Model kRolling, bool kWall>
[[gnu::always_inline]] inline void evaluateLanes(const PairParams& p, double dt, PairBatch& b) {
  const double fourThirdsE = (4.0 / 3.0) * p.effectiveYoungs;
  const double twoE = 2.0 * p.effectiveYoungs;
  const double eightG = 8.0 * p.effectiveShear;
  static constexpr double kTwoSqrtFiveSixths = 1.8257418583505538;  // as viscous_damping.h
  const double dampingFactor = -kTwoSqrtFiveSixths * p.beta;
  const double muS = p.staticFriction, muR = p.rollingFriction;
  const double ratio = p.tangentialDampingRatio;
  const int count = b.count;
  for (int l = 0; l < count; ++l) {
    double nx, ny, nz, overlap, armI, armJ, effectiveRadius, effectiveMass, vx, vy, vz;
    if constexpr (kWall) {
      // Given by the caller (World::wallContact).
      nx = b.nx[l], ny = b.ny[l], nz = b.nz[l];
      overlap = b.overlap[l];
      armI = b.armI[l], armJ = 0.0;
      effectiveRadius = b.effectiveRadius[l];
      effectiveMass = b.effectiveMass[l];
      vx = b.vrx[l], vy = b.vry[l], vz = b.vrz[l];
    } else {
      // Geometry (World::computeForces).
      const double dist2 = (b.dx[l] * b.dx[l] + b.dy[l] * b.dy[l]) + b.dz[l] * b.dz[l];
      const double dist = std::sqrt(dist2);
      const double inv = 1.0 / dist;
      nx = b.dx[l] * inv, ny = b.dy[l] * inv, nz = b.dz[l] * inv;
      const double ri = b.radiusI[l], rj = b.radiusJ[l];
      overlap = (ri + rj) - dist;
      armI = ri - 0.5 * overlap, armJ = rj - 0.5 * overlap;
      effectiveRadius = ri * rj / (ri + rj);  // mixing::effectiveRadius
      effectiveMass = 1.0 / b.invMassSum[l];  // mixing::effectiveMass
      // v_rel = (v_i - a_i w_i x n) - (v_j + a_j w_j x n)
      const double cix = b.wiy[l] * nz - b.wiz[l] * ny, ciy = b.wiz[l] * nx - b.wix[l] * nz,
                   ciz = b.wix[l] * ny - b.wiy[l] * nx;
      const double cjx = b.wjy[l] * nz - b.wjz[l] * ny, cjy = b.wjz[l] * nx - b.wjx[l] * nz,
                   cjz = b.wjx[l] * ny - b.wjy[l] * nx;
      vx = (b.vix[l] - armI * cix) - (b.vjx[l] + armJ * cjx);
      vy = (b.viy[l] - armI * ciy) - (b.vjy[l] + armJ * cjy);
      vz = (b.viz[l] - armI * ciz) - (b.vjz[l] + armJ * cjz);
    }

    // Normal (hertz_normal.h, viscous_damping.h).
    const double contactRadius = std::sqrt(effectiveRadius * overlap);
    const double hertzForce = fourThirdsE * contactRadius * overlap;
    const double normalStiffness = twoE * contactRadius;
    const double vn = (vx * nx + vy * ny) + vz * nz;
    const double cn = dampingFactor * std::sqrt(normalStiffness * effectiveMass);
    const double fnTotal = hertzForce - cn * vn;
    const double fn = 0.0 < fnTotal ? fnTotal : 0.0;  // std::max(0.0, fnTotal)

    // Tangential (mindlin_tangential.h): rotate the spring into the tangent plane, add v_t dt,
    // F_t = -S_t xi - c_t v_t, Coulomb limit.
    const double vtx = vx - vn * nx, vty = vy - vn * ny, vtz = vz - vn * nz;
    const double st = eightG * contactRadius;
    const double ct = cn * ratio;
    double sx = b.sx[l], sy = b.sy[l], sz = b.sz[l];
    const double old2 = (sx * sx + sy * sy) + sz * sz;
    const double sn = (sx * nx + sy * ny) + sz * nz;
    const double px = sx - sn * nx, py = sy - sn * ny, pz = sz - sn * nz;
    const double new2 = (px * px + py * py) + pz * pz;
    const double rescale = std::sqrt(old2 / new2);
    const bool untouched = old2 == 0.0, scaled = new2 > 0.0;
    sx = untouched ? sx : (scaled ? px * rescale : px);
    sy = untouched ? sy : (scaled ? py * rescale : py);
    sz = untouched ? sz : (scaled ? pz * rescale : pz);
    sx = sx + vtx * dt;
    sy = sy + vty * dt;
    sz = sz + vtz * dt;
    double ftx = -st * sx - ct * vtx, fty = -st * sy - ct * vty, ftz = -st * sz - ct * vtz;
    const double f2 = (ftx * ftx + fty * fty) + ftz * ftz;
    const double limit = muS * fn;
    const bool sliding = f2 > limit * limit;
    const double cut = limit / std::sqrt(f2);
    const double cx = ftx * cut, cy = fty * cut, cz = ftz * cut;
    const bool springy = st > 0.0;
    const double hx = -cx / st, hy = -cy / st, hz = -cz / st;
    b.sx[l] = sliding ? (springy ? hx : 0.0) : sx;
    b.sy[l] = sliding ? (springy ? hy : 0.0) : sy;
    b.sz[l] = sliding ? (springy ? hz : 0.0) : sz;
    ftx = sliding ? cx : ftx;
    fty = sliding ? cy : fty;
    ftz = sliding ? cz : ftz;

    // Force and torques (contact_law.h).
    const double fx = fnTotal * nx + ftx, fy = fnTotal * ny + fty, fz = fnTotal * nz + ftz;
    const double mx = ny * ftz - nz * fty, my = nz * ftx - nx * ftz, mz = nx * fty - ny * ftx;
    double tix = -armI * mx, tiy = -armI * my, tiz = -armI * mz;
    double tjx = -armJ * mx, tjy = -armJ * my, tjz = -armJ * mz;
    double budgetI = 0.0, budgetJ = 0.0;

    // Rolling friction (rolling_friction.h).
    if constexpr (kRolling == rolling::Model::Edem) {
      budgetI = muR * hertzForce * armI;
      budgetJ = muR * hertzForce * armJ;
    } else {
      const double ux = b.wix[l] - b.wjx[l], uy = b.wiy[l] - b.wjy[l], uz = b.wiz[l] - b.wjz[l];
      const double un = (ux * nx + uy * ny) + uz * nz;
      const double wrx = ux - un * nx, wry = uy - un * ny, wrz = uz - un * nz;
      double rx, ry, rz;
      if constexpr (kRolling == rolling::Model::Cdt) {
        const double speed = std::sqrt((wrx * wrx + wry * wry) + wrz * wrz);
        double magnitude = muR * hertzForce * effectiveRadius;
        const double stop = speed / (dt * b.invInertiaSum[l]);
        magnitude = b.invInertiaSum[l] > 0.0 && stop < magnitude ? stop : magnitude;
        const double factor = -magnitude / speed;
        const bool turning = speed != 0.0;
        rx = turning ? factor * wrx : 0.0;
        ry = turning ? factor * wry : 0.0;
        rz = turning ? factor * wrz : 0.0;
      } else {
        double qx = b.qx[l], qy = b.qy[l], qz = b.qz[l];
        const double qn = (qx * nx + qy * ny) + qz * nz;
        qx = qx - qn * nx;
        qy = qy - qn * ny;
        qz = qz - qn * nz;
        const double kr = st * effectiveRadius * effectiveRadius;
        const double krdt = kr * dt;
        qx = qx - krdt * wrx;
        qy = qy - krdt * wry;
        qz = qz - krdt * wrz;
        const double rollLimit = muR * hertzForce * effectiveRadius;
        const double m = std::sqrt((qx * qx + qy * qy) + qz * qz);
        const double shrink = rollLimit / m;
        const bool over = m > rollLimit;
        qx = over ? qx * shrink : qx;
        qy = over ? qy * shrink : qy;
        qz = over ? qz * shrink : qz;
        b.qx[l] = qx;
        b.qy[l] = qy;
        b.qz[l] = qz;
        rx = qx;
        ry = qy;
        rz = qz;
      }
      tix = tix + rx;
      tiy = tiy + ry;
      tiz = tiz + rz;
      tjx = tjx - rx;
      tjy = tjy - ry;
      tjz = tjz - rz;
    }

    if constexpr (!kWall) {
      b.nx[l] = nx;
      b.ny[l] = ny;
      b.nz[l] = nz;
      b.overlap[l] = overlap;
      b.armI[l] = armI;
      b.effectiveRadius[l] = effectiveRadius;
    }
    b.fx[l] = fx;
    b.fy[l] = fy;
    b.fz[l] = fz;
    b.tix[l] = tix;
    b.tiy[l] = tiy;
    b.tiz[l] = tiz;
    b.tjx[l] = tjx;
    b.tjy[l] = tjy;
    b.tjz[l] = tjz;
    b.budgetI[l] = budgetI;
    b.budgetJ[l] = budgetJ;
    b.force2[l] = (fx * fx + fy * fy) + fz * fz;
  }
}

}  // namespace

// One body per rolling model, each built for every CPU level (cpu_dispatch.h).

namespace {
template <bool kWall>
DISCSIM_CLONES void evaluateEdem(const PairParams& p, double dt, PairBatch& b) {
  evaluateLanes<rolling::Model::Edem, kWall>(p, dt, b);
}
template <bool kWall>
DISCSIM_CLONES void evaluateCdt(const PairParams& p, double dt, PairBatch& b) {
  evaluateLanes<rolling::Model::Cdt, kWall>(p, dt, b);
}
template <bool kWall>
DISCSIM_CLONES void evaluateEpsd2(const PairParams& p, double dt, PairBatch& b) {
  evaluateLanes<rolling::Model::Epsd2, kWall>(p, dt, b);
}

template <bool kWall>
void evaluate(const PairParams& params, double dt, rolling::Model model, PairBatch& batch) {
  switch (model) {
    case rolling::Model::Edem:
      evaluateEdem<kWall>(params, dt, batch);
      break;
    case rolling::Model::Cdt:
      evaluateCdt<kWall>(params, dt, batch);
      break;
    case rolling::Model::Epsd2:
      evaluateEpsd2<kWall>(params, dt, batch);
      break;
  }
}
}  // namespace

void evaluatePairBatch(const PairParams& params, double dt, rolling::Model model,
                       PairBatch& batch) {
  evaluate<false>(params, dt, model, batch);
}

void evaluateWallBatch(const PairParams& params, double dt, rolling::Model model,
                       PairBatch& batch) {
  evaluate<true>(params, dt, model, batch);
}

}  // namespace discsim
