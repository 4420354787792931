// SPDX-License-Identifier: MIT
// The particle classifier on hand-made beds of known shape and motion.
#include "regimes/regime_classifier.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>

#include "regimes_test_util.h"

namespace discsim {
namespace {

using testutil::Beads;
using testutil::kDeg;
using testutil::kDiameter;
using testutil::kPanRadius;
using testutil::kRadius;

constexpr double kOmega = 2.0;  // rad/s, about 19 rpm

/// World velocity of a pan-frame vector.
Eigen::Vector3d worldVector(const DiscGeometry& g, const Eigen::Vector3d& local) {
  return g.toWorld(local) - g.toWorld(Eigen::Vector3d::Zero());
}

/// One layer of beads on the base over the part of the pan where inside(x1, x2) holds: a ring
/// of touching beads against the rim (centres on rho = R - r) and a square lattice of spacing d
/// (neighbours touch) inside it; velocity(local position) in the pan frame.
Beads layer(const DiscGeometry& g, const std::function<bool(double, double)>& inside,
            const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& velocity,
            double ringPhase = 0.0) {
  Beads b;
  const double ring = kPanRadius - kRadius;
  const int count = static_cast<int>(std::floor(2.0 * std::numbers::pi * ring / kDiameter));
  for (int k = 0; k < count; ++k) {
    const double a = 2.0 * std::numbers::pi * k / count + ringPhase;
    const Eigen::Vector3d l(ring * std::cos(a), ring * std::sin(a), kRadius);
    if (inside(l.x(), l.y())) b.add(g.toWorld(l), worldVector(g, velocity(l)));
  }
  const double R = ring - kDiameter;
  for (double x = -R; x <= R; x += kDiameter)
    for (double y = -R; y <= R; y += kDiameter) {
      if (x * x + y * y > R * R || !inside(x, y)) continue;
      const Eigen::Vector3d l(x, y, kRadius);
      b.add(g.toWorld(l), worldVector(g, velocity(l)));
    }
  return b;
}

Eigen::Vector3d withWall(const Eigen::Vector3d& l) {
  return Eigen::Vector3d(-kOmega * l.y(), kOmega * l.x(), 0.0);
}

/// A flat bed below the line through (0, -h) rising at `angleDeg` towards +e1 (the rising side
/// for Omega > 0).
Beads segment(const DiscGeometry& g, double angleDeg, double h = 0.06,
              const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& v = withWall) {
  const double a = angleDeg * kDeg;
  return layer(
      g, [&](double x, double y) { return -std::sin(a) * x + std::cos(a) * (y + h) <= 0.0; }, v);
}

TEST(RegimeClassifier, FlatSegmentTurningWithTheWallRolls) {
  const DiscGeometry g(testutil::tiltedPan(kOmega));
  for (double angle : {20.0, 35.0}) {
    RegimeFeatureEstimator est(g.spec());
    const Beads b = segment(g, angle);
    for (int k = 0; k < 4; ++k) est.add(b.snapshot(), 0.05 * k);
    const RegimeFeatures f = est.result();
    EXPECT_NEAR(f.surfaceAngleDeg, angle, 1.0) << angle;
    EXPECT_LT(f.surfaceNonflatness, 0.02);
    EXPECT_NEAR(f.slipRatio, 0.0, 1e-9);
    EXPECT_EQ(f.freeFlightFraction, 0.0);
    EXPECT_LT(f.rimCoverage, 0.6);
    EXPECT_GT(f.rimCoverage, 0.2);
    EXPECT_NEAR(f.surfaceAngleStdDeg, 0.0, 1e-9);
    EXPECT_EQ(f.surfaceSamples, 4);
    EXPECT_EQ(classifyRegime(f).regime, FlowRegime::Rolling);
  }
}

TEST(RegimeClassifier, BedAtRestAgainstATurningWallSlips) {
  const DiscGeometry g(testutil::tiltedPan(kOmega));
  RegimeFeatureEstimator est(g.spec());
  const Beads b =
      segment(g, 0.0, 0.08, [](const Eigen::Vector3d&) { return Eigen::Vector3d::Zero(); });
  est.add(b.snapshot(), 0.0);
  est.add(b.snapshot(), 0.05);
  const RegimeFeatures f = est.result();
  EXPECT_NEAR(f.slipRatio, 1.0, 1e-9);
  EXPECT_EQ(f.rimCoverage, 0.0);  // nothing turns with the wall
  EXPECT_EQ(classifyRegime(f).regime, FlowRegime::Slipping);
  // Half the wall speed: slip 0.5.
  RegimeFeatureEstimator half(g.spec());
  half.add(segment(g, 0.0, 0.08,
                   [](const Eigen::Vector3d& l) -> Eigen::Vector3d { return 0.5 * withWall(l); })
               .snapshot(),
           0.0);
  EXPECT_NEAR(half.result().slipRatio, 0.5, 1e-9);
}

TEST(RegimeClassifier, RingHeldAgainstTheRimCentrifuges) {
  const DiscGeometry g(testutil::tiltedPan(kOmega));
  RegimeFeatureEstimator est(g.spec());
  const double inner = kPanRadius - 3.2 * kDiameter;
  // One layer of touching beads leaves a 2 deg bin empty now and then; the ring turns with the
  // wall between snapshots (by a quarter of the bead spacing here), which fills them.
  for (int k = 0; k < 4; ++k) {
    const Beads b = layer(
        g, [&](double x, double y) { return x * x + y * y >= inner * inner; }, withWall,
        0.25 * k * kDiameter / (kPanRadius - kRadius));
    est.add(b.snapshot(), 0.05 * k);
  }
  const RegimeFeatures f = est.result();
  EXPECT_GT(f.rimCoverage, 0.99);
  EXPECT_EQ(f.surfaceSamples, 0);  // no heap, no free surface
  const RegimeLabel label = classifyRegime(f);
  EXPECT_EQ(label.regime, FlowRegime::Centrifuging);
  EXPECT_NEAR(label.margin, std::log(f.rimCoverage / RegimeThresholds{}.centrifugingCoverage),
              1e-12);
}

TEST(RegimeClassifier, KidneyShapedSurfaceCascades) {
  const DiscGeometry g(testutil::tiltedPan(kOmega));
  RegimeFeatureEstimator est(g.spec());
  // Surface y = -0.05 + 0.035 sin(pi x / 0.14) + 0.3 x: an S across the bed.
  const Beads b = layer(
      g,
      [](double x, double y) {
        return y <= -0.05 + 0.035 * std::sin(std::numbers::pi * x / 0.14) + 0.3 * x;
      },
      withWall);
  est.add(b.snapshot(), 0.0);
  const RegimeFeatures f = est.result();
  EXPECT_GT(f.surfaceNonflatness, 0.08);
  EXPECT_EQ(classifyRegime(f).regime, FlowRegime::Cascading);
}

TEST(RegimeClassifier, BallisticFlyersCataractButJitterDoesNot) {
  const DiscGeometry g(testutil::tiltedPan(kOmega));
  const Eigen::Vector3d gravity(0, 0, -9.81);
  const Beads bed = segment(g, 30.0);
  const double dt = 0.05;
  // 200 beads on free parabolas (or, for `ballistic` false, accelerating against gravity) over
  // the middle of the pan, well clear of everything and of each other.
  auto flyers = [&](double t, bool ballistic) {
    Beads b = bed;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector3d x0 =
          g.toWorld(Eigen::Vector3d(-0.1 + 0.01 * (i % 20), -0.02 + 0.012 * (i / 20), 0.05));
      const Eigen::Vector3d v0(0.3 * u(rng), 0.3 * u(rng), 0.2 * u(rng));
      b.add(x0 + v0 * 1e-3 * t, v0 + (ballistic ? 1.0 : -1.0) * gravity * t);
    }
    return b;
  };
  RegimeFeatureEstimator fly(g.spec(), gravity), jitter(g.spec(), gravity);
  for (int k = 0; k < 3; ++k) {
    fly.add(flyers(k * dt, true).snapshot(), k * dt);
    jitter.add(flyers(k * dt, false).snapshot(), k * dt);
  }
  const RegimeFeatures f = fly.result(), j = jitter.result();
  const double n = static_cast<double>(bed.position.size() + 200);
  EXPECT_TRUE(f.ballisticChecked);
  EXPECT_NEAR(f.freeFlightFraction, 200.0 / n, 1e-12);
  EXPECT_EQ(classifyRegime(f).regime, FlowRegime::Cataracting);
  // Not ballistic between the snapshot pairs: only the last snapshot (one-snapshot test) counts.
  EXPECT_NEAR(j.freeFlightFraction, (200.0 / n) / 3.0, 1e-12);
}

TEST(RegimeClassifier, SurfaceAngleJumpingInTimeSlumps) {
  const DiscGeometry g(testutil::tiltedPan(kOmega));
  RegimeFeatureEstimator est(g.spec());
  for (int k = 0; k < 10; ++k) est.add(segment(g, k % 2 ? 20.0 : 32.0).snapshot(), 0.05 * k);
  const RegimeFeatures f = est.result();
  EXPECT_NEAR(f.surfaceAngleStdDeg, 6.0, 1.0);
  EXPECT_NEAR(f.surfaceAngleDeg, 26.0, 1.0);
  EXPECT_EQ(classifyRegime(f).regime, FlowRegime::Slumping);
}

TEST(RegimeClassifier, RulesMarginsAndJsonRoundTrip) {
  RegimeFeatures f;
  f.slipRatio = 0.1;
  f.rimCoverage = 0.5;
  f.freeFlightFraction = 0.001;
  f.surfaceNonflatness = 0.01;
  f.surfaceAngleStdDeg = 1.0;
  RegimeThresholds t;  // fixed here, whatever the defaults become
  t.centrifugingCoverage = 0.9;
  t.slippingSlip = 0.5;
  t.cataractingFreeFlight = 0.02;
  t.cascadingNonflatness = 0.05;
  t.slumpingAngleStd = 3.0;
  RegimeLabel l = classifyRegime(f, t);
  EXPECT_EQ(l.regime, FlowRegime::Rolling);
  // Log ratios to the thresholds: coverage ln(0.9 / 0.5) = 0.59, slip 1.61, free flight 3.0,
  // nonflatness 1.61, angle std ln 3 = 1.10: the nearest flip is to centrifuging.
  EXPECT_NEAR(l.margin, std::log(0.9 / 0.5), 1e-12);
  EXPECT_EQ(l.runnerUp, FlowRegime::Centrifuging);
  f.freeFlightFraction = 0.05;  // now cataracting; cascading would not follow below it
  l = classifyRegime(f, t);
  EXPECT_EQ(l.regime, FlowRegime::Cataracting);
  EXPECT_EQ(l.runnerUp, FlowRegime::Centrifuging);  // 0.59 < ln(0.05/0.02) = 0.92
  f.rimCoverage = RegimeFeatures::kNaN;
  l = classifyRegime(f, t);
  EXPECT_EQ(l.regime, FlowRegime::Cataracting);
  ASSERT_EQ(l.unmeasured.size(), 1u);
  EXPECT_EQ(l.unmeasured[0], "rim_coverage");
  EXPECT_NEAR(l.margin, std::log(0.05 / 0.02), 1e-12);
  EXPECT_EQ(l.runnerUp, FlowRegime::Rolling);

  const nlohmann::json j = regimeJson(f, l, t);
  EXPECT_EQ(j["label"], "cataracting");
  const RegimeFeatures back = regimeFeaturesFromJson(j["features"]);
  EXPECT_TRUE(std::isnan(back.rimCoverage));
  EXPECT_EQ(back.slipRatio, f.slipRatio);
  EXPECT_EQ(back.freeFlightFraction, f.freeFlightFraction);
  EXPECT_EQ(classifyRegime(back, t).regime, l.regime);
  EXPECT_THROW(regimeFeaturesFromJson(nlohmann::json::array()), std::invalid_argument);
}

}  // namespace
}  // namespace discsim
