// SPDX-License-Identifier: MIT
#include "regimes/bed_mask.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace discsim {

namespace {

constexpr double kC = 0.5 * (kCanonicalSize - 1);

cv::Mat ellipse(int size) {
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(size, size));
}

void fillHoles(cv::Mat& mask) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  mask.setTo(0);
  cv::drawContours(mask, contours, -1, cv::Scalar(255), cv::FILLED);
}

}  // namespace

const char* rotationName(Rotation r) { return r == Rotation::Ccw ? "ccw" : "cw"; }

cv::Mat discMask(double rhoMax) {
  cv::Mat m(kCanonicalSize, kCanonicalSize, CV_8U);
  for (int v = 0; v < kCanonicalSize; ++v)
    for (int u = 0; u < kCanonicalSize; ++u) {
      const double X = (u - kC) / kCanonicalRadius, Y = (kC - v) / kCanonicalRadius;
      m.at<std::uint8_t>(v, u) = X * X + Y * Y <= rhoMax * rhoMax ? 255 : 0;
    }
  return m;
}

cv::Mat canonicalImage(const cv::Mat& bgr, const ImageFrame& frame, bool mirrorOutside) {
  if (!(frame.disc.r > 0)) throw std::invalid_argument("disc radius must be > 0 px");
  cv::Mat mapX(kCanonicalSize, kCanonicalSize, CV_32F),
      mapY(kCanonicalSize, kCanonicalSize, CV_32F);
  const double t = frame.downDeg * std::numbers::pi / 180.0, c = std::cos(t), s = std::sin(t);
  const double m = frame.rotation == Rotation::Ccw ? 1.0 : -1.0;
  for (int v = 0; v < kCanonicalSize; ++v)
    for (int u = 0; u < kCanonicalSize; ++u) {
      double X = (u - kC) / kCanonicalRadius, Y = (kC - v) / kCanonicalRadius;
      const double rho = std::hypot(X, Y);
      if (mirrorOutside && rho > kMirrorRho) {
        const double k = std::max(0.0, 2.0 * kMirrorRho - rho) / rho;
        X *= k;
        Y *= k;
      }
      const double a = c * m * X - s * Y, b = s * m * X + c * Y;
      mapX.at<float>(v, u) = static_cast<float>(frame.disc.cx + frame.disc.r * a);
      mapY.at<float>(v, u) = static_cast<float>(frame.disc.cy - frame.disc.r * b);
    }
  cv::Mat out;
  // Reducing a large image: pre-blur so that bilinear sampling does not alias the texture.
  const double reduction = frame.disc.r / kCanonicalRadius;
  if (reduction > 1.5) {
    cv::Mat blurred;
    cv::GaussianBlur(bgr, blurred, cv::Size(0, 0), 0.5 * reduction);
    cv::remap(blurred, out, mapX, mapY, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0, 0, 0));
  } else {
    cv::remap(bgr, out, mapX, mapY, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0, 0, 0));
  }
  return out;
}

cv::Mat mirrorCanonical(const cv::Mat& m) {
  cv::Mat out;
  cv::flip(m, out, 1);
  return out;
}

