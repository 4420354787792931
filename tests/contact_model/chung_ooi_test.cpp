// SPDX-License-Identifier: MIT
// Chung & Ooi (2011) benchmark tests 1-5 for the whole contact law, run through World (integrator,
// plane walls and the pair loop included). Reference numbers: shared/reference/
// contact-verification.md (Chung & Ooi, Granular Matter 13:643-656, doi 10.1007/s10035-011-0277-0,
// and the digitised curves of the Kratos / Yade benchmark suites).
//
// Frame used by every oblique test (tests 4 and 5): the plane is z = 0 with normal +z, the sphere
// moves along +x and down (v = (v_t, 0, -v_n)). Friction on the sphere then points along -x and
// acts at the contact point c = x - a n (a ~ R), so its torque (-a n) x (-F x) = +a F y spins the
// sphere about +y: omega_y > 0. The contact-point velocity is v + omega x (-R z) = (v_x - R
// omega_y) x, so that spin reduces the slip, as it must. The benchmark quotes the rebound spin with
// the opposite sign (negative, e.g. -63 rad/s at 85 deg), i.e. omega_benchmark = -omega_y, and its
// "v_t' + R omega'" is our contact-point velocity v_x' - R omega_y'.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <vector>

#include "contact_model/materials.h"
#include "physics/time_step.h"
#include "physics/world.h"

