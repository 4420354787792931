// SPDX-License-Identifier: MIT
// Flow regime of a run (or a time window of it) from the beads' motion: measured features, then
// a label (regimes/regime.h) from documented thresholds.
//
// Frame and bed as in regimes/velocity_profile.h: pan frame p = (x1, x2) in the base plane, x3
// along the axis; bed beads B = not lost, 0 <= x3 <= L, |p| <= R. The wall's velocity at p is
// w = Omega e3 x p = Omega (-x2, x1); s = sign(Omega) (+1 for Omega = 0); d = mean diameter.
// Contacts are found from the positions alone (no force data needed): beads i, j touch when
// |x_i - x_j| < r_i + r_j + g, a wall when its gap is < g, g = contactGap x d (default 0.05 d).
//
// Features, per snapshot, then averaged over the snapshots passed to add() (the run's window):
//  slip_ratio           over the rim beads (rho > R - r - 0.2 r, the departure estimator's rim
//                       criterion) with |w| > 0: 1 - sum(v_p . w^) / sum(|w|), v_p = the bead's
//                       velocity in the base plane. 0: the rim beads move with the wall; 1: they
//                       stand still while the wall slides past; the per-snapshot ratio is averaged.
//  rim_coverage         the rimOccupancy of a DepartureAngleEstimator (regimes/departure_angle.h,
//                       2 deg bins, one-layer-half-covered threshold) fed only with the rim beads
//                       that turn with the wall (v_p . w^ >= 0.5 |w|): the time-averaged fraction
//                       of the rim circumference covered by beads carried by the wall.
//  free_flight_fraction the fraction of B in free flight: touching no bead and no wall (gap g),
//                       more than d clear of the base and the rim, and, when the next snapshot
//                       follows within 0.1 s, still touching nothing there and ballistic in
//                       between: |v(t2) - v(t1) - g_vec (t2 - t1)| < 0.25 |g_vec| (t2 - t1) + 0.05
//                       m/s (the last snapshot of a window and snapshots further apart use the
//                       first two conditions only; ballistic_checked tells which).
//  surface_angle_deg    the free surface of the bed's projection on the base plane, fitted: the
//                       contact-carrying beads of B (touching something: flyers do not bend the
//                       outline) projected to p, their centroid c; n = -c / |c| (from the rim
//                       side towards the pan centre: the axis of symmetry of a circular segment,
//                       and unlike a principal axis it cannot swap with the other one when the
//                       heap is as tall as it is wide), t = n turned by -90 deg; a heap whose
//                       centroid is within R / 4 of the centre has no surface (e.g. a ring);
//                       strips of width d along t; in each strip with >= 3 beads the
//                       surface point h = the largest n . (p - c); the strips whose surface point
//                       is more than 2 d inside the rim (the free surface, not the bed's contact
//                       with the rim) are fitted by least squares h = a + b u + c2 u^2 (u = t .
//                       (p - c)) and by a line h = a' + b' u. Surface angle = the angle of the
//                       line's direction t + b' n against the in-plane horizontal e1, in [0, 90]
//                       deg (the study's dynamic angle of the bed surface in the pan plane).
//  surface_angle_std_deg the standard deviation of the per-snapshot surface angle over the window.
//  surface_curvature    c2 R: the quadratic coefficient made dimensionless by the pan radius
//                       (0 for a flat chord; the sign says concave (< 0) or convex).
//  surface_nonflatness  the RMS residual of the straight-line fit over R (a flat chord of beads
//                       leaves about 0.3 d / R = 0.01; a kidney-shaped surface much more).
//  A snapshot gives the surface features only when at least 5 free-surface strips remain (a
//  centrifuged ring has none); surface_samples counts them.
//
// Label (first rule that holds, thresholds in RegimeThresholds and justified in
// regimes/README.md from the runs that set them):
//  1. centrifuging  rim_coverage >= centrifugingCoverage
//  2. slipping      slip_ratio >= slippingSlip
//  3. cataracting   free_flight_fraction >= cataractingFreeFlight
//  4. cascading     surface_nonflatness >= cascadingNonflatness
//  5. slumping      surface_angle_std_deg >= slumpingAngleStd
//  6. rolling       otherwise.
// Margin: for each rule i tested, m_i = |ln(f_i / T_i)| (f = the feature, T = its threshold; a
// feature of 0 counts as T / 100); margin = the smallest m_i over the rules up to and including
// the deciding one, i.e. how far (as a log ratio) the nearest threshold is from flipping the label;
// runnerUp = the label that flip would give. A feature that could not be measured (NaN) does not
// take part, and the label says so through `unmeasured`.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "physics/disc_geometry.h"
#include "regimes/bed_snapshot.h"
#include "regimes/departure_angle.h"
#include "regimes/regime.h"

