// Oblique frictional sphere-sphere impacts: the contact normal turns during the impact, so the
// tangential history is carried into new tangent planes (mindlin::rotateIntoPlane). That must
// not gain energy at grazing incidence (the trap listed in contact-verification.md), and the
// contact forces must conserve linear and angular momentum.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "physics/world.h"

namespace discsim {
namespace {

struct PairImpact {
  double kineticBefore, kineticAfter;
  Eigen::Vector3d momentumBefore, momentumAfter, angularBefore, angularAfter;
};

Eigen::Vector3d angularMomentum(const ParticleStore& p) {
  Eigen::Vector3d l = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < p.size(); ++i)
    l += p.mass[i] * p.position[i].cross(p.velocity[i]) + p.inertia[i] * p.angularVelocity[i];
  return l;
}

Eigen::Vector3d momentum(const ParticleStore& p) {
  return p.mass[0] * p.velocity[0] + p.mass[1] * p.velocity[1];
}

PairImpact impact(double angleDeg, double restitution, double friction) {
  MaterialSet ms = studyMeasuredSet();
  ms.particleParticle = {restitution, friction, 0.0};
  WorldSettings s;
  s.timeStep = 1e-5;
  s.gravity.setZero();
  World w(ms, s);
  const double r = 3.175e-3, speed = 1.0;
  // Bead 1 approaches bead 0 (at rest) with impact parameter b = 2r sin(angle).
  const double b = 2.0 * r * std::sin(angleDeg * M_PI / 180.0);
  w.particles().add({0, 0, 0}, r, ms.particle.density);
  w.particles().add({-3.0 * r, b, 0}, r, ms.particle.density, {speed, 0, 0});
  w.particles().angularVelocity[1] = {0, 0, 30.0};  // some spin, so the patch slips
  const ParticleStore& p = w.particles();
  PairImpact out{};
  w.step();
  out.kineticBefore = w.diagnostics().kineticEnergy;
  out.momentumBefore = momentum(p);
  out.angularBefore = angularMomentum(p);
  bool touched = false;
  for (int k = 0; k < 200000; ++k) {
    w.step();
    if (w.diagnostics().contactsPP > 0) touched = true;
    if (touched && w.diagnostics().contactsPP == 0) break;
  }
  EXPECT_TRUE(touched);
  out.kineticAfter = w.diagnostics().kineticEnergy;
  out.momentumAfter = momentum(p);
  out.angularAfter = angularMomentum(p);
  return out;
}

TEST(ObliquePairImpact, GrazingFrictionalImpactsGainNoEnergy) {
  for (const double angle : {30.0, 60.0, 70.0, 80.0, 85.0, 88.0}) {
    const PairImpact r = impact(angle, 1.0, 0.5);
    std::printf("incidence %4.0f deg: KE after/before %.6f\n", angle,
                r.kineticAfter / r.kineticBefore);
    EXPECT_LE(r.kineticAfter, r.kineticBefore * (1.0 + 1e-6)) << angle;
  }
}

TEST(ObliquePairImpact, ContactForcesConserveMomentumAndAngularMomentum) {
  for (const double angle : {20.0, 60.0, 85.0}) {
    const PairImpact r = impact(angle, 0.9, 0.62);
    const double scale = r.momentumBefore.norm();
    EXPECT_LT((r.momentumAfter - r.momentumBefore).norm(), 1e-10 * scale) << angle;
    const double lScale = r.angularBefore.norm();
    EXPECT_LT((r.angularAfter - r.angularBefore).norm(), 1e-9 * lScale) << angle;
    EXPECT_LT(r.kineticAfter, r.kineticBefore) << angle;  // e < 1 and friction dissipate
  }
}

}  // namespace
}  // namespace discsim
