// SPDX-License-Identifier: MIT
// Angle of departure: where the bed leaves the rim, from the time-averaged occupancy of the rim.
//
// Angle convention. phi is the polar angle of a bead centre in the base plane of the pan, seen
// from the disc centre (pan frame of physics/disc_geometry.h, coordinates x1 = e1, x2 = e2):
// phi = 0 at the lowest point of the rim (-e2), positive in the direction of rotation,
//   phi = atan2(s x1, -x2)   (degrees, in [-180, 180)),   s = sign(Omega), s = +1 when Omega = 0.
// For Omega > 0 the wall at the lowest point moves towards +e1, so phi = +90 deg is the end of the
// horizontal diameter on the rising side (+e1) and phi = -90 deg the one on the falling side. The
// angle from the horizontal is phi - 90 deg (negative below the horizontal diameter).
//
// Rim-touching bead: not lost, 0 <= x3 <= L (between the base and the lip), and
//   rho = |(x1, x2)| > R - r_i - tol_i,   tol_i = rimTolerance x 2 r_i (default 0.1 d).
//
// Estimator, exactly:
//  1. Bins: n = round(360 / binDegrees) bins of width w = 360 / n; bin k covers
//     [-180 + k w, -180 + (k + 1) w) in phi (phi = 0 is a bin edge when n is even).
//  2. Occupancy c_k = (number of rim-touching beads in bin k, summed over the snapshots passed to
//     add()) / (number of snapshots): the time-averaged number of rim-touching beads per bin.
//  3. Threshold T = max(layerFraction x n_layer, medianFraction x the median of c_k over the
//     occupied bins (c_k > 0; the median of an even count is the mean of the two middle values)),
//     n_layer = w / s = the number of beads per bin in ONE layer of touching beads on the rim,
//     s = 2 asin(r / (R - r)) (deg) the angular spacing of touching beads whose centres are on
//     rho = R - r, r = the mean radius of the rim-touching beads seen. Defaults: layerFraction
//     0.5, medianFraction 0 (off): a bin is on when, on average, at least half of it is covered
//     by a layer of beads, i.e. the rim counts as bare when less than that touches it. This is
//     the photographs' criterion (the point where the bed's outline leaves the rim) and ignores
//     the sparse beads that fly onto the rim in cataracting; medianFraction > 0 (e.g. 0.25)
//     instead ends the arc where the bed at the rim has thinned to that fraction of its typical
//     depth. A bin with c_k >= T (and c_k > 0) is "on"; maximal runs of consecutive "on" bins,
//     wrapping around at +-180 deg, are the arcs.
//  4. Every bin on -> centrifuging = true: no departure angle (NaN), the bed covers the rim.
//  5. Main arc: the arc whose angular interval [start edge, end edge] contains phi = 0, else the
//     one whose nearer end is angularly nearest to phi = 0; ties (within 1e-9 deg) go to the arc
//     with the larger total occupancy, then to the lower bin index. Its angles are unwrapped so
//     that the interval contains (or lies nearest to) 0, so arcStartDeg < departureFromLowestDeg
//     always.
//  6. Leading end (the departure angle). e = the arc's last bin in the rotation direction, e+1 the
//     bin after it (off, below T), c_ref = the median of c_k over the arc's bins:
//       departure = lowerEdge(e) + w [min(1, c_e / c_ref) + min(1, c_{e+1} / c_ref)].
//     This is exact for an arc occupied at a uniform level (any number of layers; most of its
//     bins full, so that c_ref is that level) up to an angle a and empty beyond it, wherever a
//     falls in a bin (a partly filled bin adds its filled fraction, whether it is on or just
//     below T); for any profile it lies in [lowerEdge(e), upperEdge(e) + w T / c_ref), i.e.
//     within a bin of the end of the last on bin (c_ref >= T). A real bed thins out to one layer
//     at its leading end, so its last on bins hold much less than c_ref and the departure falls
//     near the lower edge of the last on bin: the resolution is one bin.
//     Trailing end, mirrored: s = the arc's first bin, s-1 the bin before it,
//       arcStart = upperEdge(s) - w [min(1, c_s / c_ref) + min(1, c_{s-1} / c_ref)].
//  7. rimOccupancy = (number of "on" bins) / n, the fraction of the rim covered by arcs;
//     meanRimBeads = sum of c_k, the mean number of rim-touching beads per snapshot.
// A single snapshot of one layer of touching beads leaves gaps whenever a bead subtends more than
// a bin (s = 2.12 deg for the study's pan and beads); averaging many snapshots of the moving bed
// fills them. With no rim-touching bead at all, valid = false and the angles are NaN.
#pragma once

#include <limits>
#include <vector>

#include "physics/disc_geometry.h"
#include "regimes/bed_snapshot.h"

namespace discsim {

struct DepartureAngleResult {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  bool valid = false;  ///< some rim-touching bead was seen and some bin reached the threshold
  bool centrifuging = false;  ///< every bin on: the bed never leaves the rim
  /// Leading end of the main arc, from the lowest rim point (unit: deg).
  double departureFromLowestDeg = kNaN;
  /// departureFromLowestDeg - 90: from the end of the horizontal diameter on the rising side.
  double departureFromHorizontalDeg = kNaN;
  double arcStartDeg = kNaN;    ///< trailing end of the main arc (usually negative; unit: deg)
  double arcLengthDeg = kNaN;   ///< departure - start (unit: deg)
  double rimOccupancy = 0.0;    ///< fraction of the bins that are on (1 when centrifuging)
  double meanRimBeads = 0.0;    ///< mean number of rim-touching beads per snapshot
  double thresholdBeads = 0.0;  ///< T of step 3 (unit: beads per bin)
  double layerBeads = 0.0;      ///< n_layer of step 3 (unit: beads per bin)
  long samples = 0;             ///< snapshots accumulated
};

class DepartureAngleEstimator {
 public:
  /// spec: the pan (R, L, inclination, origin; the sign of angularSpeed sets the direction of
  /// positive phi). binDegrees: requested bin width (rounded so that bins tile 360 deg).
  /// rimTolerance: tol / d. layerFraction, medianFraction: the two parts of T (step 3).
  explicit DepartureAngleEstimator(const DiscSpec& spec, double binDegrees = 2.0,
                                   double rimTolerance = 0.1, double layerFraction = 0.5,
                                   double medianFraction = 0.0);

  /// Accumulates one instant. Throws std::invalid_argument on inconsistent array sizes.
  void add(const BedSnapshot& snapshot);
  DepartureAngleResult result() const;

  /// Polar angle phi (deg, [-180, 180)) of a world point, in the convention above.
  double polarAngleDeg(const Eigen::Vector3d& worldPoint) const;
  /// True if a bead (world centre x, radius r) counts as touching the rim.
  bool touchesRim(const Eigen::Vector3d& worldPoint, double r) const;

  int bins() const { return static_cast<int>(counts_.size()); }
  double binWidthDeg() const { return width_; }
  double binLowerEdgeDeg(int k) const { return -180.0 + k * width_; }
  /// c_k of step 2 (all zero before the first add()).
  std::vector<double> occupancy() const;
  long samples() const { return samples_; }
  void reset();

 private:
  DiscGeometry geometry_;
  double sign_;
  double width_;
  double tolerance_;
  double layerFraction_;
  double medianFraction_;
  std::vector<long> counts_;
  double rimRadiusSum_ = 0.0;  // over every rim-touching bead seen
  long samples_ = 0;
};

}  // namespace discsim
