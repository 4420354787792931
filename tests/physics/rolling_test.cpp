// A single glass bead on a stainless plane wall: rolling without slip, rolling resistance, and
// rest (contact-verification.md, "Known traps": the sign of omega in the wall's relative velocity
// and a rolling torque that chatters at rest).
//
// Kinematics used throughout: the plane's normal is n (towards the bead), the bead's centre sits
// at x, and the engine's contact point is c = x - a n with the arm a = R - delta/2 (halfway
// through the overlap delta). The velocity of the bead's material at c is
//     v_c = v + omega x (c - x) = v - a omega x n.
// For a plane z = 0 (n = z) and omega = omega_y y:  y x z = x, so v_c,x = v_x - a omega_y.
// Rolling without slip in +x therefore needs omega_y = +v_x / a.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "physics/world.h"
#include "physics_test_util.h"

namespace discsim {
namespace {

using testutil::kBeadRadius;

constexpr double kG = 9.81;

/// A world with one plane z = 0 and one bead resting on it at the Hertz static overlap.
struct BeadOnPlane {
  MaterialSet materials;
  WorldSettings settings;
  double delta0 = 0.0;  ///< static overlap under the bead's weight (unit: m)
  double arm0 = 0.0;    ///< R - delta0 / 2 (unit: m)
  double mass = 0.0;    ///< (unit: kg)
};

/// Largest displacement from `from` and largest |omega| of bead 0 over `seconds` of steps.
struct Stillness {
  double maxDisplacement = 0.0;  ///< (unit: m)
  double maxOmega = 0.0;         ///< (unit: rad/s)
};
Stillness watchBead(World& w, const Eigen::Vector3d& from, double seconds) {
  Stillness out;
  const long steps = std::lround(seconds / w.settings().timeStep);
  for (long s = 0; s < steps; ++s) {
    w.step();
    out.maxDisplacement = std::max(out.maxDisplacement, (w.particles().position[0] - from).norm());
    out.maxOmega = std::max(out.maxOmega, w.particles().angularVelocity[0].norm());
  }
  return out;
}

BeadOnPlane restingBead(double rollingFriction, rolling::Model model) {
  BeadOnPlane b;
  b.materials = studyMeasuredSet();
  b.materials.particleWall.rollingFriction = rollingFriction;
  b.settings.timeStep = 4.0e-5;
  b.settings.rollingModel = model;
  b.mass = testutil::sphereMass(kBeadRadius, b.materials.particle.density);
  const double eStar = testutil::effectiveYoungs(b.materials.particle, b.materials.wall);
  b.delta0 = testutil::hertzStaticOverlap(b.mass * kG, eStar, kBeadRadius);
  b.arm0 = kBeadRadius - 0.5 * b.delta0;
  return b;
}

const char* modelName(rolling::Model m) {
  switch (m) {
    case rolling::Model::Edem:
      return "edem";
    case rolling::Model::Cdt:
      return "cdt";
    case rolling::Model::Epsd2:
      return "epsd2";
  }
  return "?";
}

/// Slip of the engine's contact point against the plane z = 0, along x (unit: m/s).
double slipX(const ParticleStore& p) {
  const double delta = kBeadRadius - p.position[0].z();
  const double arm = kBeadRadius - 0.5 * delta;
  return p.velocity[0].x() - arm * p.angularVelocity[0].y();
}

// (a) Rolling without slip at 0.5 m/s, mu_R = 0: the contact point stays at rest and the bead
// keeps its speed. With a wrong sign of omega in v_rel the contact would see 2 v of slip and
// friction (mu_s = 0.33) would brake the bead by ~3 m/s^2, i.e. by 0.6 m/s within 0.2 s.
TEST(Rolling, RollsWithoutSlipAtConstantSpeed) {
  const BeadOnPlane b = restingBead(0.0, rolling::Model::Edem);
  World w(b.materials, b.settings);
  const double v0 = 0.5;
  w.particles().add({0.0, 0.0, kBeadRadius - b.delta0}, kBeadRadius, b.materials.particle.density,
                    {v0, 0.0, 0.0});
  w.particles().angularVelocity[0] = {0.0, v0 / b.arm0, 0.0};
  w.addPlane(PlaneWall{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()});

  double maxSlip = 0.0, maxSpeedChange = 0.0, maxSideways = 0.0;
  const long steps = std::lround(0.2 / b.settings.timeStep);
  for (long s = 0; s < steps; ++s) {
    w.step();
    const ParticleStore& p = w.particles();
    maxSlip = std::max(maxSlip, std::abs(slipX(p)));
    maxSpeedChange = std::max(maxSpeedChange, std::abs(p.velocity[0].x() - v0));
    maxSideways =
        std::max({maxSideways, std::abs(p.velocity[0].y()), std::abs(p.angularVelocity[0].x()),
                  std::abs(p.angularVelocity[0].z())});
  }
  const ParticleStore& p = w.particles();
  std::printf(
      "rolling 0.5 m/s for 0.2 s: max |v_x - a w_y| = %.3e m/s, max |v_x - v0| = %.3e m/s, "
      "x travelled %.6f m (v0 t = %.6f), max off-axis %.3e, contacts %d\n",
      maxSlip, maxSpeedChange, p.position[0].x(), v0 * 0.2, maxSideways,
      w.diagnostics().contactsPW);
  EXPECT_EQ(w.diagnostics().contactsPW, 1);
  EXPECT_LT(maxSlip, 1e-6);
  EXPECT_LT(maxSpeedChange, 1e-6);
  EXPECT_NEAR(p.position[0].x(), v0 * 0.2, 1e-6);
  EXPECT_LT(maxSideways, 1e-9);
}

// (a) on an oblique plane in an arbitrary direction: with v tangent to the plane, omega = n x v / a
// gives omega x n = v / a, hence v_c = 0 (all three components exercised at once).
TEST(Rolling, RollsWithoutSlipOnObliquePlaneInAnyDirection) {
  const BeadOnPlane b = restingBead(0.0, rolling::Model::Edem);
  World w(b.materials, b.settings);
  const Eigen::Vector3d n = Eigen::Vector3d(-0.25, 0.4, 0.88).normalized();
  const Eigen::Vector3d point(0.003, 0.004, -0.002);
  w.setGravity(-kG * n);
  w.addPlane(PlaneWall{point, n});
  Eigen::Vector3d v0 = Eigen::Vector3d(0.7, 0.2, -0.3);
  v0 = 0.5 * (v0 - v0.dot(n) * n).normalized();
  const Eigen::Vector3d x0 = point + (kBeadRadius - b.delta0) * n;
  w.particles().add(x0, kBeadRadius, b.materials.particle.density, v0);
  w.particles().angularVelocity[0] = n.cross(v0) / b.arm0;

  double maxSlip = 0.0, maxSpeedChange = 0.0;
  const long steps = std::lround(0.2 / b.settings.timeStep);
  for (long s = 0; s < steps; ++s) {
    w.step();
    const ParticleStore& p = w.particles();
    const double delta = kBeadRadius - (p.position[0] - point).dot(n);
    const double arm = kBeadRadius - 0.5 * delta;
    Eigen::Vector3d vc = p.velocity[0] - arm * p.angularVelocity[0].cross(n);
    vc -= vc.dot(n) * n;
    maxSlip = std::max(maxSlip, vc.norm());
    maxSpeedChange = std::max(maxSpeedChange, (p.velocity[0] - v0).norm());
  }
  const Eigen::Vector3d travelled = w.particles().position[0] - x0;
  std::printf(
      "oblique rolling for 0.2 s: max |v_c,t| = %.3e m/s, max |v - v0| = %.3e m/s, "
      "|x - x0 - v0 t| = %.3e m\n",
      maxSlip, maxSpeedChange, (travelled - 0.2 * v0).norm());
  EXPECT_LT(maxSlip, 1e-6);
  EXPECT_LT(maxSpeedChange, 1e-6);
  EXPECT_LT((travelled - 0.2 * v0).norm(), 1e-6);
}

// (a') The same sign seen from the other side: a bead launched at v0 with back spin
// omega_y = -v0/a slides until it rolls. Angular momentum about the contact point is conserved
// while it slides (friction acts through that point), m v0 a + I w0 = (m a + I/a) v_f, so with
// I = (2/5) m R^2 and a ~ R the final rolling speed is v_f = (3/7) v0, reached after
// t = (v0 - v_f) / (mu_s g) = 0.088 s.
TEST(Rolling, BackSpinSlidesIntoRollingAtThreeSeventhsOfTheSpeed) {
  const BeadOnPlane b = restingBead(0.0, rolling::Model::Edem);
  World w(b.materials, b.settings);
  const double v0 = 0.5;
  w.particles().add({0.0, 0.0, kBeadRadius - b.delta0}, kBeadRadius, b.materials.particle.density,
                    {v0, 0.0, 0.0});
  w.particles().angularVelocity[0] = {0.0, -v0 / b.arm0, 0.0};
  w.addPlane(PlaneWall{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()});
  w.advance(0.3);
  const ParticleStore& p = w.particles();
  const double a = b.arm0, inertia = 0.4 * b.mass * kBeadRadius * kBeadRadius;
  const double vf = (b.mass * v0 * a - inertia * v0 / a) / (b.mass * a + inertia / a);
  std::printf("back spin: v_x after 0.3 s %.6f m/s (theory %.6f = %.4f v0), slip %.3e m/s\n",
              p.velocity[0].x(), vf, vf / v0, slipX(p));
  EXPECT_NEAR(p.velocity[0].x() / vf, 1.0, 0.01);
  EXPECT_LT(std::abs(slipX(p)), 1e-6);
}

class RollingModels : public ::testing::TestWithParam<rolling::Model> {};

// (b) Rolling resistance. Without slip, m dv/dt = F_t and I dw/dt = -a F_t - mu_R N a give
// dv/dt = -mu_R N a^2 / (I + m a^2) = -(5/7) mu_R g for a = R, N = m g. Fitted over 1 s.
TEST_P(RollingModels, RollingFrictionDeceleratesAtFiveSeventhsMuRG) {
  const double muR = 0.013;  // the study's pw value
  const BeadOnPlane b = restingBead(muR, GetParam());
  World w(b.materials, b.settings);
  const double v0 = 0.5;
  w.particles().add({0.0, 0.0, kBeadRadius - b.delta0}, kBeadRadius, b.materials.particle.density,
                    {v0, 0.0, 0.0});
  w.particles().angularVelocity[0] = {0.0, v0 / b.arm0, 0.0};
  w.addPlane(PlaneWall{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()});

  // Least-squares slope of v_x(t).
  double st = 0, sv = 0, stt = 0, stv = 0, n = 0, maxSlip = 0;
  const long steps = std::lround(1.0 / b.settings.timeStep);
  for (long s = 0; s < steps; ++s) {
    w.step();
    const double t = w.time(), v = w.particles().velocity[0].x();
    st += t, sv += v, stt += t * t, stv += t * v, n += 1;
    maxSlip = std::max(maxSlip, std::abs(slipX(w.particles())));
  }
  const double slope = (n * stv - st * sv) / (n * stt - st * st);
  const double expected = -5.0 / 7.0 * muR * kG;
  std::printf(
      "[%s] mu_R %.3f: dv/dt = %.6f m/s^2, (5/7) mu_R g = %.6f (ratio %.5f), v(1 s) = %.5f, "
      "max slip %.3e m/s\n",
      modelName(GetParam()), muR, slope, expected, slope / expected, w.particles().velocity[0].x(),
      maxSlip);
  EXPECT_NEAR(slope / expected, 1.0, 0.02);
}

// (c) A bead at rest must stay at rest: no chatter of the rolling torque, no creep.
// The plane's normal is deliberately oblique, and gravity is exactly -g n, so the equilibrium is
// exact but every vector has round-off in all three components (an axis-aligned plane would keep
// the tangential components exactly zero and test nothing). A rolling torque that flips with the
// sign of omega would turn that round-off into omega ~ mu_R N R dt / I ~ 4e-3 rad/s.
TEST_P(RollingModels, BeadAtRestOnObliquePlaneStaysAtRest) {
  const BeadOnPlane b = restingBead(0.013, GetParam());
  World w(b.materials, b.settings);
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.2, 0.93).normalized();
  const Eigen::Vector3d point(0.011, -0.023, 0.007);
  w.setGravity(-kG * n);
  w.addPlane(PlaneWall{point, n});
  const Eigen::Vector3d x0 = point + (kBeadRadius - b.delta0) * n;
  w.particles().add(x0, kBeadRadius, b.materials.particle.density);

