// SPDX-License-Identifier: MIT
// Synthetic bed masks of known geometry in the disc-normalised (canonical) frame of
// regimes/bed_mask.h, and photo-like perturbations of images, for the image-classifier tests.
#pragma once

#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "regimes/bed_mask.h"

namespace discsim::testutil {

inline constexpr double kC = 0.5 * (kCanonicalSize - 1);
inline constexpr double kRad = std::numbers::pi / 180.0;

/// Normalised point of the rim at polar angle phi (deg): (sin phi, -cos phi).
inline cv::Point2d rimPoint(double phiDeg) {
  return {std::sin(phiDeg * kRad), -std::cos(phiDeg * kRad)};
}

/// A mask from a predicate on normalised (X, Y), evaluated at each canonical pixel centre.
template <class F>
cv::Mat maskOf(F inside) {
  cv::Mat m(kCanonicalSize, kCanonicalSize, CV_8U);
  for (int v = 0; v < kCanonicalSize; ++v)
    for (int u = 0; u < kCanonicalSize; ++u) {
      const double X = (u - kC) / kCanonicalRadius, Y = (kC - v) / kCanonicalRadius;
      m.at<std::uint8_t>(v, u) = X * X + Y * Y <= 1.0 && inside(X, Y) ? 255 : 0;
    }
  return m;
}

/// The circular segment cut off by the chord from rim angle startDeg to endDeg (start < end,
/// the arc between them through phi = 0 being the bed's side).
inline cv::Mat segmentMask(double startDeg, double endDeg) {
  const cv::Point2d a = rimPoint(startDeg), b = rimPoint(endDeg);
  const cv::Point2d mid = rimPoint(0.5 * (startDeg + endDeg));
  const auto side = [&](double X, double Y) {
    return (b.x - a.x) * (Y - a.y) - (b.y - a.y) * (X - a.x);
  };
  const double bedSide = side(mid.x, mid.y);
  return maskOf([&](double X, double Y) { return side(X, Y) * bedSide > 0; });
}

/// A kidney: the segment of startDeg..endDeg whose free surface, instead of the chord, is a
/// circular arc through the chord's ends bowing `sagitta` (disc radii) into the bed at its
/// middle: the concave surface of a bed bent into a kidney.
inline cv::Mat kidneyMask(double startDeg, double endDeg, double sagitta) {
  const cv::Point2d a = rimPoint(startDeg), b = rimPoint(endDeg);
  const cv::Point2d mid = 0.5 * (a + b);
  const double half = 0.5 * std::hypot(b.x - a.x, b.y - a.y);
  // Unit normal of the chord pointing into the bed (towards the rim arc's middle).
  cv::Point2d n(-(b.y - a.y), b.x - a.x);
  n *= 1.0 / std::hypot(n.x, n.y);
  const cv::Point2d arcMid = rimPoint(0.5 * (startDeg + endDeg));
  if ((arcMid - mid).dot(n) < 0) n = -n;
  // Circle through a, b and mid + sagitta n, its centre on the far side (out of the bed).
  const double r = (half * half + sagitta * sagitta) / (2.0 * sagitta);
  const cv::Point2d centre = mid + (sagitta - r) * n;
  const cv::Mat segment = segmentMask(startDeg, endDeg);
  const cv::Mat outside =
      maskOf([&](double X, double Y) { return std::hypot(X - centre.x, Y - centre.y) > r; });
  return segment & outside;
}

/// A ring of beads on the rim: inner radius rhoIn (disc radii) to the rim.
inline cv::Mat ringMask(double rhoIn) {
  return maskOf([&](double X, double Y) { return X * X + Y * Y >= rhoIn * rhoIn; });
}

/// `count` discs of radius `r` (canonical px) scattered at random in rho in [0.2, 0.85] and
/// phi in [phiMin, phiMax] (deg), away from `avoid` (non-zero pixels, dilated by 8 px).
inline cv::Mat scatteredBeads(int count, double r, double phiMin, double phiMax,
                              const cv::Mat& avoid, unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> rho(0.2, 0.85), phi(phiMin, phiMax);
  cv::Mat grown;
  cv::dilate(avoid, grown, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(17, 17)));
  cv::Mat m = cv::Mat::zeros(kCanonicalSize, kCanonicalSize, CV_8U);
  std::vector<cv::Point2d> centres;
  for (int placed = 0, tries = 0; placed < count && tries < 10000; ++tries) {
    const cv::Point2d p = rho(rng) * rimPoint(phi(rng));
    const cv::Point2d px(kC + kCanonicalRadius * p.x, kC - kCanonicalRadius * p.y);
    if (grown.at<std::uint8_t>(int(px.y), int(px.x))) continue;
    bool apart = true;  // beads in flight do not touch: 3 radii between centres
    for (const cv::Point2d& q : centres)
      apart = apart && std::hypot(q.x - px.x, q.y - px.y) > 3 * r;
    if (!apart) continue;
    centres.push_back(px);
    cv::circle(m, px, static_cast<int>(r), cv::Scalar(255), cv::FILLED);
    ++placed;
  }
  return m;
}

}  // namespace discsim::testutil
