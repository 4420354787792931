// Energy conservation of the integrator and the contact law with every dissipation switched off:
// 500 glass beads (G = 1 MPa) in a closed box of six stainless planes, e = 1, mu_s = 0, mu_R = 0
// for pp and pw, gravity on, dt = 4e-5 s. Velocity Verlet is symplectic, so the total energy
// kinetic + gravitational + elastic (Hertz U = (2/5) F delta) must only fluctuate, not drift.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>

#include "physics/world.h"
#include "physics_test_util.h"

namespace discsim {
namespace {

using testutil::kBeadRadius;

TEST(Energy, ElasticFrictionlessGasInClosedBoxConservesEnergy) {
  MaterialSet ms = studyMeasuredSet();
  ms.particleParticle = InteractionParams{1.0, 0.0, 0.0};
  ms.particleWall = InteractionParams{1.0, 0.0, 0.0};
  WorldSettings s;
  s.timeStep = 4.0e-5;
  s.trackElasticEnergy = true;
  s.rollingModel = rolling::Model::Edem;
  World w(ms, s);

  // Box [0, L]^3 with its floor at z = 0: the gravitational energy m g z is then positive and
  // of the order of the kinetic one; the drift is nevertheless judged against the initial
  // *kinetic* energy alone (the stricter reference, independent of where z = 0 is).
  const double L = 0.10;
  w.addPlane(PlaneWall{{0, 0, 0}, {0, 0, 1}});
  w.addPlane(PlaneWall{{0, 0, L}, {0, 0, -1}});
  w.addPlane(PlaneWall{{0, 0, 0}, {1, 0, 0}});
  w.addPlane(PlaneWall{{L, 0, 0}, {-1, 0, 0}});
  w.addPlane(PlaneWall{{0, 0, 0}, {0, 1, 0}});
  w.addPlane(PlaneWall{{0, L, 0}, {0, -1, 0}});

  // 500 beads at random, non-overlapping (rejection sampling, solid fraction 6.7 %), each with a
  // random direction at 0.5 m/s.
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> pos(kBeadRadius, L - kBeadRadius), unit(-1.0, 1.0);
  std::vector<Eigen::Vector3d> placed;
  while (placed.size() < 500) {
    const Eigen::Vector3d x(pos(rng), pos(rng), pos(rng));
    bool free = true;
    for (const auto& y : placed)
      if ((x - y).squaredNorm() < 4.0 * kBeadRadius * kBeadRadius) {
        free = false;
        break;
      }
    if (!free) continue;
    placed.push_back(x);
    Eigen::Vector3d dir;
    do dir = Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
    while (dir.squaredNorm() > 1.0 || dir.squaredNorm() < 1e-4);
    w.particles().add(x, kBeadRadius, ms.particle.density, 0.5 * dir.normalized());
  }

  w.step();
  const StepDiagnostics d0 = w.diagnostics();
  // Initial energies from the state before the first step would differ only by O(dt^2).
  const double e0 = d0.totalEnergy(), k0 = d0.kineticEnergy + d0.elasticEnergy;
  double maxDev = 0.0, maxElastic = 0.0;
  long ppContacts = 0, pwContacts = 0;
  const long steps = std::lround(1.0 / s.timeStep);
  for (long k = 1; k < steps; ++k) {
    w.step();
    const StepDiagnostics& d = w.diagnostics();
    maxDev = std::max(maxDev, std::abs(d.totalEnergy() - e0));
    maxElastic = std::max(maxElastic, d.elasticEnergy);
    ppContacts += d.contactsPP;
    pwContacts += d.contactsPW;
  }
  const StepDiagnostics& d = w.diagnostics();
  const double finalDev = d.totalEnergy() - e0;
  std::printf(
      "energy: E0 = %.6e J (kinetic %.6e, gravitational %.6e, elastic %.3e); after 1 s "
      "E = %.6e J (kinetic %.6e, gravitational %.6e, elastic %.3e)\n",
      e0, d0.kineticEnergy, d0.potentialEnergy, d0.elasticEnergy, d.totalEnergy(), d.kineticEnergy,
      d.potentialEnergy, d.elasticEnergy);
  std::printf(
      "energy: final drift %.3e J = %.4f %% of initial KE+elastic (%.4f %% of E0); max "
      "|E - E0| %.3e J = %.4f %% of KE; max elastic %.3e J; contact-steps pp %ld, pw %ld; "
      "overlap max ever %.3f %% d; lost %d, non-finite %d\n",
      finalDev, 100.0 * finalDev / k0, 100.0 * finalDev / e0, maxDev, 100.0 * maxDev / k0,
      maxElastic, ppContacts, pwContacts, 100.0 * d.maxOverlapRatioEver, d.beadsLost, d.nonFinite);
  EXPECT_GT(ppContacts, 10000);  // the gas really collides
  EXPECT_GT(pwContacts, 10000);
  EXPECT_EQ(d.nonFinite, 0);
  EXPECT_LT(std::abs(finalDev) / k0, 1e-3);
  EXPECT_LT(maxDev / k0, 1e-3);
  // Every bead is still inside the box.
  for (const auto& x : w.particles().position)
    ASSERT_TRUE((x.array() > 0.0).all() && (x.array() < L).all());
}

// The energy sums World reports are those of its beads: the kinetic energy (m |v|^2 + I |w|^2) / 2,
// the potential -m g.x, the mass and the largest kinetic energy over m, each summed per 64-bead
// chunk in bead order and then over the chunks (README: energies per 64-bead chunk), bit for
// bit, on 1 and 2 threads. The vectorised second half-step makes the per-bead terms and World
// sums them in pieces of 512 beads: a bead summed twice, left out or read from the wrong place in
// its piece, a wrong term or factor, changes the sums. (A last-bit difference in one bead's term
// is mostly lost in the rounding of its chunk's sum: the kernel computes each term with the
// operations of the formula below, in its order, so that none arises.) 1 100 beads: two pieces
// and part of a third, in 18 chunks; one bead fixed (kept in) and one retired (left out).
TEST(Energy, SumsAreThoseOfTheBeadsChunkByChunk) {
  for (int threads : {1, 2}) {
    SCOPED_TRACE(threads);
    MaterialSet ms = studyMeasuredSet();
    WorldSettings s;
    s.timeStep = 4.0e-5;
    s.threads = threads;
    World w(ms, s);
    w.addPlane(PlaneWall{{0, 0, 0}, {0, 0, 1}});
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    const double pitch = 2.3 * kBeadRadius;
    for (int n = 0; n < 1100; ++n) {
      const Eigen::Vector3d x(pitch * (n % 10), pitch * ((n / 10) % 10), pitch * (1 + n / 100));
      const std::size_t i =
          w.particles().add(x, kBeadRadius * (1.05 + 0.05 * unit(rng)), ms.particle.density,
                            0.3 * Eigen::Vector3d(unit(rng), unit(rng), unit(rng)));
      w.particles().angularVelocity[i] = 50.0 * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
    }
    w.particles().fix(5);
    for (int k = 0; k < 40; ++k) w.step();
    // A bead, alone 1 m above the others, goes non-finite: it is retired and takes part in
    // nothing from now on.
    w.particles().position[700].z() += 1.0;
    w.invalidateNeighbors();
    w.step();
    w.particles().velocity[700].x() = std::numeric_limits<double>::quiet_NaN();
    for (int k = 0; k < 3; ++k) w.step();

    const ParticleStore& p = w.particles();
    const StepDiagnostics& d = w.diagnostics();
    ASSERT_EQ(d.nonFinite, 1);
    ASSERT_EQ(std::count(p.lost.begin(), p.lost.end(), 1), 1);
    const Eigen::Vector3d g = s.gravity;
    double kinetic = 0.0, potential = 0.0, mass = 0.0, maxSpecific = 0.0;
    long maxBead = -1;
    for (std::size_t c = 0; c < p.size(); c += 64) {
      double ck = 0.0, cp = 0.0, cm = 0.0, cs = 0.0;
      long cb = -1;
      for (std::size_t i = c; i < std::min(p.size(), c + 64); ++i) {
        if (p.lost[i]) continue;
        const double e = 0.5 * p.mass[i] * p.velocity[i].squaredNorm() +
                         0.5 * p.inertia[i] * p.angularVelocity[i].squaredNorm();
        ck += e;
        cp -= p.mass[i] * g.dot(p.position[i]);
        cm += p.mass[i];
        if (e / p.mass[i] > cs) cs = e / p.mass[i], cb = static_cast<long>(i);
      }
      kinetic += ck;
      potential += cp;
      mass += cm;
      if (cs > maxSpecific) maxSpecific = cs, maxBead = cb;
    }
    EXPECT_GT(kinetic, 0.0);
    EXPECT_EQ(d.kineticEnergy, kinetic);
    EXPECT_EQ(d.potentialEnergy, potential);
    EXPECT_EQ(d.activeMass, mass);
    EXPECT_EQ(d.maxSpecificKinetic, maxSpecific);
    EXPECT_EQ(d.maxSpecificKineticBead, maxBead);
  }
}

}  // namespace
}  // namespace discsim