namespace discsim {
namespace {

using Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;

double sphereMass(double density, double radius) {
  return density * (4.0 / 3.0) * kPi * radius * radius * radius;
}

/// E* of a sphere against a rigid plane, by hand (not through the engine's mixing rules).
double rigidPlaneYoungs(double youngs, double poisson) {
  return youngs / (1.0 - poisson * poisson);
}

MaterialSet makeSet(const Material& particle, double restitution, double friction) {
  MaterialSet ms;
  ms.particle = particle;
  ms.wall = Material::rigid();
  ms.particleParticle = {restitution, friction, 0.0};  // mu_R = 0 throughout
  ms.particleWall = {restitution, friction, 0.0};
  return ms;
}

WorldSettings makeSettings(double dt, double impactSpeed) {
  WorldSettings s;
  s.timeStep = dt;
  s.gravity = Vector3d::Zero();
  s.forceTimeStep = false;  // dt must pass the engine's own check
  s.impactSpeed = impactSpeed;
  return s;
}

/// What one impact produced.
struct ImpactResult {
  double maxOverlap = 0.0;                      ///< (m)
  double maxForce = 0.0;                        ///< (N)
  double contactTime = 0.0;                     ///< from linearly interpolated entry and exit (s)
  Vector3d velocity = Vector3d::Zero();         ///< rebound velocity of (the first) sphere (m/s)
  Vector3d angularVelocity = Vector3d::Zero();  ///< rebound spin (rad/s)
  double kineticBefore = 0.0, kineticAfter = 0.0;  ///< translational + rotational (J)
  bool separated = false;
};

/// Steps until the contact measured by `overlapOf` has begun and ended. overlapOf(world) is the
/// signed overlap (> 0 in contact) at the positions the forces of the last step were computed at.
template <class Overlap, class Force>
ImpactResult runImpact(World& w, double dt, long maxSteps, Overlap overlapOf, Force forceOf) {
  ImpactResult r;
  r.kineticBefore = 0.0;
  const ParticleStore& p = w.particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    r.kineticBefore += 0.5 * p.mass[i] * p.velocity[i].squaredNorm() +
                       0.5 * p.inertia[i] * p.angularVelocity[i].squaredNorm();
  double previous = overlapOf(w);
  double entry = -1.0;
  for (long k = 1; k <= maxSteps; ++k) {
    w.step();
    const double now = overlapOf(w);
    const double t = w.time();
    if (entry < 0.0 && now > 0.0) entry = t - dt * now / (now - previous);
    if (entry >= 0.0) {
      r.maxOverlap = std::max(r.maxOverlap, now);
      r.maxForce = std::max(r.maxForce, forceOf(w));
      if (now <= 0.0) {
        // The step in which the overlap became <= 0 applied no contact force in its second half
        // kick; its first half kick used the last contact force, so the velocities are final.
        const double exit = t - dt * now / (now - previous);  // now <= 0 < previous
        r.contactTime = exit - entry;
        r.separated = true;
        break;
      }
    }
    previous = now;
  }
  r.velocity = p.velocity[0];
  r.angularVelocity = p.angularVelocity[0];
  r.kineticAfter = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    r.kineticAfter += 0.5 * p.mass[i] * p.velocity[i].squaredNorm() +
                      0.5 * p.inertia[i] * p.angularVelocity[i].squaredNorm();
  return r;
}

/// A sphere of radius R hitting the rigid plane z = 0 with velocity (vt, 0, -vn).
/// dt = (Hertz contact time at vn) / stepsPerContact.
ImpactResult planeImpact(const Material& m, double radius, double vt, double vn, double restitution,
                         double friction, double stepsPerContact, double* dtOut = nullptr) {
  const double eStar = rigidPlaneYoungs(m.youngsModulus(), m.poissonRatio);
  const double tc = hertzContactTime(eStar, radius, sphereMass(m.density, radius), vn);
  const double dt = tc / stepsPerContact;
  if (dtOut) *dtOut = dt;
  World w(makeSet(m, restitution, friction), makeSettings(dt, vn));
  w.particles().add(Vector3d(0.0, 0.0, radius + 2.5 * vn * dt), radius, m.density,
                    Vector3d(vt, 0.0, -vn));
  w.addPlane(PlaneWall{Vector3d::Zero(), Vector3d::UnitZ()});
  return runImpact(
      w, dt, static_cast<long>(50 * stepsPerContact),
      [radius](const World& ww) { return radius - ww.particles().position[0].z(); },
      [](const World& ww) { return ww.diagnostics().maxForcePW; });
}

// ---------------------------------------------------------------------------------------------
// Tests 1 and 2: elastic normal impact, Hertz closed forms.

struct HertzCase {
  const char* name;
  double youngs, poisson, density, radius, speed;  // speed: of each sphere (test 1) / of the sphere
  double refOverlap, refForce, refTime;            // tabulated: m, N, s
};

struct ClosedForm {
  double overlap, force, time;
};

ClosedForm hertzClosedForm(double eStar, double rStar, double mStar, double v) {
  const double delta = hertzMaxOverlap(eStar, rStar, mStar, v);
  // Independent evaluation by hand of the same closed form, so a broken helper is caught too.
  const double byHand = std::pow(15.0 * mStar * v * v / (16.0 * eStar * std::sqrt(rStar)), 0.4);
  EXPECT_NEAR(delta, byHand, 1e-12 * byHand);
  EXPECT_NEAR(hertzContactTime(eStar, rStar, mStar, v), 2.943 * byHand / v, 1e-12 * byHand / v);
  return {delta, (4.0 / 3.0) * eStar * std::sqrt(rStar) * std::pow(delta, 1.5), 2.943 * delta / v};
}

void expectClosedFormMatchesTable(const HertzCase& c, const ClosedForm& cf) {
  // The table prints 3-4 significant figures: agreement to ~0.5 %.
  EXPECT_NEAR(cf.overlap, c.refOverlap, 0.005 * c.refOverlap) << c.name;
  EXPECT_NEAR(cf.force, c.refForce, 0.005 * c.refForce) << c.name;
  EXPECT_NEAR(cf.time, c.refTime, 0.005 * c.refTime) << c.name;
}

void expectImpactMatchesClosedForm(const HertzCase& c, const ClosedForm& cf, const ImpactResult& r,
                                   double approachSpeed, double reboundSpeed) {
  std::printf(
      "[%s] delta_max %.4g um (closed %.4g, table %.4g)  F_max %.5g kN (closed %.5g, "
      "table %.5g)  t_c %.4g us (closed %.4g, table %.4g)  rebound/approach %.6f\n",
      c.name, r.maxOverlap * 1e6, cf.overlap * 1e6, c.refOverlap * 1e6, r.maxForce * 1e-3,
      cf.force * 1e-3, c.refForce * 1e-3, r.contactTime * 1e6, cf.time * 1e6, c.refTime * 1e6,
      reboundSpeed / approachSpeed);
  ASSERT_TRUE(r.separated) << c.name;
  EXPECT_NEAR(r.maxOverlap, cf.overlap, 0.005 * cf.overlap) << c.name;
  EXPECT_NEAR(r.maxForce, cf.force, 0.005 * cf.force) << c.name;
  EXPECT_NEAR(r.contactTime, cf.time, 0.005 * cf.time) << c.name;
  // e = 1: no energy lost, the rebound speed equals the approach speed.
  EXPECT_NEAR(reboundSpeed, approachSpeed, 0.005 * approachSpeed) << c.name;
}

/// Test 1: two equal spheres, each at `speed` towards the other (relative speed 2 * speed).
void runHeadOn(const HertzCase& c) {
  const Material m = Material::fromYoungs(c.name, c.youngs, c.poisson, c.density);
  const double mass = sphereMass(c.density, c.radius);
  const double v = 2.0 * c.speed;                                         // relative approach speed
  const double eStar = c.youngs / (2.0 * (1.0 - c.poisson * c.poisson));  // two equal bodies
  const ClosedForm cf = hertzClosedForm(eStar, 0.5 * c.radius, 0.5 * mass, v);
  expectClosedFormMatchesTable(c, cf);

  const double dt = cf.time / 2000.0;
  World w(makeSet(m, 1.0, 0.0), makeSettings(dt, v));
  const double gap = 2.5 * v * dt;
  w.particles().add(Vector3d(-(c.radius + 0.5 * gap), 0, 0), c.radius, c.density,
                    Vector3d(c.speed, 0, 0));
  w.particles().add(Vector3d(c.radius + 0.5 * gap, 0, 0), c.radius, c.density,
                    Vector3d(-c.speed, 0, 0));
  const double sum = 2.0 * c.radius;
  const ImpactResult r = runImpact(
      w, dt, 100000,
      [sum](const World& ww) {
        return sum - (ww.particles().position[0] - ww.particles().position[1]).norm();
      },
      [](const World& ww) { return ww.diagnostics().maxForcePP; });
  const double rebound = w.particles().velocity[1].x() - w.particles().velocity[0].x();
  expectImpactMatchesClosedForm(c, cf, r, v, rebound);
  // Momentum is conserved exactly by the pair force.
  EXPECT_NEAR(w.particles().velocity[0].x() + w.particles().velocity[1].x(), 0.0, 1e-9 * c.speed);
}

/// Test 2: a sphere on a rigid plane at `speed`.
void runOnPlane(const HertzCase& c) {
  const Material m = Material::fromYoungs(c.name, c.youngs, c.poisson, c.density);
  const double mass = sphereMass(c.density, c.radius);
  const double eStar = rigidPlaneYoungs(c.youngs, c.poisson);
  const ClosedForm cf = hertzClosedForm(eStar, c.radius, mass, c.speed);
  expectClosedFormMatchesTable(c, cf);
  double dt = 0.0;
  const ImpactResult r = planeImpact(m, c.radius, 0.0, c.speed, 1.0, 0.0, 2000.0, &dt);
  EXPECT_NEAR(dt, cf.time / 2000.0, 1e-9 * dt);
  expectImpactMatchesClosedForm(c, cf, r, c.speed, r.velocity.z());
}

TEST(ChungOoi, Test1HeadOnGlass) {
  runHeadOn({"glass", 48e9, 0.20, 2800, 0.010, 10.0, 274.1e-6, 10.70e3, 40.3e-6});
}

TEST(ChungOoi, Test1HeadOnLimestone) {
  runHeadOn({"limestone", 20e9, 0.25, 2500, 0.010, 10.0, 368.3e-6, 7.108e3, 54.2e-6});
}

TEST(ChungOoi, Test2SphereOnPlaneAlAlloy) {
  runOnPlane({"Al alloy", 70e9, 0.30, 2699, 0.10, 0.2, 49.7e-6, 11.37e3, 732e-6});
}

TEST(ChungOoi, Test2SphereOnPlaneMgAlloy) {
  runOnPlane({"Mg alloy", 40e9, 0.35, 1800, 0.10, 0.2, 52.1e-6, 7.233e3, 767e-6});
}

// ---------------------------------------------------------------------------------------------
// Test 3: normal impact with damping; achieved restitution against the input.
// The achieved e depends on whether the normal force may pull near the end of the rebound
// (contact_law.h): with the plain sum F_n - c_n v_n the Hertz + delta^(1/4)-damping equation has
// an e that follows the input closely; clipping the sum at zero ends the contact early and raises
// e, the more so the lower e. The table printed here is the published drift; e >= 0.25 must stay
// within 3 % of the input, 0.054 is only reported.

TEST(ChungOoi, Test3RestitutionSweepAlOxide) {
  const Material alumina = Material::fromYoungs("Al oxide", 380e9, 0.23, 4000);
  const double radius = 2.5e-3, speed = 3.9;
  const std::vector<double> inputs{0.054, 0.25, 0.5, 0.69, 0.75, 0.9, 0.946};
  std::printf("[Test 3] Al oxide on rigid plane, %.1f m/s, mu = 0\n", speed);
  std::printf("  e input   e measured   rel. error   t_c (us)\n");
  for (const double e : inputs) {
    const ImpactResult r = planeImpact(alumina, radius, 0.0, speed, e, 0.0, 1000.0);
    ASSERT_TRUE(r.separated) << "e = " << e;
    const double measured = r.velocity.z() / speed;
    const double error = (measured - e) / e;
    std::printf("  %7.3f   %10.4f   %+9.2f%%   %8.4f\n", e, measured, 100.0 * error,
                r.contactTime * 1e6);
    // Purely normal impact: nothing tangential and no spin may appear.
    EXPECT_NEAR(r.velocity.x(), 0.0, 1e-12);
    EXPECT_NEAR(r.angularVelocity.norm(), 0.0, 1e-9);
    if (e >= 0.25) {
      EXPECT_NEAR(measured, e, 0.03 * e) << "input e = " << e;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Test 4: oblique impact at constant speed, incident angle varied.

struct ObliqueRow {
  double angleDeg, etAlOxide, etAlAlloy, omegaAlOxide, reboundAngleDeg;
};

const std::vector<ObliqueRow>& obliqueTable() {
  static const std::vector<ObliqueRow> rows{
      {5, 0.948, 0.899, -19.3, 3.76},  {10, 0.687, 0.671, -213, -1.56},
      {15, 0.624, 0.613, -378, -5.54}, {20, 0.616, 0.609, -511, -7.54},
      {25, 0.634, 0.633, -599, -7.54}, {30, 0.684, 0.683, -617, -3.55},
      {35, 0.737, 0.736, -582, 3.43},  {40, 0.781, 0.780, -545, 11.57},
      {50, 0.845, 0.844, -457, 29.35}, {60, 0.893, 0.891, -357, 47.79},
      {70, 0.932, 0.932, -246, 64.58}, {80, 0.966, 0.966, -126, 78.70},
      {85, 0.983, 0.983, -63, 84.52}};
  return rows;
}

void runObliqueSweep(const Material& m, bool alOxide) {
  const double radius = 2.5e-3, speed = 3.9, mu = 0.092, e = 0.98;
  // Tolerance on the Al oxide rebound spin, fixed before any result was seen: the table gives
  // 2-3 significant figures read from a published curve, and the spin is tied to e_t by angular
  // momentum about the contact point (R dw = -(5/2) dv_t), so the e_t tolerance of 0.04 alone
  // would allow up to 2.5 * 0.04 * v_t / R ~ 80 rad/s at 30 deg. We ask for more: 5 % of the
  // reference or 15 rad/s (the digitising resolution near zero), whichever is larger.
  auto omegaTolerance = [](double ref) { return std::max(0.05 * std::abs(ref), 15.0); };
  std::printf("[Test 4] %s, %.1f m/s, mu %.3f, e %.2f, R %.1f mm\n", m.name.c_str(), speed, mu, e,
              radius * 1e3);
  std::printf(
      "  angle   e_t meas  e_t ref   theta' meas  theta' ref   omega' meas  omega' ref"
      "   KE after/before\n");
  for (const ObliqueRow& row : obliqueTable()) {
    const double a = row.angleDeg * kPi / 180.0;
    const double vt = speed * std::sin(a), vn = speed * std::cos(a);
    const ImpactResult r = planeImpact(m, radius, vt, vn, e, mu, 1000.0);
    ASSERT_TRUE(r.separated) << row.angleDeg;
    const double et = r.velocity.x() / vt;
    const double omegaBenchmark = -r.angularVelocity.y();  // see the convention at the top
    const double patch =
        r.velocity.x() - radius * r.angularVelocity.y();  // v_t' + R w' (benchmark)
    const double theta = std::atan2(patch, r.velocity.z()) * 180.0 / kPi;
    const double etRef = alOxide ? row.etAlOxide : row.etAlAlloy;
    std::printf("  %5.1f   %7.3f   %7.3f   %10.2f   %10.2f   %10.1f   %10.1f   %.6f\n",
                row.angleDeg, et, etRef, theta, row.reboundAngleDeg, omegaBenchmark,
                alOxide ? row.omegaAlOxide : std::numeric_limits<double>::quiet_NaN(),
                r.kineticAfter / r.kineticBefore);
    EXPECT_NEAR(et, etRef, 0.04) << m.name << " e_t at " << row.angleDeg << " deg";
    EXPECT_NEAR(theta, row.reboundAngleDeg, 3.0)
        << m.name << " theta' at " << row.angleDeg << " deg";
    if (alOxide) {
      EXPECT_NEAR(omegaBenchmark, row.omegaAlOxide, omegaTolerance(row.omegaAlOxide))
          << "omega' at " << row.angleDeg << " deg";
    }
    // The spin must come from the tangential impulse alone: I dw_y = -a m dv_x with the arm
    // a = R - delta/2 >= R - delta_max/2, so the ratio is 1 within delta_max/(2R) (< 0.3 % here).
    const double spinImpulse = 0.4 * radius * r.angularVelocity.y();  // I w_y / (m R)
    EXPECT_NEAR(spinImpulse, -(r.velocity.x() - vt), 0.01 * std::abs(r.velocity.x() - vt) + 1e-12)
        << m.name << " angular momentum about the contact point at " << row.angleDeg << " deg";
    // The normal rebound is governed by e alone (mu does not feed back on the normal force).
    EXPECT_NEAR(r.velocity.z() / vn, e, 0.03 * e) << row.angleDeg;
    // No energy gain at grazing frictional incidence.
    if (row.angleDeg >= 60.0) {
      EXPECT_LE(r.kineticAfter, r.kineticBefore * (1.0 + 1e-12))
          << m.name << " kinetic energy gained at " << row.angleDeg << " deg";
    }
  }
}

TEST(ChungOoi, Test4ObliqueAlOxide) {
  runObliqueSweep(Material::fromYoungs("Al oxide", 380e9, 0.23, 4000), true);
}

TEST(ChungOoi, Test4ObliqueAlAlloy) {
  runObliqueSweep(Material::fromYoungs("Al alloy", 70e9, 0.33, 2700), false);
}

// ---------------------------------------------------------------------------------------------
// Test 5: constant normal speed, tangential speed varied (steel, mu 0.3, e = 1).
//
// Sign derivation (frame at the top of the file). In gross sliding the friction impulse is
// J_t = mu J_n = mu m v_n (1 + e) along -x for the whole contact, so
//   v_x' = v_t - mu v_n (1+e),   I w_y' = R J_t  =>  R w_y' = (5/2) mu v_n (1+e),
//   contact point: v_x' - R w_y' = v_t - (7/2) mu v_n (1+e).
// With x = v_t/(mu v_n), y1 = (v_x' - R w_y')/(mu v_n) and y2 = -R w_y'/(mu v_n), e = 1 gives
// y1 = x - 7 and y2 = -5: the benchmark's plateau -(5/2)(1+e). (The benchmark's own axes are
// mirrored, x = -v_t/(mu v_n); shapes and magnitudes are what we compare.)

struct SlidingRow {
  double x, y1, y2;
};

TEST(ChungOoi, Test5TangentialSpeedSweepSteel) {
  // What is asserted is what the issue asks of test 5: the normalised curves have the reference
  // shape and reach the gross-sliding plateau. The digitised list's values at x = 1..5 are printed
  // beside ours but not asserted: they contradict the same reference file elsewhere. Its own
  // gross-sliding criterion tan(theta) > (7/2) mu (1 + e) puts the plateau at x > 7 for e = 1, yet
  // the list has y2 = -5 and y1 = x - 7 already at x = 5; and its test-4 table (which this model
  // matches, see Test4*) converted to x = tan(theta)/mu gives (x, y1, y2) = (1.92, -0.29, -1.51),
  // (3.96, -1.41, -3.79), (5.07, -1.41, -4.61), i.e. our curve, not the list (-1.53, -2.52 at x=2).
  const Material steel = Material::fromYoungs("steel", 200e9, 0.30, 7800);
  const double radius = 0.01, vn = 5.0, mu = 0.3;
  const std::vector<SlidingRow> reference{
      {1.0, -0.75, -1.25}, {2.0, -1.53, -2.52}, {3.0, -2.44, -3.90}, {4.0, -2.79, -4.84},
      {5.0, -2.0, -5.0},   {6.0, -1.01, -5.0},  {10.0, 3.01, -5.0}};
  const std::vector<double> xs{0.5, 1, 1.5, 2, 2.5, 3, 3.5, 4, 4.5, 5, 5.5, 6, 6.5, 7.5, 8, 10};
  std::printf("[Test 5] steel, v_n %.1f m/s, mu %.2f, e 1, R %.0f mm\n", vn, mu, radius * 1e3);
  std::printf("     x    y1 meas   y1 ref    y2 meas   y2 ref   KE after/before\n");
  std::vector<double> y1s, y2s;
  for (const double x : xs) {
    const double vt = x * mu * vn;
    const ImpactResult r = planeImpact(steel, radius, vt, vn, 1.0, mu, 1000.0);
    ASSERT_TRUE(r.separated) << x;
    const double rw = radius * r.angularVelocity.y();
    const double y1 = (r.velocity.x() - rw) / (mu * vn);
    const double y2 = -rw / (mu * vn);
    y1s.push_back(y1);
    y2s.push_back(y2);
    const auto ref = std::find_if(reference.begin(), reference.end(),
                                  [x](const SlidingRow& row) { return row.x == x; });
    if (ref != reference.end())
      std::printf("  %5.1f   %7.3f   %7.2f   %7.3f   %7.2f   %.6f\n", x, y1, ref->y1, y2, ref->y2,
                  r.kineticAfter / r.kineticBefore);
    else
      std::printf("  %5.1f   %7.3f       -     %7.3f       -     %.6f\n", x, y1, y2,
                  r.kineticAfter / r.kineticBefore);
    if (x > 7.0) {  // gross sliding: the plateau and the rigid-body patch velocity
      EXPECT_NEAR(y2, -5.0, 0.05) << "gross-sliding spin plateau at x = " << x;
      EXPECT_NEAR(y1, x - 7.0, 0.1) << "gross-sliding patch velocity at x = " << x;
    }
    if (ref != reference.end() && x >= 6.0) {  // where the list is self-consistent
      EXPECT_NEAR(y1, ref->y1, 0.1) << x;
      EXPECT_NEAR(y2, ref->y2, 0.1) << x;
    }
    // e = 1 and friction can only dissipate.
    EXPECT_LE(r.kineticAfter, r.kineticBefore * (1.0 + 1e-9)) << x;
    EXPECT_NEAR(r.velocity.z(), vn, 0.005 * vn) << x;
  }
  // Shape: y2 falls monotonically onto the plateau; y1 is negative in the partial-slip range,
  // has one minimum between x = 3 and x = 6 (the list's is at x = 4) and then rises as x - 7.
  for (std::size_t k = 1; k < xs.size(); ++k) EXPECT_LE(y2s[k], y2s[k - 1] + 1e-9) << xs[k];
  const auto minimum = std::min_element(y1s.begin(), y1s.end());
  const double xMin = xs[static_cast<std::size_t>(minimum - y1s.begin())];
  EXPECT_GT(xMin, 3.0);
  EXPECT_LT(xMin, 6.0);
  for (std::size_t k = 0; k < xs.size(); ++k) {
    if (xs[k] >= 2.0 && xs[k] <= 6.0) {
      EXPECT_LT(y1s[k], 0.0) << xs[k];
    }
  }
}

}  // namespace
}  // namespace discsim
