// SPDX-License-Identifier: MIT
// VelocityProfileEstimator on hand-made beds with known answers, in a pan tilted at 50 deg whose
// base centre is off the world origin.
#include "regimes/velocity_profile.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "regimes_test_util.h"

namespace discsim {
namespace {

using testutil::Beads;
using testutil::kDeg;
using testutil::kDiameter;
using testutil::kPanRadius;
using testutil::kRadius;
using testutil::tiltedPan;

constexpr double kOmega = 20.0 * 2.0 * std::numbers::pi / 60.0;  // 20 rpm
constexpr double d = kDiameter;
constexpr double R = kPanRadius;

// The lattice bed. In the base plane, m = the unit vector from the pan centre to the deepest point
// of the bed on the rim, at alpha = 25 deg from the lowest rim point in the rotation direction;
// t0 = e3 x m. Bead centres at p = (R - u) m + tau t0 with rows u = (k + 1/2) d, k = 0..9 (row 0
// touches the rim), columns tau = 1.25 d j (j = 0, +-1, ...), kept where |p| <= R - r (inside the
// rim): a circular segment, mirror-symmetric about the line through m, whose free surface (a chord
// across m) has its top beads' centres at u = 9.5 d, i.e. tops at 10 d from the wall. Three such
// layers at x3 = 0.5 d, 1.6 d, 2.7 d: the bed's top is at 3.2 d, so z_mid = 1.6 d and the slab
// (|x3 - z_mid| < d) holds the middle layer only.
//
// Velocities of the middle layer: rows 0-4 (u < 5 d) turn rigidly with the pan, v = Omega e3 x r,
// whose streamwise component is Omega (p . m) = Omega (R - u); rows 5-9 flow down the surface with
// streamwise velocity -Omega (R - (10 d - u)) (the mirror image of the passive rows about
// u = 5 d, negated) plus `across` m/s along n. The other layers carry a wild velocity that would
// show if they were sampled.
constexpr double kAlpha = 25.0 * kDeg;
constexpr int kPassiveRows = 5;

struct LatticeBed {
  Beads beads;
  Eigen::Vector2d m, t0;
};

double activeStreamwise(double u, double omega) { return -omega * (R - (10.0 * d - u)); }

LatticeBed latticeBed(const DiscGeometry& g, double velocityScale = 1.0, double across = 0.0,
                      double omegaSign = 1.0, double alpha = kAlpha) {
  LatticeBed bed;
  bed.m = Eigen::Vector2d(std::sin(alpha), -std::cos(alpha));
  bed.t0 = Eigen::Vector2d(-bed.m.y(), bed.m.x());
  const double omega = omegaSign * kOmega;
  const Eigen::Vector3d M = bed.m.x() * g.across() + bed.m.y() * g.upSlope();
  const Eigen::Vector3d T0 = bed.t0.x() * g.across() + bed.t0.y() * g.upSlope();
  const double limit = (R - kRadius) * (R - kRadius) * (1.0 + 1e-12);
  for (int layer = 0; layer < 3; ++layer) {
    const double z = (0.5 + 1.1 * layer) * d;
    for (int k = 0; k < 10; ++k) {
      const double u = (k + 0.5) * d;
      for (int j = -40; j <= 40; ++j) {
        const double tau = 1.25 * d * j;
        const Eigen::Vector2d p = (R - u) * bed.m + tau * bed.t0;
        if (p.squaredNorm() > limit) continue;
        const Eigen::Vector3d x = g.toWorld(Eigen::Vector3d(p.x(), p.y(), z));
        Eigen::Vector3d v;
        if (layer != 1)
          v = 5.0 * T0 + 2.0 * g.axis();
        else if (k < kPassiveRows)
          v = omega * g.axis().cross(x - g.spec().origin);
        else
          v = activeStreamwise(u, omega) * T0 - across * M;
        bed.beads.add(x, velocityScale * v);
      }
    }
  }
  return bed;
}

// The same segment turned to several places on the rim (the principal axes' signs are arbitrary,
// so both orientation rules are exercised).
TEST(VelocityProfile, ReferenceLineOfALatticeSegment) {
  for (double alphaDeg : {25.0, -60.0, 140.0, 205.0, 290.0}) {
    SCOPED_TRACE(alphaDeg);
    const DiscSpec spec = tiltedPan(kOmega);
    const DiscGeometry g(spec);
    const LatticeBed bed = latticeBed(g, 1.0, 0.0, 1.0, alphaDeg * kDeg);
    const VelocityProfileEstimator est(spec);
    const std::optional<ProfileLine> line = est.estimateLine(bed.beads.snapshot());
    ASSERT_TRUE(line.has_value());
    EXPECT_NEAR(line->zMid, 1.6 * d, 1e-15);
    EXPECT_NEAR(line->slabHalfWidth, d, 1e-15);
    EXPECT_NEAR(line->beadRadius, kRadius, 1e-15);
    EXPECT_NEAR(line->centroid.dot(bed.t0), 0.0, 1e-12);    // on the symmetry line
    EXPECT_NEAR((line->normal + bed.m).norm(), 0.0, 1e-9);  // rim -> pan centre
    EXPECT_NEAR((line->streamwise - bed.t0).norm(), 0.0, 1e-9);
    EXPECT_NEAR((line->rimPoint() - R * bed.m).norm(), 0.0, 1e-9);
    EXPECT_NEAR(line->surfaceDistance, 10.0 * d, 1e-9);
    // The pan spinning the other way turns the streamwise direction round, nothing else.
    const std::optional<ProfileLine> reversed =
        VelocityProfileEstimator(tiltedPan(-kOmega)).estimateLine(bed.beads.snapshot());
    ASSERT_TRUE(reversed.has_value());
    EXPECT_NEAR((reversed->streamwise + bed.t0).norm(), 0.0, 1e-9);
    EXPECT_NEAR((reversed->rimPoint() - R * bed.m).norm(), 0.0, 1e-9);
  }
}

// 16 points: u_k = k (10 d / 15); u_7 = 4.67 d and u_8 = 5.33 d straddle the interface u = 5 d
// symmetrically. The 5 nearest beads of a point on the line always lie within 1.5 d of it
// (the nearest two rows' beads on the line and the nearer row's two side beads at 1.25 d are
// within 1.35 d, the fifth within 1.5 d), so every neighbourhood of u_7 and u_8 is in rows 3-6,
// where the lattice and the velocities are mirror images (negated) about u = 5 d:
// v(u_8) = -v(u_7) < 0 < v(u_7), and points up to u_6 = 4 d see passive rows only (v > 0). The
// first sign change is therefore interpolated exactly at 5 d.
TEST(VelocityProfile, RigidPassiveBlockAndFlowingLayerExact) {
  const DiscSpec spec = tiltedPan(kOmega);
  const DiscGeometry g(spec);
  const double across = 0.05;
  const LatticeBed bed = latticeBed(g, 1.0, across);
  VelocityProfileEstimator est(spec, 16, 5);
  ASSERT_TRUE(est.add(bed.beads.snapshot()));
  const VelocityProfileResult r = est.result();
  ASSERT_TRUE(r.found);
  ASSERT_EQ(r.profile.size(), 16u);
  EXPECT_EQ(r.samples, 1);
  EXPECT_NEAR(r.passiveLayer_m, 5.0 * d, 1e-12);
  EXPECT_NEAR(r.surfaceDistance_m, 10.0 * d, 1e-12);
  EXPECT_NEAR(r.activeLayer_m, 5.0 * d, 1e-12);
  for (int k = 0; k < 16; ++k) {
    EXPECT_NEAR(r.profile[k].distanceFromRim_m, k * 10.0 * d / 15.0, 1e-15);
    if (k <= 7) {
      EXPECT_GT(r.profile[k].streamwiseVelocity_mps, 0.0) << k;
    } else {
      EXPECT_LT(r.profile[k].streamwiseVelocity_mps, 0.0) << k;
    }
  }
  // At the wall (u = 0): rows 0, 1, 2 on the line and row 1's two side beads (row 0 has none:
  // they would cross the rim).
  const double side = std::hypot(R - 1.5 * d, 1.25 * d);
  EXPECT_NEAR(r.profile[0].streamwiseVelocity_mps, kOmega * (R - 1.5 * d), 1e-12);
  EXPECT_NEAR(r.profile[0].speed_mps,
              kOmega * ((R - 0.5 * d) + (R - 1.5 * d) + (R - 2.5 * d) + 2.0 * side) / 5.0, 1e-12);
  // On the surface (u = 10 d): rows 9, 8 on the line, row 9's side beads, one of row 8's.
  const double a9 = activeStreamwise(9.5 * d, kOmega), a8 = activeStreamwise(8.5 * d, kOmega);
  EXPECT_NEAR(r.profile[15].streamwiseVelocity_mps, (3.0 * a9 + 2.0 * a8) / 5.0, 1e-12);
  EXPECT_NEAR(r.profile[15].speed_mps,
              (3.0 * std::hypot(a9, across) + 2.0 * std::hypot(a8, across)) / 5.0, 1e-12);
}

// The default 15 points put u_7 = 5 d on the interface, where the fifth bead is a tie between
// passive and active side beads; u_6 and u_8 are still mirror images (v(u_8) = -v(u_6) < 0), so
// whatever the tie gives at u_7, the sign change lies within one point spacing of 5 d.
TEST(VelocityProfile, DefaultPointsWithinOneSpacing) {
  const DiscSpec spec = tiltedPan(kOmega);
  const DiscGeometry g(spec);
  VelocityProfileEstimator est(spec);
  ASSERT_TRUE(est.add(latticeBed(g).beads.snapshot()));
  const VelocityProfileResult r = est.result();
  ASSERT_TRUE(r.found);
  ASSERT_EQ(r.profile.size(), 15u);
  const double spacing = 10.0 * d / 14.0;
  EXPECT_NEAR(r.profile[6].streamwiseVelocity_mps, -r.profile[8].streamwiseVelocity_mps, 1e-12);
  EXPECT_GT(r.profile[6].streamwiseVelocity_mps, 0.0);
  EXPECT_LE(std::abs(r.passiveLayer_m - 5.0 * d), spacing);
  EXPECT_NEAR(r.activeLayer_m + r.passiveLayer_m, 10.0 * d, 1e-12);
}

TEST(VelocityProfile, ReversedRotationGivesTheSameProfile) {
  VelocityProfileEstimator forward(tiltedPan(kOmega), 16, 5), backward(tiltedPan(-kOmega), 16, 5);
  // Same bed; the pan and every bead move the other way.
  ASSERT_TRUE(forward.add(latticeBed(DiscGeometry(tiltedPan(kOmega))).beads.snapshot()));
  ASSERT_TRUE(
      backward.add(latticeBed(DiscGeometry(tiltedPan(-kOmega)), 1.0, 0.0, -1.0).beads.snapshot()));
  const VelocityProfileResult a = forward.result(), b = backward.result();
  ASSERT_TRUE(b.found);
  ASSERT_EQ(a.profile.size(), b.profile.size());
  for (std::size_t k = 0; k < a.profile.size(); ++k) {
    EXPECT_NEAR(a.profile[k].streamwiseVelocity_mps, b.profile[k].streamwiseVelocity_mps, 1e-12);
    EXPECT_NEAR(a.profile[k].speed_mps, b.profile[k].speed_mps, 1e-12);
  }
  EXPECT_NEAR(b.passiveLayer_m, 5.0 * d, 1e-12);
}

TEST(VelocityProfile, WindowAverageOverSnapshots) {
  const DiscSpec spec = tiltedPan(kOmega);
  const DiscGeometry g(spec);
  VelocityProfileEstimator est(spec, 16, 5);
  ASSERT_TRUE(est.add(latticeBed(g, 1.0).beads.snapshot()));
  ASSERT_TRUE(est.add(latticeBed(g, 3.0).beads.snapshot()));
  // A snapshot with too few beads in the slab is not counted and changes nothing.
  Beads few;
  few.add(g.toWorld(Eigen::Vector3d(0.0, -0.15, 1.6 * d)), Eigen::Vector3d(9.0, 9.0, 9.0));
  EXPECT_FALSE(est.add(few.snapshot()));
  const VelocityProfileResult r = est.result();
  EXPECT_EQ(r.samples, 2);
  EXPECT_NEAR(r.profile[0].streamwiseVelocity_mps, 2.0 * kOmega * (R - 1.5 * d), 1e-12);
  EXPECT_NEAR(r.passiveLayer_m, 5.0 * d, 1e-12);  // a common scale moves no sign change
}

// A hand-made line and, 1 mm beyond each of its 15 points (inside the rim for the first), a
// tight cluster of 5 slab beads (all within 1.03 mm of the point, the points being 5 mm apart),
// so each point's 5 nearest beads are its own cluster and the window-averaged profile is known
// exactly; distractors that must be ignored. The top cluster's centres are at 71 mm, so the
// surface is at 71 mm + r.
TEST(VelocityProfile, GivenLineAndClustersExact) {
  const DiscSpec spec = tiltedPan(kOmega);
  const DiscGeometry g(spec);
  ProfileLine line;
  line.zMid = 0.02;
  line.slabHalfWidth = d;
  line.stripHalfWidth = d;
  line.beadRadius = kRadius;
  line.centroid = Eigen::Vector2d(0.0, -0.12);
  line.normal = Eigen::Vector2d(0.0, 1.0);      // from the lowest rim point up the slope
  line.streamwise = Eigen::Vector2d(1.0, 0.0);  // the wall's way at the lowest point (Omega > 0)
  line.rimOffset = -0.055;                      // rim point (0, -R)
  line.surfaceDistance = 0.07;                  // points 5 mm apart
  const Eigen::Vector3d T = g.across(), N = g.upSlope();
  // Profile: negative at the wall (not a + to - change), positive, the first sign change between
  // u = 20 and 25 mm, a second one at 60-65 mm that is not the first.
  const double v[15] = {-0.01, 0.28,  0.22,  0.16,  0.04, -0.02, -0.05, -0.08,
                        -0.10, -0.12, -0.10, -0.05, 0.01, -0.01, -0.03};
  const double offset[5] = {-2e-4, -1e-4, 0.0, 1e-4, 2e-4};
  auto build = [&](double shift) {
    Beads beads;
    for (int k = 0; k < 15; ++k) {
      const Eigen::Vector2d p = line.rimPoint() + (0.005 * k + 0.001) * line.normal;
      for (int j = 0; j < 5; ++j) {
        const Eigen::Vector3d x =
            g.toWorld(Eigen::Vector3d(p.x() + offset[j], p.y(), line.zMid + 0.001 * (j - 2)));
        beads.add(x, (v[k] + shift + 0.1 * offset[j] / 1e-4) * T + 0.3 * N + 0.2 * j * g.axis());
        // Distractors at the same place: lost, or outside the slab, or above the lip.
        beads.add(x, Eigen::Vector3d(50.0, 0.0, 0.0), true);
        beads.add(x + 1.5 * d * g.axis(), Eigen::Vector3d(50.0, 0.0, 0.0));
        beads.add(g.toWorld(Eigen::Vector3d(p.x(), p.y(), spec.depth + 0.01)),
                  Eigen::Vector3d(50.0, 0.0, 0.0));
      }
    }
    // In the slab but off the strip: beyond the surface, it must not move it.
    for (int j = 0; j < 10; ++j)
      beads.add(g.toWorld(Eigen::Vector3d(0.05 + 0.001 * j, -0.175 + 0.09, line.zMid)));
    return beads;
  };
  VelocityProfileEstimator est(spec);
  est.setLine(line);
  ASSERT_TRUE(est.add(build(0.0).snapshot()));
  VelocityProfileResult r = est.result();
  ASSERT_TRUE(r.found);
  for (int k = 0; k < 15; ++k) {
    EXPECT_NEAR(r.profile[k].distanceFromRim_m, 0.005 * k, 1e-15);
    EXPECT_NEAR(r.profile[k].streamwiseVelocity_mps, v[k], 1e-12) << k;
    double speed = 0.0;
    for (int j = 0; j < 5; ++j)
      speed += std::sqrt(std::pow(v[k] + 0.1 * offset[j] / 1e-4, 2) + 0.09 + std::pow(0.2 * j, 2));
    EXPECT_NEAR(r.profile[k].speed_mps, speed / 5.0, 1e-12) << k;
  }
  const double passive = 0.02 + 0.005 * 0.04 / 0.06;
  EXPECT_NEAR(r.passiveLayer_m, passive, 1e-12);
  EXPECT_NEAR(r.surfaceDistance_m, 0.071 + kRadius, 1e-12);
  EXPECT_NEAR(r.activeLayer_m, 0.071 + kRadius - passive, 1e-12);
  // A second snapshot with every streamwise velocity 0.03 m/s higher: the mean is +0.015.
  ASSERT_TRUE(est.add(build(0.03).snapshot()));
  r = est.result();
  EXPECT_EQ(r.samples, 2);
  EXPECT_NEAR(r.profile[0].streamwiseVelocity_mps, 0.005, 1e-12);
  EXPECT_NEAR(r.passiveLayer_m, 0.02 + 0.005 * 0.055 / 0.06, 1e-12);
  // CSV: header and one row per point.
  std::ostringstream csv;
  r.toCsv(csv);
  std::istringstream in(csv.str());
  std::string row;
  std::getline(in, row);
  EXPECT_EQ(row, "distance_from_rim_m,streamwise_velocity_mps,speed_mps");
  int rows = 0;
  double u = -1.0, vs = 0.0, speed = 0.0;
  while (std::getline(in, row)) {
    if (rows == 1) {
      ASSERT_EQ(std::sscanf(row.c_str(), "%lf,%lf,%lf", &u, &vs, &speed), 3);
    }
    ++rows;
  }
  EXPECT_EQ(rows, 15);
  EXPECT_DOUBLE_EQ(u, r.profile[1].distanceFromRim_m);
  EXPECT_DOUBLE_EQ(vs, r.profile[1].streamwiseVelocity_mps);
  EXPECT_DOUBLE_EQ(speed, r.profile[1].speed_mps);
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / "discsim_velocity_profile_test.csv";
  r.writeCsv(file);
  std::ifstream back(file);
  std::getline(back, row);
  EXPECT_EQ(row, "distance_from_rim_m,streamwise_velocity_mps,speed_mps");
  std::filesystem::remove(file);
}

TEST(VelocityProfile, NoBedNoProfile) {
  const DiscSpec spec = tiltedPan(kOmega);
  VelocityProfileEstimator est(spec);
  Beads none;
  EXPECT_FALSE(est.add(none.snapshot()));
  VelocityProfileResult r = est.result();
  EXPECT_FALSE(r.found);
  EXPECT_FALSE(r.line.has_value());
  EXPECT_TRUE(r.profile.empty());
  EXPECT_TRUE(std::isnan(r.passiveLayer_m));
  // A bed moving rigidly with the pan has no sign change: found = false, the profile is there.
  Beads rigid;
  const DiscGeometry g(spec);
  const LatticeBed bed = latticeBed(g);
  for (const Eigen::Vector3d& x : bed.beads.position) rigid.add(x, g.wallVelocity(x));
  ASSERT_TRUE(est.add(rigid.snapshot()));
  r = est.result();
  EXPECT_FALSE(r.found);
  EXPECT_EQ(r.profile.size(), 15u);
  EXPECT_TRUE(std::isnan(r.activeLayer_m));
  for (const VelocityProfilePoint& p : r.profile) EXPECT_GT(p.streamwiseVelocity_mps, 0.0);
  // Velocities are required.
  rigid.velocity.clear();
  EXPECT_THROW(est.add(rigid.snapshot()), std::invalid_argument);
}

}  // namespace
}  // namespace discsim
