// SPDX-License-Identifier: MIT
// The flow regime, the departure angle, the surface angle and the wetted arc of a bed seen in
// one front-view image (a render or a photograph), from its bed mask in the disc-normalised
// frame of regimes/bed_mask.h (X towards the rising side, Y up, rho = 1 on the disc's circle,
// phi = atan2(X, -Y): 0 at the lowest rim point, positive in the direction of rotation, as in
// regimes/departure_angle.h).
//
// Polar mask. kPhiBins bins of width w = 360 / kPhiBins = 0.5 deg, bin k covering
// [-180 + k w, -180 + (k + 1) w); kRhoRows rows at rho_j = (j + 0.5) / kRhoRows. m_j(k) = the
// mask (0 or 1) interpolated bilinearly at (phi = bin centre, rho_j): the covered fraction.
//
// Rim arc and departure angle, exactly:
//  1. Rim band: the rows with 1 - kRimBand < rho_j <= 1 - 1 / kCanonicalRadius (7 rows, rho
//     0.96 .. 0.995: the outermost row, whose interpolation reaches past the disc's edge, is
//     left out). Band occupancy
//     c(k) = the mean of m_j(k) over them; bin k is "on" when c(k) >= 0.5 (at least half of the
//     band covered, the photographs' criterion of departure_angle.h: the rim counts as bare
//     when less than that touches it). Runs of at most kMaxGapBins off bins (6 deg, a few beads
//     missing at the rim in one image) between on bins are turned on. Maximal runs of
//     on bins, wrapping at +-180 deg, are arcs.
//  2. rimCoverage = on bins / kPhiBins. Every bin on: no departure angle (NaN), ring.
//  3. Main arc: the arc containing phi = 0, else the one with an end nearest to phi = 0, its
//     angles unwrapped to contain (or lie nearest to) 0 (ties: the longer arc).
//  4. Leading end with sub-bin accuracy: e = the main arc's last bin. For every band row j whose
//     mean m_j over bins e - M .. e - M + 3 is at least 0.5 (the bed reaches that row; M =
//     kEndWindow bins), a_j = lowerEdge(e - M) + w sum_{i = e-M}^{e+M} m_j(i): the position of
//     the step with the same covered area in the window, exact for a row covered up to an
//     angle and bare beyond it (wherever it falls in a bin). departure = the least-squares line
//     a_j = alpha + beta (rho_j - 1) evaluated at rho = 1 (the rim itself; one row: a_j; no
//     row: the band occupancy in place of m_j). Exact to first order in the band width for a
//     circular segment (its end angle changes smoothly with rho); the test checks < 1 deg.
//     Trailing end, mirrored: s = the first bin, start = upperEdge(s + M) - w sum_{s-M}^{s+M}.
//  5. departureFromHorizontal = departure - 90; wettedArc = departure - start (360 for a ring).
//
// Free surface and surface angle:
//  6. Surface points: the points of the outer contour of the main bed component (and of its
//     holes) with rho < 1 - 2 kRimBand, i.e. the bed's boundary away from the rim.
//  7. Least-squares (principal axis) line through them; refitted through the points whose
//     position along the line is in the central 60 % of their extent (the flat part, away from
//     the toe and the shoulder). surfaceAngle = the angle of that line against the in-plane
//     horizontal (X axis), in (-90, 90] deg, positive when the surface rises in the direction
//     of rotation (towards +X, as a rolling bed's surface does).
//  8. Bend: in the refitted line's frame (s along it, t across it, positive away from the bed,
//     towards the empty part of the disc), the least-squares parabola t = a s^2 + b s + c
//     through all the surface points, s scaled to [-1, 1] over their extent L: the middle of
//     the surface lies a below its ends, i.e. a > 0 when it bows into the bed. surfaceBend =
//     a / L (dimensionless): 0 for a flat chord whatever its raggedness, positive when the
//     surface bends into a kidney (concave, the toe flattened and the shoulder steep),
//     negative for a convex (bulging) surface. surfaceRoughness = the RMS residual of the
//     parabola / L (reported, not used).
//
// Label (one image has no time and no wall speed: slipping and slumping look like rolling and
// are never returned; the particle classifier, regimes/regime_classifier.h, tells them apart):
//   centrifuging  rimCoverage >= kRingCoverage (the bed held against the rim all round);
//   cataracting   else thrownArea = flyingArea + diluteArea >= kThrownMin (beads in flight:
//                 apart from the bed, or a dilute curtain bridged into it; bed_mask.h 5, 6);
//   cascading     else surfaceBend >= kBendMin (the surface bends into a kidney);
//   rolling       otherwise (a flat inclined surface).
// margin = min over the tests evaluated before the decision (and the deciding one) of
// |f / T - 1|, f the feature and T its threshold: 0 on a threshold, the relative distance to the
// nearest one otherwise. The thresholds and the feature values they were set from are listed
// per run in regimes/README-image.md.
#pragma once

