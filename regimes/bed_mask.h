// SPDX-License-Identifier: MIT
// Segmenting the bed from the pan in a front-view image, in the disc-normalised frame.
//
// Disc-normalised (canonical) frame. The image is resampled (bilinear) onto a square of
// kCanonicalSize px around the disc, the disc's radius becoming kCanonicalRadius px, rotated so
// that the lowest rim point is at the bottom and, when the pan turns clockwise in the image,
// mirrored left-right, so that in every canonical image the pan turns counter-clockwise, as in
// discsim's front views for Omega > 0. Normalised coordinates of canonical pixel (u, v):
//   X = (u - C) / kCanonicalRadius  (towards the rising side, the pan frame's e1),
//   Y = (C - v) / kCanonicalRadius  (up the slope, e2),   C = (kCanonicalSize - 1) / 2,
// so that rho = |(X, Y)| = 1 on the disc's circle and phi = atan2(X, -Y) is the polar angle of
// regimes/departure_angle.h (0 at the lowest rim point, positive in the direction of rotation).
// Source image: `downDeg` is the image direction of the lowest rim point, from the image's
// downward vertical, positive counter-clockwise as seen in the image (0: at the bottom, as in
// discsim's front views; 90: at the right); source point of (X, Y), in image coordinates
// (x right, y down):  (x, y) = (cx + R a, cy - R b),  (a, b) = Rot(downDeg) (m X, Y), Rot the
// counter-clockwise rotation of the plane (y up), m = +1 for ccw, -1 for cw.
//
// Segmentation, exactly (canonical pixels; a bead of the study, d/R = 0.036, is 7 px across):
//  1. Grey level g (0..255) of the canonical image; beyond rho > kMirrorRho (0.985, 3 px inside
//     the disc's circle) it is sampled at the mirror point rho' = 2 kMirrorRho - rho on the same
//     ray, so that the rim's edge leaves no contrast (even with the circle 2 px off) and a bead
//     at the rim keeps its texture on both sides.
//  2. Texture: g blurred (Gaussian sigma 1 px), then the local standard deviation over a
//     kTextureWindow x kTextureWindow box. Beads (glass or any granules: highlights, shadows,
//     gaps) are textured; a pan's base (brushed or painted metal) is smooth. Colours and
//     brightness are not used, so the beads may be brighter or darker than the pan.
//  3. Otsu's threshold T of the texture over the pixels with rho <= 1 (8-bit histogram of the
//     texture scaled to its 99.5th percentile). contrast = mean texture above T / mean texture
//     at or below T. No bed (error) when contrast < kMinContrast or the textured area is less
//     than kMinBedFraction of the disc: the disc is uniformly smooth or uniformly textured.
//  4. raw = texture > T and rho <= 1. bed = raw closed (ellipse kCloseSize px) and opened
//     (ellipse kOpenSize px), holes filled, connected components of at least kMinComponent of
//     the disc's area kept; main = the largest of them.
//  5. flying = raw outside bed dilated by kFlyingGap px and within rho <= 1 - kFlyingRimBand,
//     opened (3 px ellipse), blobs of at least kMinFlyingArea px: the beads in flight, away
//     from the bed and from the rim's edge.
//  6. dilute = the bed's pixels where, within a kDiluteWindow px box, less than kDiluteRatio of
//     the bed's pixels are textured (raw): beads in flight close enough to be bridged into the
//     bed by the closing (a curtain of thrown beads), not a packed bed (ratio ~1).
#pragma once

#include <opencv2/core.hpp>

#include "regimes/disc_detect.h"

namespace discsim {

inline constexpr int kCanonicalRadius = 200;    ///< (unit: canonical pixels)
inline constexpr int kCanonicalSize = 440;      ///< side of the canonical image (unit: pixels)
inline constexpr int kTextureWindow = 9;        ///< (unit: canonical pixels)
inline constexpr int kCloseSize = 9;            ///< (unit: canonical pixels)
inline constexpr int kOpenSize = 5;             ///< (unit: canonical pixels)
inline constexpr int kFlyingGap = 6;            ///< (unit: canonical pixels)
inline constexpr int kMinFlyingArea = 12;       ///< (unit: canonical pixels^2)
inline constexpr double kFlyingRimBand = 0.05;  ///< (unit: disc radii)
inline constexpr int kDiluteWindow = 15;        ///< (unit: canonical pixels, 2 beads)
inline constexpr double kDiluteRatio = 0.6;
inline constexpr double kMirrorRho = 0.985;  ///< (unit: disc radii)
inline constexpr double kMinContrast = 2.0;
inline constexpr double kMinBedFraction = 0.003;
inline constexpr double kMinComponent = 0.002;

enum class Rotation { Ccw, Cw };
const char* rotationName(Rotation r);

/// Where the disc is in the source image and how the pan is oriented there.
struct ImageFrame {
  DiscCircle disc;
  double downDeg = 0.0;  ///< image direction of the lowest rim point (unit: deg), see above
  Rotation rotation = Rotation::Ccw;  ///< direction of rotation as seen in the image
};

struct BedSegmentation {
  cv::Mat canonical;         ///< CV_8UC3, the image in the canonical frame (not mirrored outside)
  cv::Mat bed;               ///< CV_8U, 255 = bed (step 4), canonical frame
  cv::Mat main;              ///< CV_8U, 255 = the largest bed component
  cv::Mat flying;            ///< CV_8U, 255 = beads in flight (step 5)
  cv::Mat dilute;            ///< CV_8U, 255 = the dilute part of the bed (step 6)
  double threshold = 0.0;    ///< Otsu's T (unit: grey levels of standard deviation)
  double contrast = 0.0;     ///< step 3
  int flyingBlobs = 0;       ///< blobs of step 5
  double flyingArea = 0.0;   ///< their area / the bed's area
  double bedFraction = 0.0;  ///< bed area / disc area
  double diluteArea = 0.0;   ///< dilute area / the bed's area (step 6)
};

/// The canonical image of `bgr` (8-bit BGR) in `frame`; `mirrorOutside` applies step 1's
/// mirror outside the disc.
cv::Mat canonicalImage(const cv::Mat& bgr, const ImageFrame& frame, bool mirrorOutside);

/// Steps 1-5. Throws std::invalid_argument ("no bed found ...") as step 3 says.
BedSegmentation segmentBed(const cv::Mat& bgr, const ImageFrame& frame);

/// Mirrors a canonical image or mask left-right (X -> -X): turns a cw frame into a ccw one.
cv::Mat mirrorCanonical(const cv::Mat& m);

/// The canonical mask of the disc (rho <= rhoMax), 255 inside.
cv::Mat discMask(double rhoMax = 1.0);

}  // namespace discsim