  const Stillness still = watchBead(w, x0, 1.0);
  const double maxDisp = still.maxDisplacement, maxOmega = still.maxOmega;
  std::printf(
      "[%s] at rest on an oblique plane, 1 s: max displacement %.3e m, max |omega| %.3e rad/s\n",
      modelName(GetParam()), maxDisp, maxOmega);
  EXPECT_LT(maxDisp, 1e-7);
  EXPECT_LT(maxOmega, 1e-6);
}

// (c') Rolling friction must also *hold* a bead on a slope below the rolling-resistance angle,
// tan(alpha) = mu_R / 2 here: on an incline a resting sphere needs a rolling torque
// m g sin(alpha) a <= mu_R N a. The elastic springs take up the load (tangential spring
// m g sin(alpha) / S_t ~ 3e-8 m); the slowest ring-down is epsd2's undamped rolling spring, which
// only loses energy through the damped tangential spring (|omega| falls ~4x per 50 ms from
// 1e-2 rad/s), so 0.5 s is allowed for it. After that nothing may move for 1 s.
// Measured (dt 4e-5 s): edem and epsd2 hold. cdt does not: its torque is capped at
// |w_r| / (dt (1/I_i + 1/I_j)) (rolling_friction.h, cdtTorque), which cancels omega over one step
// but ignores the driving torque a m g sin(alpha) of the tangential spring, so omega settles at
// omega* = a m g sin(alpha) dt / I = 2.0e-3 rad/s (5.0e-4 at dt 1e-5) where the capped rolling
// torque just balances the load, and the bead creeps down the slope at a omega* ~ 6 um/s.
TEST_P(RollingModels, RollingFrictionHoldsBeadOnGentleSlope) {
  const double muR = 0.013;
  const BeadOnPlane b = restingBead(muR, GetParam());
  World w(b.materials, b.settings);
  const double alpha = std::atan(0.5 * muR);
  w.setGravity(kG * Eigen::Vector3d(std::sin(alpha), 0.0, -std::cos(alpha)));
  w.addPlane(PlaneWall{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()});
  const double delta = std::pow(std::cos(alpha), 2.0 / 3.0) * b.delta0;
  const Eigen::Vector3d x0(0.0, 0.0, kBeadRadius - delta);
  w.particles().add(x0, kBeadRadius, b.materials.particle.density);

  w.advance(0.5);  // elastic transient
  const Eigen::Vector3d x1 = w.particles().position[0];
  const Stillness still = watchBead(w, x1, 1.0);
  const double maxDrift = still.maxDisplacement, maxOmega = still.maxOmega;
  std::printf(
      "[%s] slope tan = mu_R/2: offset after 0.5 s %.3e m, drift 0.5-1.5 s %.3e m, "
      "max |omega| 0.5-1.5 s %.3e rad/s\n",
      modelName(GetParam()), (x1 - x0).norm(), maxDrift, maxOmega);
  if (GetParam() == rolling::Model::Cdt) {
    // Known limitation of the explicit cdt torque (see above): omega is bounded by the one-step
    // value omega*, which vanishes with dt, and the bead creeps at about a omega*.
    const double mass = testutil::sphereMass(kBeadRadius, b.materials.particle.density);
    const double inertia = 0.4 * mass * kBeadRadius * kBeadRadius;
    const double omegaStar =
        kBeadRadius * mass * kG * std::sin(alpha) * b.settings.timeStep / inertia;
    std::printf("[cdt] omega* = a m g sin(alpha) dt / I = %.3e rad/s\n", omegaStar);
    EXPECT_LT(maxOmega, 1.05 * omegaStar);
    EXPECT_LT(maxDrift, 1.05 * kBeadRadius * omegaStar * 1.0);
    EXPECT_LT((x1 - x0).norm(), 1.05 * kBeadRadius * omegaStar * 0.5);
  } else {
    EXPECT_LT((x1 - x0).norm(), 1e-6);
    EXPECT_LT(maxDrift, 1e-7);
    EXPECT_LT(maxOmega, 1e-6);
  }
}

INSTANTIATE_TEST_SUITE_P(AllModels, RollingModels,
                         ::testing::Values(rolling::Model::Edem, rolling::Model::Cdt,
                                           rolling::Model::Epsd2),
                         [](const ::testing::TestParamInfo<rolling::Model>& info) {
                           return std::string(modelName(info.param));
                         });

}  // namespace
}  // namespace discsim