#include <limits>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "regimes/bed_mask.h"
#include "regimes/disc_detect.h"
#include "regimes/regime.h"

namespace discsim {

inline constexpr int kPhiBins = 720;
inline constexpr int kRhoRows = 200;
inline constexpr double kRimBand = 0.04;
inline constexpr int kEndWindow = 12;
inline constexpr int kMaxGapBins = 12;
inline constexpr double kRingCoverage = 0.95;
inline constexpr double kThrownMin = 0.02;
inline constexpr double kBendMin = 0.038;

struct ImageFeatures {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double bedFraction = 0.0;        ///< bed area / disc area
  double rimCoverage = 0.0;        ///< step 2 (0..1)
  double flyingArea = 0.0;         ///< flying area / bed area
  int flyingBlobs = 0;             ///< blobs in flight
  double diluteArea = 0.0;         ///< dilute part of the bed / bed area
  double thrownArea = 0.0;         ///< flyingArea + diluteArea
  double surfaceBend = kNaN;       ///< step 8 (dimensionless; NaN: no free surface)
  double surfaceRoughness = kNaN;  ///< step 8 (dimensionless)
  double centroidX = 0.0;          ///< bed centroid, normalised X (+: rising side)
  double centroidY = 0.0;          ///< bed centroid, normalised Y
};

struct ImageAngles {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  bool ring = false;                         ///< every rim bin on (no departure)
  double departureFromLowestDeg = kNaN;      ///< step 4 (unit: deg)
  double departureFromHorizontalDeg = kNaN;  ///< departure - 90 (unit: deg)
  double arcStartDeg = kNaN;                 ///< trailing end (unit: deg)
  double wettedArcDeg = kNaN;                ///< (unit: deg); 360 for a ring
  double surfaceAngleDeg = kNaN;             ///< step 7 (unit: deg)
};

struct ImageRegime {
  FlowRegime label = FlowRegime::Rolling;
  double margin = 0.0;
  ImageFeatures features;
  ImageAngles angles;
};

/// The polar mask m_j(k) of a canonical mask (CV_8U, 0 / non-zero): kRhoRows x kPhiBins CV_32F.
cv::Mat polarMask(const cv::Mat& canonicalMask);

/// Steps 1-8 and the label from canonical masks (ccw frame): `bed` (all of the bed; its largest
/// component is the main one), `flying` and `dilute` (bed_mask.h steps 5 and 6; may be empty).
/// Throws std::invalid_argument for a mask of the wrong size or type, or an empty bed.
ImageRegime analyseBedMask(const cv::Mat& bed, const cv::Mat& flying = cv::Mat(),
                           const cv::Mat& dilute = cv::Mat());

/// How classifyImage finds the frame.
struct ImageClassifyOptions {
  std::optional<DiscCircle> disc;    ///< nullopt: detectDisc
  double downDeg = 0.0;              ///< see bed_mask.h
  std::optional<Rotation> rotation;  ///< nullopt: auto (inferred, see below)
};

struct ImageClassification {
  ImageRegime regime;
  ImageFrame frame;                        ///< as used (rotation resolved)
  std::optional<DiscDetection> detection;  ///< when the disc was detected
  bool rotationInferred = false;           ///< rotation was auto
  bool rotationAmbiguous = false;          ///< auto, but the bed was not shifted to either side
  BedSegmentation segmentation;            ///< in the ccw canonical frame
};

/// Rotation auto: the bed is carried up on the rising side, so the centroid of its main
/// component (beads in flight left out) lies on that side of the vertical through the lowest
/// rim point. The image is segmented assuming ccw; that centroid at X < -kRotationShift means cw
/// (the masks are mirrored), |X| <= kRotationShift is ambiguous (a ring, a bed at rest): ccw is
/// taken and rotationAmbiguous set.
inline constexpr double kRotationShift = 0.02;

/// Detect (or take) the disc, segment, resolve the rotation and analyse. Throws
/// std::invalid_argument when no disc or no bed is found.
ImageClassification classifyImage(const cv::Mat& bgr, const ImageClassifyOptions& options);

}  // namespace discsim