BedSegmentation segmentBed(const cv::Mat& bgr, const ImageFrame& frame) {
  BedSegmentation seg;
  seg.canonical = canonicalImage(bgr, frame, false);
  const cv::Mat mirrored = canonicalImage(bgr, frame, true);
  cv::Mat gray;
  cv::cvtColor(mirrored, gray, cv::COLOR_BGR2GRAY);
  cv::Mat g;
  gray.convertTo(g, CV_32F);
  cv::GaussianBlur(g, g, cv::Size(0, 0), 1.0);
  cv::Mat mean, sq;
  const cv::Size win(kTextureWindow, kTextureWindow);
  cv::boxFilter(g, mean, CV_32F, win);
  cv::boxFilter(g.mul(g), sq, CV_32F, win);
  cv::Mat var = sq - mean.mul(mean);
  cv::max(var, 0.0, var);
  cv::Mat texture;
  cv::sqrt(var, texture);

  const cv::Mat disc = discMask();
  std::vector<float> inside;
  inside.reserve(kCanonicalSize * kCanonicalSize);
  for (int v = 0; v < kCanonicalSize; ++v)
    for (int u = 0; u < kCanonicalSize; ++u)
      if (disc.at<std::uint8_t>(v, u)) inside.push_back(texture.at<float>(v, u));
  std::vector<float> sorted = inside;
  const std::size_t p = static_cast<std::size_t>(0.995 * (sorted.size() - 1));
  std::nth_element(sorted.begin(), sorted.begin() + p, sorted.end());
  const double top = sorted[p];
  if (!(top > 0.5))
    throw std::invalid_argument("no bed found: the disc is uniform (no texture of beads)");
  cv::Mat bytes(1, static_cast<int>(inside.size()), CV_8U);
  for (std::size_t i = 0; i < inside.size(); ++i)
    bytes.at<std::uint8_t>(0, int(i)) = cv::saturate_cast<std::uint8_t>(255.0 * inside[i] / top);
  cv::Mat ignored;
  const double t8 = cv::threshold(bytes, ignored, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  seg.threshold = (t8 + 0.5) * top / 255.0;
  double hi = 0, lo = 0;
  long nHi = 0, nLo = 0;
  for (float x : inside) {
    if (x > seg.threshold) {
      hi += x;
      ++nHi;
    } else {
      lo += x;
      ++nLo;
    }
  }
  seg.contrast = nHi > 0 && lo > 0 ? (hi / nHi) / (lo / std::max(1L, nLo)) : 0.0;
  const double textured = static_cast<double>(nHi) / inside.size();
  if (seg.contrast < kMinContrast || textured < kMinBedFraction) {
    std::ostringstream m;
    m << "no bed found: no textured region stands out on the disc (texture contrast "
      << seg.contrast << ", " << kMinContrast << " needed; textured fraction " << textured << ", "
      << kMinBedFraction << " needed)";
    throw std::invalid_argument(m.str());
  }

  cv::Mat raw = (texture > seg.threshold) & disc;
  cv::Mat bed;
  cv::morphologyEx(raw, bed, cv::MORPH_CLOSE, ellipse(kCloseSize));
  cv::morphologyEx(bed, bed, cv::MORPH_OPEN, ellipse(kOpenSize));
  bed &= disc;
  fillHoles(bed);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(bed, labels, stats, centroids, 8, CV_32S);
  const double discArea = std::numbers::pi * kCanonicalRadius * kCanonicalRadius;
  int mainLabel = -1;
  seg.bed = cv::Mat::zeros(bed.size(), CV_8U);
  for (int k = 1; k < n; ++k) {
    const int area = stats.at<int>(k, cv::CC_STAT_AREA);
    if (area < kMinComponent * discArea) continue;
    seg.bed.setTo(255, labels == k);
    if (mainLabel < 0 || area > stats.at<int>(mainLabel, cv::CC_STAT_AREA)) mainLabel = k;
  }
  if (mainLabel < 0)
    throw std::invalid_argument("no bed found: the textured pixels form no region larger than " +
                                std::to_string(kMinComponent * 100) + " % of the disc");
  seg.main = labels == mainLabel;
  seg.bedFraction = cv::countNonZero(seg.bed) / discArea;

  cv::Mat near;
  cv::dilate(seg.bed, near, ellipse(2 * kFlyingGap + 1));
  // In flight: away from the bed and inside rho <= 1 - kFlyingRimBand (the rim's edge, where
  // a misfit of the circle leaves texture, is the bed's place, not the flight's).
  cv::Mat flying = raw & ~near & discMask(1.0 - kFlyingRimBand);
  cv::morphologyEx(flying, flying, cv::MORPH_OPEN, ellipse(3));
  const int nf = cv::connectedComponentsWithStats(flying, labels, stats, centroids, 8, CV_32S);
  seg.flying = cv::Mat::zeros(bed.size(), CV_8U);
  double flyingPixels = 0;
  for (int k = 1; k < nf; ++k) {
    const int area = stats.at<int>(k, cv::CC_STAT_AREA);
    if (area < kMinFlyingArea) continue;
    seg.flying.setTo(255, labels == k);
    ++seg.flyingBlobs;
    flyingPixels += area;
  }
  seg.flyingArea = flyingPixels / std::max(1, cv::countNonZero(seg.bed));

  // Step 6: the dilute part of the bed, where the closing bridged the gaps between beads.
  cv::Mat rawF, bedF, inBed = raw & seg.bed;
  inBed.convertTo(rawF, CV_32F, 1.0 / 255.0);
  seg.bed.convertTo(bedF, CV_32F, 1.0 / 255.0);
  const cv::Size dw(kDiluteWindow, kDiluteWindow);
  cv::boxFilter(rawF, rawF, CV_32F, dw, cv::Point(-1, -1), false);
  cv::boxFilter(bedF, bedF, CV_32F, dw, cv::Point(-1, -1), false);
  cv::Mat ratio = rawF / cv::max(bedF, 1.0f);
  seg.dilute = (ratio < kDiluteRatio) & seg.bed;
  seg.diluteArea =
      static_cast<double>(cv::countNonZero(seg.dilute)) / std::max(1, cv::countNonZero(seg.bed));
  return seg;
}

}  // namespace discsim
