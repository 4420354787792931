// Unit tests of each contact sub-model alone (pure functions).
#include <gtest/gtest.h>

#include <cmath>

#include "contact_model/contact_law.h"
#include "contact_model/registry.h"

namespace discsim {
namespace {

TEST(Mixing, StudyMaterialsFollowTheRules) {
  const Material glass = glassBeads(), steel = stainlessSteel();
  EXPECT_DOUBLE_EQ(glass.youngsModulus(), 2.0 * 1.0e6 * 1.22);  // E = 2G(1+nu)
  const double ePP =
      mixing::effectiveYoungs(glass.youngsModulus(), 0.22, glass.youngsModulus(), 0.22);
  EXPECT_NEAR(ePP, glass.youngsModulus() / (2.0 * (1.0 - 0.22 * 0.22)), 1e-6);
  // G* with the 1/G* = (2-nu_i)/G_i + (2-nu_j)/G_j rule equals the E form of the study's table.
  const double gStar = mixing::effectiveShear(glass.shearModulus, 0.22, steel.shearModulus, 0.30);
  const double gFromE = 1.0 / (2.0 * (2.0 - 0.22) * 1.22 / glass.youngsModulus() +
                               2.0 * (2.0 - 0.30) * 1.30 / steel.youngsModulus());
  EXPECT_NEAR(gStar / gFromE, 1.0, 1e-12);
  // A rigid wall drops out: E* = E/(1-nu^2).
  const Material rigid = Material::rigid();
  EXPECT_NEAR(mixing::effectiveYoungs(70e9, 0.3, rigid.youngsModulus(), 0.3), 70e9 / 0.91, 1.0);
  EXPECT_DOUBLE_EQ(mixing::effectiveRadius(2.0, 2.0), 1.0);
  EXPECT_DOUBLE_EQ(mixing::effectiveMass(1.0, 0.0), 1.0);  // fixed partner: m* = m
  EXPECT_GT(mixing::effectiveRadiusInConcaveCylinder(3e-3, 0.175), 3e-3);
}

TEST(HertzNormal, ForceAndStiffnessAreConsistent) {
  const double eStar = 1e9, rStar = 0.01, delta = 1e-5;
  const auto a = hertz::normal(eStar, rStar, delta);
  EXPECT_NEAR(a.force, 4.0 / 3.0 * eStar * std::sqrt(rStar) * std::pow(delta, 1.5), 1e-9 * a.force);
  // S_n = dF/d delta by central difference.
  const double h = 1e-9;
  const double numeric = (hertz::normal(eStar, rStar, delta + h).force -
                          hertz::normal(eStar, rStar, delta - h).force) /
                         (2 * h);
  EXPECT_NEAR(a.stiffness / numeric, 1.0, 1e-6);
  // Energy is the integral of the force: dU/d delta = F.
  const double dU =
      (hertz::energy(eStar, rStar, delta + h) - hertz::energy(eStar, rStar, delta - h)) / (2 * h);
  EXPECT_NEAR(dU / a.force, 1.0, 1e-6);
}

TEST(ViscousDamping, BetaFromRestitution) {
  EXPECT_DOUBLE_EQ(damping::betaFromRestitution(1.0), 0.0);
  const double b = damping::betaFromRestitution(0.5);
  EXPECT_NEAR(b, std::log(0.5) / std::sqrt(std::log(0.5) * std::log(0.5) + M_PI * M_PI), 1e-15);
  EXPECT_LT(b, 0.0);
  EXPECT_GT(damping::coefficient(b, 100.0, 2.0), 0.0);
  EXPECT_NEAR(damping::coefficient(b, 100.0, 2.0),
              -2.0 * std::sqrt(5.0 / 6.0) * b * std::sqrt(200.0), 1e-12);
}

TEST(MindlinTangential, SticksBelowAndSlidesAtTheCoulombLimit) {
  Eigen::Vector3d xi = Eigen::Vector3d::Zero();
  const Eigen::Vector3d vt(1e-3, 0, 0);
  auto r = mindlin::force(1000.0, 0.0, 10.0, vt, 1e-3, xi);  // spring 1e-6 m -> 1e-3 N
  EXPECT_FALSE(r.sliding);
  EXPECT_NEAR(r.force.x(), -1e-3, 1e-12);
  r = mindlin::force(1000.0, 0.0, 5e-4, vt, 1e-3, xi);  // limit 5e-4 N
  EXPECT_TRUE(r.sliding);
  EXPECT_NEAR(r.force.norm(), 5e-4, 1e-15);
  EXPECT_NEAR(xi.x(), 5e-7, 1e-18);  // spring reset to hold exactly the limit
}

TEST(MindlinTangential, RotationIntoNewPlaneKeepsLengthAndIsTangent) {
  Eigen::Vector3d xi(1e-6, 0, 0);
  const Eigen::Vector3d n = Eigen::Vector3d(0.1, 0, 1).normalized();
  mindlin::rotateIntoPlane(xi, n);
  EXPECT_NEAR(xi.norm(), 1e-6, 1e-18);
  EXPECT_NEAR(xi.dot(n), 0.0, 1e-20);
}

TEST(RollingFriction, EdemBudgetNeverReversesOmega) {
  Eigen::Vector3d w(1.0, 0, 0);
  rolling::applyEdemBudget(w, 1.0, 1.0, 0.5);  // removes 0.5 rad/s
  EXPECT_NEAR(w.x(), 0.5, 1e-15);
  rolling::applyEdemBudget(w, 1.0, 1.0, 10.0);  // would remove 10: stops at 0
  EXPECT_EQ(w.norm(), 0.0);
}

TEST(RollingFriction, CdtOpposesRelativeRollingAndIgnoresTwist) {
  const Eigen::Vector3d n(0, 0, 1);
  const Eigen::Vector3d wr = rolling::relativeRolling({1, 0, 5}, {0, 0, 0}, n);
  EXPECT_EQ(wr.z(), 0.0);
  const Eigen::Vector3d t = rolling::cdtTorque(0.1, 2.0, 0.5, wr, 0.0, 1e-3);
  EXPECT_NEAR(t.x(), -0.1, 1e-15);
}

TEST(RollingFriction, Epsd2SpringIsCappedAtMuFnR) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  const Eigen::Vector3d n(0, 0, 1), wr(1, 0, 0);
  for (int i = 0; i < 1000; ++i) rolling::epsd2Torque(0.1, 2.0, 0.5, 100.0, wr, n, 1e-3, m);
  EXPECT_NEAR(m.norm(), 0.1 * 2.0 * 0.5, 1e-12);
  EXPECT_LT(m.x(), 0.0);
}

TEST(Registry, ParsesKeywordsAndRejectsUnknown) {
  EXPECT_EQ(parseRollingModel("edem"), rolling::Model::Edem);
  EXPECT_EQ(parseRollingModel("cdt"), rolling::Model::Cdt);
  EXPECT_EQ(parseRollingModel("epsd2"), rolling::Model::Epsd2);
  EXPECT_THROW(parseRollingModel("epsd"), std::invalid_argument);
}

TEST(Materials, ValidationNamesTheParameter) {
  MaterialSet ms;
  ms.particleWall.restitution = 1.5;
  try {
    validate(ms);
    FAIL() << "expected a throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pw.restitution"), std::string::npos);
  }
}

}  // namespace
}  // namespace discsim
