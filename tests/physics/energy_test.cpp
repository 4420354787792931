// Energy conservation of the integrator and the contact law with every dissipation switched off:
// 500 glass beads (G = 1 MPa) in a closed box of six stainless planes, e = 1, mu_s = 0, mu_R = 0
// for pp and pw, gravity on, dt = 4e-5 s. Velocity Verlet is symplectic, so the total energy
// kinetic + gravitational + elastic (Hertz U = (2/5) F delta) must only fluctuate, not drift.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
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

}  // namespace
}  // namespace discsim
