// The World refuses, on its first step, a time step above 20 % of the Rayleigh time or above
// 1/20 of the Hertz contact time (pp and pw, at settings.impactSpeed), unless forced. The limits
// are recomputed here from their closed forms:
//   T_R = pi R sqrt(rho / G) / (0.1631 nu + 0.8766)                    (Li, Xu & Thornton 2005)
//   t_c = 2.943 delta_max / v,  delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5)   (Johnson 11.4)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include "physics/world.h"
#include "physics_test_util.h"

namespace discsim {
namespace {

using testutil::kBeadRadius;

double rayleighTimeOf(const Material& m, double r) {
  return std::numbers::pi * r * std::sqrt(m.density / m.shearModulus) /
         (0.1631 * m.poissonRatio + 0.8766);
}

double contactTimeOf(double eStar, double rStar, double mStar, double v) {
  const double deltaMax = std::pow(15.0 * mStar * v * v / (16.0 * eStar * std::sqrt(rStar)), 0.4);
  return 2.943 * deltaMax / v;
}

/// Shortest of the pp and pw contact times for beads of radius r (unit: s).
double shortestContactTime(const MaterialSet& ms, double r, double v) {
  const double m = testutil::sphereMass(r, ms.particle.density);
  const double pp =
      contactTimeOf(testutil::effectiveYoungs(ms.particle, ms.particle), 0.5 * r, 0.5 * m, v);
  const double pw = contactTimeOf(testutil::effectiveYoungs(ms.particle, ms.wall), r, m, v);
  return std::min(pp, pw);
}

std::unique_ptr<World> oneBeadWorld(const MaterialSet& ms, const WorldSettings& s,
                                    double r = kBeadRadius) {
  auto w = std::make_unique<World>(ms, s);
  w->particles().add({0, 0, 1}, r, ms.particle.density);
  return w;
}

TEST(TimeStep, LimitsMatchTheClosedForms) {
  const MaterialSet ms = studyMeasuredSet();
  WorldSettings s;
  const auto w = oneBeadWorld(ms, s);
  const TimeStepCheck c = w->timeStepCheck();
  const double rayleigh = 0.2 * rayleighTimeOf(ms.particle, kBeadRadius);
  const double contact = shortestContactTime(ms, kBeadRadius, s.impactSpeed) / 20.0;
  std::printf(
      "limits for the study's beads: 0.2 T_R = %.4e s, t_c/20 at %.1f m/s = %.4e s; the "
      "study's dt = %.1e s is %.1f %% of T_R and t_c / %.1f\n",
      rayleigh, s.impactSpeed, contact, s.timeStep, 100.0 * s.timeStep / (5 * rayleigh),
      20.0 * contact / s.timeStep);
  EXPECT_NEAR(c.rayleighLimit / rayleigh, 1.0, 1e-12);
  EXPECT_NEAR(c.contactLimit / contact, 1.0, 1e-12);
  EXPECT_TRUE(c.ok);  // 4e-5 s passes both
}

TEST(TimeStep, StudyTimeStepRuns) {
  WorldSettings s;
  s.timeStep = 4.0e-5;
  auto w = oneBeadWorld(studyMeasuredSet(), s);
  EXPECT_NO_THROW(w->step());
  EXPECT_EQ(w->diagnostics().step, 1);
}

// dt 5 % above t_c/20 (and still far below the Rayleigh limit): refused on the first step, not at
// construction; accepted when forced; 5 % below it: accepted.
TEST(TimeStep, AboveTwentiethOfContactTimeThrowsUnlessForced) {
  const MaterialSet ms = studyMeasuredSet();
  WorldSettings s;
  const double limit = shortestContactTime(ms, kBeadRadius, s.impactSpeed) / 20.0;
  ASSERT_LT(1.05 * limit, 0.2 * rayleighTimeOf(ms.particle, kBeadRadius));
  s.timeStep = 1.05 * limit;
  std::unique_ptr<World> w;
  ASSERT_NO_THROW(w = oneBeadWorld(ms, s));
  EXPECT_THROW(w->step(), std::invalid_argument);

  s.forceTimeStep = true;
  w = oneBeadWorld(ms, s);
  EXPECT_NO_THROW(w->advance(10 * s.timeStep));
  EXPECT_EQ(w->diagnostics().step, 10);

  s.forceTimeStep = false;
  s.timeStep = 0.95 * limit;
  w = oneBeadWorld(ms, s);
  EXPECT_NO_THROW(w->step());
}

// With a slow impact speed the contact time is long (t_c ~ v^(-1/5)) and the Rayleigh limit
// binds: 5 % above 0.2 T_R throws, 5 % below runs.
TEST(TimeStep, AboveTwentyPercentOfRayleighTimeThrowsUnlessForced) {
  const MaterialSet ms = studyMeasuredSet();
  WorldSettings s;
  s.impactSpeed = 0.01;
  const double limit = 0.2 * rayleighTimeOf(ms.particle, kBeadRadius);
  ASSERT_GT(shortestContactTime(ms, kBeadRadius, s.impactSpeed) / 20.0, 1.05 * limit);
  s.timeStep = 1.05 * limit;
  auto w = oneBeadWorld(ms, s);
  EXPECT_THROW(w->step(), std::invalid_argument);
  s.forceTimeStep = true;
  w = oneBeadWorld(ms, s);
  EXPECT_NO_THROW(w->step());
  s.forceTimeStep = false;
  s.timeStep = 0.95 * limit;
  w = oneBeadWorld(ms, s);
  EXPECT_NO_THROW(w->step());
}

// The limit follows the smallest *movable* bead: a small fixed bead (a target) does not count,
// the same bead free does.
TEST(TimeStep, SmallestMovableBeadSetsTheLimit) {
  const MaterialSet ms = studyMeasuredSet();
  WorldSettings s;
  s.timeStep = 4.0e-5;  // fine for r = 3.175 mm, too large for r = 1 mm (t_c/20 ~ 1.4e-5 s)
  ASSERT_GT(s.timeStep, shortestContactTime(ms, 1.0e-3, s.impactSpeed) / 20.0);
  {
    World w(ms, s);
    w.particles().add({0, 0, 1}, kBeadRadius, ms.particle.density);
    w.particles().add({0, 0, 0}, 1.0e-3, ms.particle.density);
    w.particles().fix(1);
    EXPECT_NO_THROW(w.step());
  }
  {
    World w(ms, s);
    w.particles().add({0, 0, 1}, kBeadRadius, ms.particle.density);
    w.particles().add({0, 0, 0}, 1.0e-3, ms.particle.density);
    EXPECT_THROW(w.step(), std::invalid_argument);
  }
}

}  // namespace
}  // namespace discsim