namespace discsim {

struct RegimeFeatures {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double slipRatio = kNaN;           ///< 1 - (rim beads' speed along the wall) / (wall speed)
  double rimCoverage = kNaN;         ///< fraction of the rim covered by co-moving beads
  double freeFlightFraction = kNaN;  ///< fraction of the bed's beads in free flight
  double surfaceAngleDeg = kNaN;     ///< mean surface angle against the in-plane horizontal (deg)
  double surfaceAngleStdDeg = kNaN;  ///< its standard deviation over the window (deg)
  double surfaceCurvature = kNaN;    ///< quadratic coefficient x R (dimensionless)
  double surfaceNonflatness = kNaN;  ///< RMS residual of the straight surface line / R
  bool ballisticChecked = false;     ///< the free-flight count used the two-snapshot test
  long samples = 0;                  ///< snapshots accumulated
  long surfaceSamples = 0;           ///< snapshots that gave the surface features
};

/// The thresholds of the label rules (dimensionless unless a unit is given).
struct RegimeThresholds {
  double centrifugingCoverage = 0.90;
  double slippingSlip = 0.85;
  double cataractingFreeFlight = 2.0e-3;
  double cascadingNonflatness = 0.037;
  double slumpingAngleStd = 6.0;  ///< (unit: deg)
};

struct RegimeLabel {
  FlowRegime regime = FlowRegime::Rolling;
  double margin = 0.0;                        ///< smallest |ln(feature / threshold)| (see header)
  FlowRegime runnerUp = FlowRegime::Rolling;  ///< the label the nearest threshold would give
  std::vector<std::string> unmeasured;        ///< features that were NaN and so not tested
};

/// The label of a set of features under the rules of the header.
RegimeLabel classifyRegime(const RegimeFeatures& f, const RegimeThresholds& t = {});

/// summary.json's "regime" object: label, margin, runner_up, features, thresholds.
nlohmann::json regimeJson(const RegimeFeatures& f, const RegimeLabel& label,
                          const RegimeThresholds& t = {});
/// The features back from regimeJson's "features" object (missing or null = NaN); throws
/// std::invalid_argument when `features` is not an object.
RegimeFeatures regimeFeaturesFromJson(const nlohmann::json& features);

class RegimeFeatureEstimator {
 public:
  /// spec: the pan (the sign of angularSpeed orients the wall velocity); gravity: world vector
  /// (unit: m/s^2); contactGap: g / d.
  explicit RegimeFeatureEstimator(const DiscSpec& spec,
                                  const Eigen::Vector3d& gravity = Eigen::Vector3d(0, 0, -9.81),
                                  double contactGap = 0.05);

  /// Accumulates the snapshot at simulated time `time` (s); positions and velocities required;
  /// snapshots must come in time order. Throws std::invalid_argument on inconsistent sizes.
  void add(const BedSnapshot& snapshot, double time);
  RegimeFeatures result() const;

  /// One snapshot's surface fit (for tests): angle (deg), curvature, nonflatness; NaN when the
  /// snapshot has fewer than 5 free-surface strips.
  struct Surface {
    double angleDeg = RegimeFeatures::kNaN;
    double curvature = RegimeFeatures::kNaN;
    double nonflatness = RegimeFeatures::kNaN;
  };
  Surface surfaceOf(const BedSnapshot& snapshot) const;

 private:
  struct Frame {  // one snapshot in the pan frame, bed beads only
    double time = 0.0;
    std::vector<std::size_t> index;         // into the snapshot
    std::vector<Eigen::Vector3d> local;     // pan-frame positions
    std::vector<Eigen::Vector3d> velocity;  // world velocities
    std::vector<std::uint8_t> touching;     // touches a bead or a wall
    std::vector<std::uint8_t> clear;        // more than d from the base and the rim
    double diameter = 0.0;
  };
  Frame frameOf(const BedSnapshot& snapshot, double time) const;
  Surface surfaceOf(const Frame& frame) const;
  void closePending(const Frame* next);

  DiscGeometry geometry_;
  double sign_;
  Eigen::Vector3d gravity_;
  double contactGap_;
  DepartureAngleEstimator coverage_;
  std::vector<Eigen::Vector3d> coverageScratch_;
  std::vector<std::uint8_t> coverageLost_;
  Frame pending_;  // the last frame, whose free-flight count waits for the next one
  bool hasPending_ = false;
  bool anyBallistic_ = false;
  double sumSlip_ = 0.0;
  long slipSamples_ = 0;
  double sumFree_ = 0.0;
  long freeSamples_ = 0;
  std::vector<double> angles_, curvatures_, nonflatness_;
  long samples_ = 0;
};

}  // namespace discsim
