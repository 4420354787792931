// SPDX-License-Identifier: MIT
// The vectorised pair law (contact_model/pair_batch.h) against the scalar one (evaluateContact):
// for random contacts of every kind (sticking and sliding, fresh and loaded springs, spinning and
// still beads, fixed beads) each lane must give exactly the scalar law's bits, for all three
// rolling models, whatever instruction set the dispatcher picked on this machine.
#include "contact_model/pair_batch.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

#include "contact_model/contact_law.h"
#include "contact_model/materials.h"
#include "contact_model/mixing.h"

namespace discsim {
namespace {

struct Bead {
  Eigen::Vector3d x, v, w;
  double r, invMass, invInertia;
};

struct Contact {
  Bead i, j;
  ContactHistory h;
};

/// A random touching pair with overlaps up to 4 % of the radius and a random spring history,
/// large enough in some cases for the Coulomb or rolling limits to act.
Contact randomContact(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), unit(0.0, 1.0);
  auto vec = [&](double scale) -> Eigen::Vector3d {
    return Eigen::Vector3d(u(rng), u(rng), u(rng)) * scale;
  };
  Contact c;
  const bool gentle = unit(rng) < 0.5;  // slow beads and a small spring: the contact sticks
  for (Bead* b : {&c.i, &c.j}) {
    b->r = 3.175e-3 * (0.8 + 0.4 * unit(rng));
    const double m = 2455.0 * 4.0 / 3.0 * std::numbers::pi * b->r * b->r * b->r;
    b->invMass = 1.0 / m;
    b->invInertia = 1.0 / (0.4 * m * b->r * b->r);
    b->v = vec(unit(rng) < 0.2 ? 0.0 : (gentle ? 1e-3 : 2.0));
    b->w = vec(unit(rng) < 0.2 ? 0.0 : (gentle ? 0.1 : 100.0));
  }
  if (unit(rng) < 0.1) c.j.invInertia = 0.0;  // rotation locked
  if (unit(rng) < 0.1) c.j.invMass = 0.0;     // fixed bead
  Eigen::Vector3d n = vec(1.0);
  n.normalize();
  const double overlap = 0.04 * c.i.r * unit(rng) + 1e-9;
  c.i.x = Eigen::Vector3d(0.01, -0.02, 0.03);
  c.j.x = c.i.x - (c.i.r + c.j.r - overlap) * n;
  const double k = unit(rng);
  c.h.shear = vec(k < 0.3 ? 0.0 : (gentle ? 1e-8 : 1e-4));
  c.h.rollingTorque = vec(unit(rng) < 0.3 ? 0.0 : 1e-5);
  return c;
}

/// The scalar path, exactly as World::computeForces used it before the batch kernel.
ContactOutput scalarLaw(const PairParams& pp, double dt, rolling::Model model, Contact& c) {
  const Eigen::Vector3d d = c.i.x - c.j.x;
  const double dist = std::sqrt(d.squaredNorm());
  const Eigen::Vector3d normal = d * (1.0 / dist);
  const double overlap = c.i.r + c.j.r - dist;
  const double armI = c.i.r - 0.5 * overlap, armJ = c.j.r - 0.5 * overlap;
  const ContactGeometry g{
      normal, overlap, mixing::effectiveRadius(c.i.r, c.j.r), 1.0 / (c.i.invMass + c.j.invMass),
      armI,   armJ};
  const Eigen::Vector3d vrel =
      (c.i.v - armI * c.i.w.cross(normal)) - (c.j.v + armJ * c.j.w.cross(normal));
  const ContactKinematics k{vrel, c.i.w, c.j.w, c.i.invInertia + c.j.invInertia};
  switch (model) {
    case rolling::Model::Edem:
      return evaluateContact<rolling::Model::Edem>(pp, g, k, dt, c.h);
    case rolling::Model::Cdt:
      return evaluateContact<rolling::Model::Cdt>(pp, g, k, dt, c.h);
    case rolling::Model::Epsd2:
      break;
  }
  return evaluateContact<rolling::Model::Epsd2>(pp, g, k, dt, c.h);
}

TEST(PairBatch, EveryLaneEqualsTheScalarLawBitForBit) {
  MaterialSet m;
  const PairParams pp = makePairParams(m.particle, m.particle, m.particleParticle);
  const double dt = 4e-5;
  std::mt19937_64 rng(2024);
  int sliding = 0, compared = 0;
  for (rolling::Model model : {rolling::Model::Edem, rolling::Model::Cdt, rolling::Model::Epsd2}) {
    for (int round = 0; round < 40; ++round) {
      PairBatch b;
      // Partial batches too: the vector loop's remainder must match as well.
      b.count = round % 4 == 3 ? 1 + round % PairBatch::kLanes : PairBatch::kLanes;
      std::vector<Contact> contacts;
      for (int l = 0; l < b.count; ++l) {
        const Contact c = randomContact(rng);
        contacts.push_back(c);
        const Eigen::Vector3d d = c.i.x - c.j.x;
        b.dx[l] = d.x();
        b.dy[l] = d.y();
        b.dz[l] = d.z();
        b.radiusI[l] = c.i.r;
        b.radiusJ[l] = c.j.r;
        b.invMassSum[l] = c.i.invMass + c.j.invMass;
        b.invInertiaSum[l] = c.i.invInertia + c.j.invInertia;
        b.vix[l] = c.i.v.x(), b.viy[l] = c.i.v.y(), b.viz[l] = c.i.v.z();
        b.vjx[l] = c.j.v.x(), b.vjy[l] = c.j.v.y(), b.vjz[l] = c.j.v.z();
        b.wix[l] = c.i.w.x(), b.wiy[l] = c.i.w.y(), b.wiz[l] = c.i.w.z();
        b.wjx[l] = c.j.w.x(), b.wjy[l] = c.j.w.y(), b.wjz[l] = c.j.w.z();
        b.sx[l] = c.h.shear.x(), b.sy[l] = c.h.shear.y(), b.sz[l] = c.h.shear.z();
        b.qx[l] = c.h.rollingTorque.x(), b.qy[l] = c.h.rollingTorque.y();
        b.qz[l] = c.h.rollingTorque.z();
      }
      evaluatePairBatch(pp, dt, model, b);
      for (int l = 0; l < b.count; ++l) {
        Contact& c = contacts[static_cast<std::size_t>(l)];
        const ContactOutput out = scalarLaw(pp, dt, model, c);
        sliding += out.sliding ? 1 : 0;
        ++compared;
        ASSERT_EQ(b.fx[l], out.force.x()) << "lane " << l;
        ASSERT_EQ(b.fy[l], out.force.y());
        ASSERT_EQ(b.fz[l], out.force.z());
        ASSERT_EQ(b.tix[l], out.torqueI.x());
        ASSERT_EQ(b.tiy[l], out.torqueI.y());
        ASSERT_EQ(b.tiz[l], out.torqueI.z());
        ASSERT_EQ(b.tjx[l], out.torqueJ.x());
        ASSERT_EQ(b.tjy[l], out.torqueJ.y());
        ASSERT_EQ(b.tjz[l], out.torqueJ.z());
        ASSERT_EQ(b.budgetI[l], out.edemBudgetI);
        ASSERT_EQ(b.budgetJ[l], out.edemBudgetJ);
        ASSERT_EQ(b.force2[l], out.force.squaredNorm());
        ASSERT_EQ(b.sx[l], c.h.shear.x());
        ASSERT_EQ(b.sy[l], c.h.shear.y());
        ASSERT_EQ(b.sz[l], c.h.shear.z());
        if (model == rolling::Model::Epsd2) {
          ASSERT_EQ(b.qx[l], c.h.rollingTorque.x());
          ASSERT_EQ(b.qy[l], c.h.rollingTorque.y());
          ASSERT_EQ(b.qz[l], c.h.rollingTorque.z());
        }
      }
    }
  }
  // Both branches of the Coulomb limit were exercised.
  EXPECT_GT(sliding, compared / 10);
  EXPECT_LT(sliding, compared * 9 / 10);
}

}  // namespace
}  // namespace discsim
