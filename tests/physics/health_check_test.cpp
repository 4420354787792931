// The numerical guards: a healthy bed passes every step; a NaN, a bead through the base or the
// rim, a runaway bead and a crushed contact are each reported with the bead that caused it,
// while a bead that spills over the lip is lost but not a failure.
#include "physics/health_check.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "physics/disc_setup.h"

namespace discsim {
namespace {

DiscCase smallCase() {
  DiscCase c;
  c.fillFraction = 0.002;  // ~170 beads
  c.disc.inclination = 0.8;
  return c;
}

/// A small bed after a few steps (beads still falling from their insertion lattice).
std::unique_ptr<World> smallWorld() {
  auto w = makeDiscWorld(smallCase());
  for (int s = 0; s < 50; ++s) w->step();
  return w;
}

/// World position of pan-frame coordinates (rho along e1, z along the axis).
Eigen::Vector3d panPoint(const World& w, double rho, double z) {
  return w.disc()->toWorld(Eigen::Vector3d(rho, 0.0, z));
}

TEST(HealthCheck, HealthyBedPassesEveryStep) {
  auto w = makeDiscWorld(smallCase());
  HealthCheck check(*w, 2.0);
  for (int s = 0; s < 400; ++s) {
    w->step();
    const HealthReport r = check.check(*w);
    ASSERT_FALSE(r) << "step " << s << ": " << r.message;
  }
}

TEST(HealthCheck, EnergyBoundIsTheDocumentedFormula) {
  auto w = makeDiscWorld(smallCase());
  const HealthCheck check(*w, 2.0);  // rad/s
  const DiscSpec& s = w->disc()->spec();
  const double vRim = 2.0 * s.radius, H = s.depth + 4.0 * s.radius;
  EXPECT_NEAR(check.beadEnergyBound(*w, 1e-3), 10.0 * 1e-3 * (vRim * vRim + 2 * 9.81 * H), 1e-12);
  double mass = 0.0;
  for (double m : w->particles().mass) mass += m;
  EXPECT_NEAR(check.energyBound(*w), check.beadEnergyBound(*w, mass), 1e-12);
}

TEST(HealthCheck, InjectedNaNIsReportedWithItsBead) {
  auto w = smallWorld();
  HealthCheck check(*w, 2.0);
  // The bead at index 7; the step may re-sort the beads (disc case), its id goes with it.
  const int id = w->particles().id[7];
  w->particles().velocity[7].x() = std::numeric_limits<double>::quiet_NaN();
  w->step();
  const HealthReport r = check.check(*w);
  ASSERT_EQ(r.event, HealthEvent::NonFinite) << r.message;
  ASSERT_GE(r.bead, 0);
  EXPECT_EQ(w->particles().id[static_cast<std::size_t>(r.bead)], id);
  EXPECT_NE(r.message.find("bead " + std::to_string(id) + " "), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("time step"), std::string::npos) << r.message;
}

// A bead whose state turns non-finite is retired at the end of the step; meanwhile its distance
// to a partner it was pressed against is NaN, which must not count as a contact (the partner's
// force would turn NaN too, and the blow-up would spread through the bed).
TEST(HealthCheck, NonFiniteBeadDoesNotPoisonItsPartner) {
  const MaterialSet ms = studyMeasuredSet();
  WorldSettings s;
  s.gravity.setZero();
  World w(ms, s);
  const double r = 3.175e-3;
  w.particles().add(Eigen::Vector3d(0.0, 0.0, 0.0), r, ms.particle.density);
  w.particles().add(Eigen::Vector3d(1.99 * r, 0.0, 0.0), r, ms.particle.density);
  w.step();
  ASSERT_EQ(w.diagnostics().contactsPP, 1);  // pressed together
  w.particles().velocity[0].x() = std::numeric_limits<double>::quiet_NaN();
  for (int k = 0; k < 3; ++k) w.step();
  EXPECT_EQ(w.diagnostics().nonFinite, 1);
  EXPECT_TRUE(w.particles().lost[0]);
  EXPECT_FALSE(w.particles().lost[1]);
  EXPECT_TRUE(w.particles().position[1].allFinite());
  EXPECT_TRUE(w.particles().velocity[1].allFinite());
  EXPECT_GT(w.particles().velocity[1].x(), 0.0);  // pushed away before the blow-up
}

TEST(HealthCheck, BeadThroughTheBaseIsAnEscapeNotALoss) {
  auto w = smallWorld();
  HealthCheck check(*w, 2.0);
  const double r = w->particles().radius[3];
  w->particles().position[3] = panPoint(*w, 0.05, -0.5 * r);  // centre below the base plane
  w->invalidateNeighbors();
  w->step();
  const HealthReport rep = check.check(*w);
  ASSERT_EQ(rep.event, HealthEvent::Escaped) << rep.message;
  EXPECT_EQ(rep.bead, 3);
  EXPECT_NE(rep.message.find("through the base"), std::string::npos) << rep.message;
}

TEST(HealthCheck, BeadThroughTheRimIsAnEscape) {
  auto w = smallWorld();
  HealthCheck check(*w, 2.0);
  const DiscSpec& s = w->disc()->spec();
  w->particles().position[5] = panPoint(*w, s.radius + 2 * s.lipRadius + 1e-3, 0.5 * s.depth);
  w->invalidateNeighbors();
  w->step();
  const HealthReport rep = check.check(*w);
  ASSERT_EQ(rep.event, HealthEvent::Escaped) << rep.message;
  EXPECT_EQ(rep.bead, 5);
  EXPECT_NE(rep.message.find("through the rim"), std::string::npos) << rep.message;
}

TEST(HealthCheck, BeadOverTheLipIsLostButHealthy) {
  auto w = smallWorld();
  HealthCheck check(*w, 2.0);
  const DiscSpec& s = w->disc()->spec();
  w->particles().position[5] = panPoint(*w, s.radius + 2 * s.lipRadius + 1e-3, s.depth + 5e-3);
  w->invalidateNeighbors();
  w->step();
  EXPECT_EQ(w->diagnostics().beadsLost, 1);
  const HealthReport rep = check.check(*w);
  EXPECT_FALSE(rep) << rep.message;
  w->step();
  EXPECT_FALSE(check.check(*w));  // remembered, not reported again
}

TEST(HealthCheck, RunawayBeadIsAnEnergyBlowUp) {
  auto w = smallWorld();
  HealthCheck check(*w, 2.0);
  // 60 m/s, in mid-air well above the bed: far above twice the wall speed plus a fall through
  // the pan (about 5 m/s), and nothing to hit in one step.
  const int id = w->particles().id[11];
  w->particles().position[11] = panPoint(*w, 0.0, 0.12);
  w->particles().velocity[11] = 60.0 * w->disc()->across();
  w->invalidateNeighbors();
  w->step();
  const HealthReport rep = check.check(*w);
  ASSERT_EQ(rep.event, HealthEvent::EnergyBlowUp) << rep.message;
  ASSERT_GE(rep.bead, 0);
  EXPECT_EQ(w->particles().id[static_cast<std::size_t>(rep.bead)], id);
  EXPECT_GT(rep.velocity.norm(), 50.0);
}

TEST(HealthCheck, CrushedContactIsReportedWithItsPartner) {
  auto w = smallWorld();
  HealthCheck check(*w, 2.0);
  ParticleStore& p = w->particles();
  const double d = 2 * p.radius[0];
  // Two beads in mid-air, 40 % d into each other.
  const int idA = p.id[20], idB = p.id[21];
  p.position[20] = panPoint(*w, 0.0, 0.12);
  p.position[21] = p.position[20] + Eigen::Vector3d(0.6 * d, 0.0, 0.0);
  w->invalidateNeighbors();
  w->step();
  const HealthReport rep = check.check(*w);
  ASSERT_EQ(rep.event, HealthEvent::Overlap) << rep.message;
  ASSERT_GE(rep.bead, 0);
  const int id = w->particles().id[static_cast<std::size_t>(rep.bead)];  // messages name ids
  EXPECT_TRUE(id == idA || id == idB) << rep.message;
  EXPECT_EQ(rep.partner, "bead " + std::to_string(id == idA ? idB : idA));
  EXPECT_GT(rep.overlapRatio, 0.3);
}

}  // namespace
}  // namespace discsim
