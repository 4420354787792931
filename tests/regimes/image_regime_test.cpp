// SPDX-License-Identifier: MIT
// The image classifier on synthetic bed masks of known geometry (regimes/image_regime.h): a
// circular segment (rolling), a kidney (cascading), a ring (centrifuging), scattered beads in
// flight (cataracting); the departure angle within 1 deg of the segment's end on the rim, the
// surface angle that of its chord, the wetted arc its rim arc; and the IoU of
// regimes/mask_compare.h.
#include "regimes/image_regime.h"

#include <gtest/gtest.h>

#include <cmath>

#include "image_test_util.h"
#include "regimes/mask_compare.h"

namespace discsim {
namespace {

using testutil::kidneyMask;
using testutil::rimPoint;
using testutil::ringMask;
using testutil::scatteredBeads;
using testutil::segmentMask;

/// Angle of the chord from rim angle a to b against the X axis, in (-90, 90] deg.
double chordAngle(double a, double b) {
  const cv::Point2d p = rimPoint(a), q = rimPoint(b);
  double t = std::atan2(q.y - p.y, q.x - p.x) / testutil::kRad;
  if (t > 90) t -= 180;
  if (t <= -90) t += 180;
  return t;
}

struct Segment {
  double start, end;
};

class SegmentTest : public ::testing::TestWithParam<Segment> {};

TEST_P(SegmentTest, IsRollingWithTheSegmentsAngles) {
  const auto [start, end] = GetParam();
  const ImageRegime r = analyseBedMask(segmentMask(start, end));
  EXPECT_EQ(r.label, FlowRegime::Rolling);
  EXPECT_NEAR(r.angles.departureFromLowestDeg, end, 1.0);
  EXPECT_NEAR(r.angles.departureFromHorizontalDeg, end - 90.0, 1.0);
  EXPECT_NEAR(r.angles.arcStartDeg, start, 1.0);
  EXPECT_NEAR(r.angles.wettedArcDeg, end - start, 2.0);
  EXPECT_NEAR(r.angles.surfaceAngleDeg, chordAngle(start, end), 1.0);
  EXPECT_FALSE(r.angles.ring);
  EXPECT_LT(r.features.surfaceBend, 0.5 * kBendMin);
  EXPECT_EQ(r.features.flyingBlobs, 0);
  EXPECT_GT(r.features.centroidX, 0.0);  // carried up on the rising side
}

// Ends anywhere within a bin (0.5 deg): 97.3, 121.85, ... and a bed reaching past the top.
INSTANTIATE_TEST_SUITE_P(Angles, SegmentTest,
                         ::testing::Values(Segment{-30.0, 97.3}, Segment{-45.2, 121.85},
                                           Segment{-10.6, 60.4}, Segment{-60.0, 150.15},
                                           Segment{5.3, 80.7}));

TEST(ImageRegime, MirroredSegmentMeasuresTheSameAnglesAfterMirroring) {
  // A bed on the left of the lowest point is a cw pan's bed: mirrored, it is the ccw one.
  const cv::Mat left = segmentMask(-97.3, 30.0);
  const ImageRegime raw = analyseBedMask(left);
  EXPECT_LT(raw.features.centroidX, 0.0);
  const ImageRegime r = analyseBedMask(mirrorCanonical(left));
  EXPECT_NEAR(r.angles.departureFromLowestDeg, 97.3, 1.0);
  EXPECT_NEAR(r.angles.arcStartDeg, -30.0, 1.0);
}

TEST(ImageRegime, KidneyIsCascadingWithTheSameRimEnds) {
  const cv::Mat kidney = kidneyMask(-40.0, 115.0, 0.3);
  const ImageRegime r = analyseBedMask(kidney);
  EXPECT_EQ(r.label, FlowRegime::Cascading);
  EXPECT_GT(r.features.surfaceBend, kBendMin);
  EXPECT_NEAR(r.angles.departureFromLowestDeg, 115.0, 1.0);
  EXPECT_NEAR(r.angles.arcStartDeg, -40.0, 1.0);
  // The same rim ends with a flat surface: rolling, and the kidney holds less of the disc.
  const ImageRegime flat = analyseBedMask(segmentMask(-40.0, 115.0));
  EXPECT_EQ(flat.label, FlowRegime::Rolling);
  EXPECT_LT(r.features.bedFraction, flat.features.bedFraction);
}

TEST(ImageRegime, RingIsCentrifugingWithNoDeparture) {
  const ImageRegime r = analyseBedMask(ringMask(0.85));
  EXPECT_EQ(r.label, FlowRegime::Centrifuging);
  EXPECT_TRUE(r.angles.ring);
  EXPECT_TRUE(std::isnan(r.angles.departureFromLowestDeg));
  EXPECT_DOUBLE_EQ(r.angles.wettedArcDeg, 360.0);
  EXPECT_GE(r.features.rimCoverage, kRingCoverage);
  EXPECT_NEAR(r.features.centroidX, 0.0, 0.01);
}

TEST(ImageRegime, RingWithAGapIsNotCentrifuging) {
  // A ring broken over 60 deg near the top: the rim is not covered all round.
  const cv::Mat broken = ringMask(0.85) & testutil::maskOf([](double X, double Y) {
                           return !(Y > 0 && std::abs(std::atan2(X, Y)) < 30 * testutil::kRad);
                         });
  const ImageRegime r = analyseBedMask(broken);
  EXPECT_NE(r.label, FlowRegime::Centrifuging);
  EXPECT_NEAR(r.features.rimCoverage, 300.0 / 360.0, 0.01);
  EXPECT_NEAR(r.angles.departureFromLowestDeg, 150.0, 1.0);
  EXPECT_NEAR(r.angles.arcStartDeg, -150.0, 1.0);
}

TEST(ImageRegime, ScatteredFlyingBeadsAreCataracting) {
  const cv::Mat bed = segmentMask(-20.0, 130.0);
  // 40 beads of the study's size (radius 3.6 canonical px) thrown across the upper disc.
  const cv::Mat flying = scatteredBeads(40, 3.6, 100.0, 260.0, bed);
  const ImageRegime r = analyseBedMask(bed, flying);
  EXPECT_EQ(r.label, FlowRegime::Cataracting);
  EXPECT_EQ(r.features.flyingBlobs, 40);
  EXPECT_NEAR(r.angles.departureFromLowestDeg, 130.0, 1.0);
  // A couple of stray beads are not a curtain.
  const ImageRegime few = analyseBedMask(bed, scatteredBeads(2, 3.6, 100.0, 260.0, bed));
  EXPECT_EQ(few.label, FlowRegime::Rolling);
}

TEST(ImageRegime, BadMasksAreRefused) {
  EXPECT_THROW(analyseBedMask(cv::Mat::zeros(100, 100, CV_8U)), std::invalid_argument);
  EXPECT_THROW(analyseBedMask(cv::Mat::zeros(kCanonicalSize, kCanonicalSize, CV_8U)),
               std::invalid_argument);
}

TEST(MaskCompare, IouOfKnownOverlaps) {
  const cv::Mat a = segmentMask(-30.0, 100.0);
  EXPECT_DOUBLE_EQ(maskIoU(a, a), 1.0);
  const cv::Mat ring = ringMask(0.9);
  const cv::Mat inner = testutil::maskOf([](double X, double Y) { return X * X + Y * Y < 0.81; });
  EXPECT_DOUBLE_EQ(maskIoU(ring, inner), 0.0);
  // Two half discs at right angles overlap in a quarter: IoU = (1/4) / (3/4) = 1/3.
  const cv::Mat right = testutil::maskOf([](double X, double) { return X > 0; });
  const cv::Mat lower = testutil::maskOf([](double, double Y) { return Y < 0; });
  EXPECT_NEAR(maskIoU(right, lower), 1.0 / 3.0, 0.01);
  EXPECT_THROW(maskIoU(a, cv::Mat::zeros(10, 10, CV_8U)), std::invalid_argument);
}

}  // namespace
}  // namespace discsim
