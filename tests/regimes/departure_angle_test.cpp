// SPDX-License-Identifier: MIT
// DepartureAngleEstimator on hand-made rim arrangements with known answers, in a pan tilted at
// 50 deg whose base centre is off the world origin.
#include "regimes/departure_angle.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "regimes_test_util.h"

namespace discsim {
namespace {

using testutil::atPolar;
using testutil::Beads;
using testutil::kDiameter;
using testutil::kPanRadius;
using testutil::kRadius;
using testutil::tiltedPan;

constexpr double kOmega = 20.0 * 2.0 * std::numbers::pi / 60.0;  // 20 rpm
constexpr double kRim = kPanRadius - kRadius;                    // centre of a bead on the rim
constexpr double kExact = 1e-9;                                  // deg

/// Beads per 2-deg bin in one layer of touching beads on the rim (n_layer; s = 2.12 deg).
double layerBeads() { return 2.0 / (2.0 * std::asin(kRadius / kRim) / testutil::kDeg); }

/// Beads on the rim (touching it) at phi = from + (j + 1/2) step, j = 0, 1, ... while < to.
void rimArc(Beads& beads, const DiscGeometry& g, double from, double to, double step,
            double z = kRadius) {
  for (int j = 0;; ++j) {
    const double phi = from + (j + 0.5) * step;
    if (phi >= to) break;
    beads.add(atPolar(g, phi, kRim, z));
  }
}

TEST(DepartureAngle, AngleConventionMatchesThePanAndItsRotation) {
  for (double omega : {kOmega, -kOmega}) {
    const DiscSpec spec = tiltedPan(omega);
    const DiscGeometry g(spec);
    const DepartureAngleEstimator est(spec);
    const Eigen::Vector3d lowest = g.toWorld(Eigen::Vector3d(0.0, -kPanRadius, 0.0));
    // The lowest point of the rim is the lowest in the world, and phi = 0 there.
    for (int k = 1; k < 36; ++k) EXPECT_LT(lowest.z(), atPolar(g, 10.0 * k, kPanRadius, 0.0).z());
    EXPECT_NEAR(est.polarAngleDeg(lowest), 0.0, kExact);
    // phi = +90 deg is the end of the horizontal diameter where the wall moves up.
    const Eigen::Vector3d rising =
        g.toWorld(Eigen::Vector3d(omega > 0.0 ? kPanRadius : -kPanRadius, 0.0, 0.0));
    EXPECT_NEAR(est.polarAngleDeg(rising), 90.0, kExact);
    EXPECT_NEAR(g.toPan(rising).z(), 0.0, 1e-15);
    EXPECT_GT(g.wallVelocity(rising).z(), 0.1);
    EXPECT_NEAR(g.wallVelocity(rising).norm(), kOmega * kPanRadius, 1e-12);
  }
  EXPECT_EQ(DepartureAngleEstimator(tiltedPan(kOmega)).bins(), 180);
  EXPECT_NEAR(DepartureAngleEstimator(tiltedPan(kOmega), 7.0).binWidthDeg(), 360.0 / 51, 1e-12);
}

TEST(DepartureAngle, UniformArcEndingOnABinEdge) {
  const DiscSpec spec = tiltedPan(kOmega);
  const DiscGeometry g(spec);
  Beads beads;
  rimArc(beads, g, -40.0, 70.0, 0.5);  // 4 beads in each 2-deg bin from -40 to 70
  DepartureAngleEstimator est(spec);
  est.add(beads.snapshot());
  const DepartureAngleResult r = est.result();
  ASSERT_TRUE(r.valid);
  EXPECT_FALSE(r.centrifuging);
  EXPECT_NEAR(r.departureFromLowestDeg, 70.0, kExact);
  EXPECT_NEAR(r.departureFromHorizontalDeg, -20.0, kExact);
  EXPECT_NEAR(r.arcStartDeg, -40.0, kExact);
  EXPECT_NEAR(r.arcLengthDeg, 110.0, kExact);
  EXPECT_DOUBLE_EQ(r.meanRimBeads, 220.0);
  EXPECT_NEAR(r.layerBeads, 0.9445, 1e-4);
  EXPECT_NEAR(r.layerBeads, layerBeads(), 1e-12);
  EXPECT_NEAR(r.thresholdBeads, 0.5 * layerBeads(), 1e-12);
  EXPECT_DOUBLE_EQ(r.rimOccupancy, 55.0 / 180.0);
  EXPECT_EQ(r.samples, 1);
}

TEST(DepartureAngle, PartlyFilledEndBinsGiveTheExactEnd) {
  const DiscSpec spec = tiltedPan(kOmega);
  const DiscGeometry g(spec);
  {
    // 8 beads per bin; the bin [68, 70) half full (4 beads, above the threshold of 2); the bin
    // [-40, -38) three-quarters full.
    Beads beads;
    rimArc(beads, g, -39.5, 69.0, 0.25);
    DepartureAngleEstimator est(spec);
    est.add(beads.snapshot());
    const DepartureAngleResult r = est.result();
    EXPECT_NEAR(r.departureFromLowestDeg, 69.0, kExact);
    EXPECT_NEAR(r.departureFromHorizontalDeg, -21.0, kExact);
    EXPECT_NEAR(r.arcStartDeg, -39.5, kExact);
  }
  {
    // The bin [68, 70) holds 1 bead (68.125 deg), on (1 > T = 0.47): 1/8 of the bin is filled.
    Beads beads;
    rimArc(beads, g, -40.0, 68.25, 0.25);
    DepartureAngleEstimator est(spec);
    est.add(beads.snapshot());
    const DepartureAngleResult r = est.result();
    EXPECT_NEAR(r.departureFromLowestDeg, 68.25, kExact);
    EXPECT_NEAR(r.arcStartDeg, -40.0, kExact);
    EXPECT_NEAR(r.rimOccupancy, 55.0 / 180.0, 1e-15);
  }
  {
    // That bead in one snapshot of four: c = 0.25 < T, so the arc ends with the bin [66, 68) and
    // the next bin's filled fraction, 0.25 / 8, is added; likewise a bead at -41.875 deg in
    // another snapshot at the trailing end. A denser stretch (16 per bin at 0-10 deg) leaves the
    // arc's median level, c_ref = 8, unchanged.
    DepartureAngleEstimator est(spec);
    for (int m = 0; m < 4; ++m) {
      Beads beads;
      rimArc(beads, g, -40.0, m == 0 ? 68.25 : 68.0, 0.25);
      rimArc(beads, g, 0.0, 10.0, 0.25);
      if (m == 1) beads.add(atPolar(g, -41.875, kRim, kRadius));
      est.add(beads.snapshot());
    }
    const DepartureAngleResult r = est.result();
    EXPECT_NEAR(r.departureFromLowestDeg, 68.0 + 2.0 * 0.25 / 8.0, kExact);
    EXPECT_NEAR(r.arcStartDeg, -40.0 - 2.0 * 0.25 / 8.0, kExact);
    EXPECT_NEAR(r.rimOccupancy, 54.0 / 180.0, 1e-15);
    EXPECT_EQ(r.samples, 4);
  }
}

TEST(DepartureAngle, ReversedRotationMirrorsTheAngles) {
  Beads beads;
  rimArc(beads, DiscGeometry(tiltedPan(kOmega)), -40.0, 70.0, 0.5);
  DepartureAngleEstimator est(tiltedPan(-kOmega));  // same beads, pan spinning the other way
  est.add(beads.snapshot());
  const DepartureAngleResult r = est.result();
  EXPECT_NEAR(r.departureFromLowestDeg, 40.0, kExact);
  EXPECT_NEAR(r.departureFromHorizontalDeg, -50.0, kExact);
  EXPECT_NEAR(r.arcStartDeg, -70.0, kExact);
  // Omega = 0 counts as positive rotation.
  DepartureAngleEstimator still(tiltedPan(0.0));
  still.add(beads.snapshot());
  EXPECT_NEAR(still.result().departureFromLowestDeg, 70.0, kExact);
}

TEST(DepartureAngle, FullRingIsCentrifuging) {
  const DiscSpec spec = tiltedPan(kOmega);
  const DiscGeometry g(spec);
  Beads beads;
  rimArc(beads, g, -180.0, 180.0, 0.5);
  DepartureAngleEstimator est(spec);
  est.add(beads.snapshot());
  DepartureAngleResult r = est.result();
  EXPECT_TRUE(r.valid);
  EXPECT_TRUE(r.centrifuging);
  EXPECT_TRUE(std::isnan(r.departureFromLowestDeg));
  EXPECT_TRUE(std::isnan(r.departureFromHorizontalDeg));
  EXPECT_TRUE(std::isnan(r.arcStartDeg));
  EXPECT_DOUBLE_EQ(r.rimOccupancy, 1.0);
  // One empty bin (no bead in [100, 102)) and the ring is an arc ending at 100 deg.
  Beads gap;
  rimArc(gap, g, -180.0, 100.0, 0.5);
  rimArc(gap, g, 102.0, 180.0, 0.5);
  DepartureAngleEstimator est2(spec);
  est2.add(gap.snapshot());
  r = est2.result();
  EXPECT_FALSE(r.centrifuging);
  EXPECT_NEAR(r.departureFromLowestDeg, 100.0, kExact);
  EXPECT_NEAR(r.arcStartDeg, -258.0, kExact);  // the trailing end, unwrapped below the lowest point
}

TEST(DepartureAngle, OnlyRimTouchingBeadsInsideThePanCount) {
  const DiscSpec spec = tiltedPan(kOmega);
  const DiscGeometry g(spec);
  const double tol = 0.1 * kDiameter;
  Beads beads;
  rimArc(beads, g, -40.0, 70.0, 0.5);
  for (int j = 0; j < 200; ++j) {
    const double phi = 70.25 + 0.25 * j;                     // 70 .. 120 deg
    beads.add(atPolar(g, phi, kRim - 1.5 * tol, kRadius));   // too far from the rim
    beads.add(atPolar(g, phi, kRim, spec.depth + kRadius));  // above the lip
    beads.add(atPolar(g, phi, kRim, -0.5 * kRadius));        // below the base
    beads.add(atPolar(g, phi, kRim, kRadius), Eigen::Vector3d::Zero(), true);  // lost
    beads.add(atPolar(g, phi, 0.5 * kPanRadius, 3.0 * kRadius));               // inside the bed
  }
  // Within the tolerance: extends the arc to 80 deg (4 beads per bin, like the arc).
  for (int j = 0; j < 20; ++j) beads.add(atPolar(g, 70.25 + 0.5 * j, kRim - 0.5 * tol, kRadius));
  DepartureAngleEstimator est(spec);
  EXPECT_TRUE(est.touchesRim(atPolar(g, 0.0, kRim - 0.99 * tol, kRadius), kRadius));
  EXPECT_FALSE(est.touchesRim(atPolar(g, 0.0, kRim - 1.01 * tol, kRadius), kRadius));
  est.add(beads.snapshot());
  const DepartureAngleResult r = est.result();
  EXPECT_NEAR(r.departureFromLowestDeg, 80.0, kExact);
  EXPECT_NEAR(r.arcStartDeg, -40.0, kExact);
  EXPECT_DOUBLE_EQ(r.meanRimBeads, 240.0);
}

// Beads that only now and then touch the rim beyond the bed (flying onto it) are below the
// threshold; a thinned-out end of the bed above half a layer is kept by default and cut by the
// median criterion.
TEST(DepartureAngle, SparseBeadsBeyondTheBedAndTheThresholdChoice) {
  const DiscSpec spec = tiltedPan(kOmega);
  const DiscGeometry g(spec);
  {
    // 10 snapshots; in each, one bead in a different bin of 70-140 deg: 0.1 beads per bin there.
    DepartureAngleEstimator est(spec);
    for (int m = 0; m < 10; ++m) {
      Beads beads;
      rimArc(beads, g, -40.0, 70.0, 0.5);
      for (int b = m; b < 35; b += 10) beads.add(atPolar(g, 71.0 + 2.0 * b, kRim, kRadius));
      est.add(beads.snapshot());
    }
    const DepartureAngleResult r = est.result();
    EXPECT_NEAR(r.departureFromLowestDeg, 70.0 + 2.0 * 0.1 / 4.0, kExact);
    EXPECT_NEAR(r.arcStartDeg, -40.0, kExact);
  }
  {
    // 4 beads per bin up to 60 deg; 60-80 deg holds one bead per bin in one snapshot of two
    // (0.5 per bin, above T = 0.47 but below a quarter of the median level, 4).
    DepartureAngleEstimator byLayer(spec), byMedian(spec, 2.0, 0.1, 0.5, 0.25);
    for (int m = 0; m < 2; ++m) {
      Beads beads;
      rimArc(beads, g, -40.0, 60.0, 0.5);
      if (m == 0) rimArc(beads, g, 60.0, 80.0, 2.0);
      byLayer.add(beads.snapshot());
      byMedian.add(beads.snapshot());
    }
    EXPECT_NEAR(byLayer.result().departureFromLowestDeg, 78.0 + 2.0 * 0.5 / 4.0, kExact);
    EXPECT_NEAR(byMedian.result().thresholdBeads, 1.0, 1e-12);
    EXPECT_NEAR(byMedian.result().departureFromLowestDeg, 58.0 + 2.0 * (1.0 + 0.5 / 4.0), kExact);
  }
}

TEST(DepartureAngle, RimBeadsAllBelowTheThresholdGiveNoArc) {
  // A sparse bed whose few rim contacts wander: 20 snapshots with one rim bead each, each in a
  // different bin (0.05 beads per bin, below T = 0.47 everywhere). No arc, no departure angle,
  // and no crash (a run at FD 0.59 %, 20 rpm once hit this).
  const DiscSpec spec = tiltedPan(kOmega);
  const DiscGeometry g(spec);
  DepartureAngleEstimator est(spec);
  for (int m = 0; m < 20; ++m) {
    Beads beads;
    beads.add(atPolar(g, -30.0 + 4.0 * m, kRim, kRadius));
    est.add(beads.snapshot());
  }
  const DepartureAngleResult r = est.result();
  EXPECT_FALSE(r.valid);
  EXPECT_FALSE(r.centrifuging);
  EXPECT_TRUE(std::isnan(r.departureFromLowestDeg));
  EXPECT_EQ(r.rimOccupancy, 0.0);
  EXPECT_NEAR(r.meanRimBeads, 1.0, 1e-12);
}

TEST(DepartureAngle, MainArcIsTheOneAtOrNearestTheLowestPoint) {
  const DiscSpec spec = tiltedPan(kOmega);
  const DiscGeometry g(spec);
  {
    // A denser, separate arc of 8 beads per bin at 120-160 deg does not win.
    Beads beads;
    rimArc(beads, g, -40.0, 70.0, 0.5);
    rimArc(beads, g, 120.0, 160.0, 0.25);
    DepartureAngleEstimator est(spec);
    est.add(beads.snapshot());
    const DepartureAngleResult r = est.result();
    EXPECT_NEAR(r.departureFromLowestDeg, 70.0, kExact);
    EXPECT_NEAR(r.arcStartDeg, -40.0, kExact);
    EXPECT_NEAR(r.rimOccupancy, 75.0 / 180.0, 1e-15);
  }
  {
    // Neither arc contains the lowest point: the nearer one (10-80 deg) is the main arc.
    Beads beads;
    rimArc(beads, g, 10.0, 80.0, 0.5);
    rimArc(beads, g, -170.0, -20.0, 0.5);
    DepartureAngleEstimator est(spec);
    est.add(beads.snapshot());
    const DepartureAngleResult r = est.result();
    EXPECT_NEAR(r.departureFromLowestDeg, 80.0, kExact);
    EXPECT_NEAR(r.arcStartDeg, 10.0, kExact);
  }
  {
    // Two arcs equally far (10 deg) from the lowest point: the one holding more beads wins.
    Beads beads;
    rimArc(beads, g, 10.0, 40.0, 0.5);
    rimArc(beads, g, -60.0, -10.0, 0.5);
    DepartureAngleEstimator est(spec);
    est.add(beads.snapshot());
    const DepartureAngleResult r = est.result();
    EXPECT_NEAR(r.departureFromLowestDeg, -10.0, kExact);
    EXPECT_NEAR(r.arcStartDeg, -60.0, kExact);
  }
  {
    // One arc across +-180 deg (100 .. 200 deg): merged across the wrap-around, kept unwrapped.
    Beads beads;
    rimArc(beads, g, 100.0, 200.0, 0.5);
    DepartureAngleEstimator est(spec);
    est.add(beads.snapshot());
    const DepartureAngleResult r = est.result();
    EXPECT_NEAR(r.departureFromLowestDeg, 200.0, kExact);
    EXPECT_NEAR(r.arcStartDeg, 100.0, kExact);
    EXPECT_NEAR(r.arcLengthDeg, 100.0, kExact);
  }
}

// A layer of touching beads three high, carried along the rim by the wall: the ring advances by
// 1/M of the bead spacing s per snapshot over one spacing, and only the beads with phi in
// [-40, 70) are there (they join at -40 and leave at 70). Over the M snapshots the number of
// beads in a 2-deg bin inside the arc is the number of points of a lattice of spacing s / M in
// the bin, over M: 3 (w/s +- 1/M) = 2.86 +- 0.047 beads. So every arc bin, its median c_ref and
// in particular the bins at the ends agree within 3.3 %, the bins beyond are empty, and the
// estimator gives 68 + 2 min(1, c_e / c_ref) in [69.93, 70] and, mirrored, [-40, -39.93].
TEST(DepartureAngle, TimeAveragedMovingLayerOfTouchingBeads) {
  const DiscSpec spec = tiltedPan(kOmega);
  const DiscGeometry g(spec);
  const double s = 2.0 * std::asin(kRadius / kRim) / testutil::kDeg;  // 2.12 deg
  const int M = 64;
  DepartureAngleEstimator est(spec);
  Beads single;
  for (int m = 0; m < M; ++m) {
    Beads beads;
    for (int i = -100; i < 100; ++i) {
      const double phi = (i + static_cast<double>(m) / M) * s;
      if (phi < -40.0 || phi >= 70.0) continue;
      for (int layer = 0; layer < 3; ++layer)
        beads.add(atPolar(g, phi, kRim, kRadius + layer * kDiameter));
    }
    est.add(beads.snapshot());
    if (m == 0) single = beads;
  }
  const DepartureAngleResult r = est.result();
  EXPECT_EQ(r.samples, M);
  EXPECT_FALSE(r.centrifuging);
  EXPECT_NEAR(r.departureFromLowestDeg, 70.0, 0.1);
  EXPECT_NEAR(r.arcStartDeg, -40.0, 0.1);
  EXPECT_NEAR(r.meanRimBeads, 3.0 * 110.0 / s, 3.0);
  // One snapshot of that layer has empty bins (a bead spans more than a bin): the arc through
  // the lowest point stops well before 70 deg. This is why the estimator is time-averaged.
  DepartureAngleEstimator once(spec);
  once.add(single.snapshot());
  EXPECT_LT(once.result().departureFromLowestDeg, 69.0);
  once.reset();
  EXPECT_EQ(once.samples(), 0);
  EXPECT_FALSE(once.result().valid);
}

TEST(DepartureAngle, EmptyAndInconsistentInput) {
  DepartureAngleEstimator est(tiltedPan(kOmega));
  EXPECT_FALSE(est.result().valid);
  EXPECT_TRUE(std::isnan(est.result().departureFromLowestDeg));
  Beads beads;
  beads.add(Eigen::Vector3d::Zero());
  beads.radius.push_back(kRadius);
  EXPECT_THROW(est.add(beads.snapshot()), std::invalid_argument);
  EXPECT_THROW(DepartureAngleEstimator(tiltedPan(kOmega), 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace discsim
