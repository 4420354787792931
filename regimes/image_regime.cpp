// SPDX-License-Identifier: MIT
#include "regimes/image_regime.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace discsim {

namespace {

constexpr double kC = 0.5 * (kCanonicalSize - 1);
constexpr double kW = 360.0 / kPhiBins;
constexpr double kDeg = std::numbers::pi / 180.0;

double lowerEdge(long k) { return -180.0 + k * kW; }  // k unwrapped (may be outside 0..n-1)
int wrap(long k) { return static_cast<int>(((k % kPhiBins) + kPhiBins) % kPhiBins); }

void checkMask(const cv::Mat& m, const char* what) {
  if (m.rows != kCanonicalSize || m.cols != kCanonicalSize || m.type() != CV_8U)
    throw std::invalid_argument(std::string(what) + ": a " + std::to_string(kCanonicalSize) +
                                " px square CV_8U canonical mask expected");
}

struct Arc {
  long first, last;  // unwrapped bin indices, first <= last
};

/// Step 4 on rows `rows` of the polar mask (or on `band` when no row qualifies).
double endAngle(const cv::Mat& polar, const std::vector<int>& rows, const std::vector<double>& band,
                long bin, bool leading) {
  const int M = kEndWindow;
  auto cov = [&](int j, long k) {
    return j < 0 ? band[wrap(k)] : static_cast<double>(polar.at<float>(j, wrap(k)));
  };
  auto estimate = [&](int j) {
    double sum = 0;
    for (long i = bin - M; i <= bin + M; ++i) sum += cov(j, i);
    return leading ? lowerEdge(bin - M) + kW * sum : lowerEdge(bin + M + 1) - kW * sum;
  };
  std::vector<double> rho, a;
  for (int j : rows) {
    double inner = 0;
    for (int i = 0; i < 4; ++i) inner += cov(j, leading ? bin - M + i : bin + M - i);
    if (inner / 4 < 0.5) continue;
    rho.push_back((j + 0.5) / kRhoRows);
    a.push_back(estimate(j));
  }
  if (a.empty()) return estimate(-1);
  if (a.size() == 1) return a[0];
  double mr = 0, ma = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    mr += rho[i];
    ma += a[i];
  }
  mr /= a.size();
  ma /= a.size();
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sxy += (rho[i] - mr) * (a[i] - ma);
    sxx += (rho[i] - mr) * (rho[i] - mr);
  }
  const double beta = sxx > 0 ? sxy / sxx : 0.0;
  return ma + beta * (1.0 - mr);
}

/// Steps 6-8: the surface angle and bend of the main component.
void surface(const cv::Mat& main, ImageFeatures& f, ImageAngles& angles) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(main.clone(), contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  std::vector<cv::Point2d> pts;
  for (const auto& c : contours)
    for (const cv::Point& p : c) {
      const double X = (p.x - kC) / kCanonicalRadius, Y = (kC - p.y) / kCanonicalRadius;
      if (std::hypot(X, Y) < 1.0 - 2.0 * kRimBand) pts.emplace_back(X, Y);
    }
  if (pts.size() < 10) return;
  auto fit = [](const std::vector<cv::Point2d>& q, cv::Point2d& centre, cv::Point2d& dir) {
    double mx = 0, my = 0;
    for (const auto& p : q) {
      mx += p.x;
      my += p.y;
    }
    mx /= q.size();
    my /= q.size();
    double sxx = 0, sxy = 0, syy = 0;
    for (const auto& p : q) {
      sxx += (p.x - mx) * (p.x - mx);
      sxy += (p.x - mx) * (p.y - my);
      syy += (p.y - my) * (p.y - my);
    }
    const double theta = 0.5 * std::atan2(2 * sxy, sxx - syy);
    centre = {mx, my};
    dir = {std::cos(theta), std::sin(theta)};
  };
  cv::Point2d c, d;
  fit(pts, c, d);
  auto along = [&](const cv::Point2d& p) { return (p - c).dot(d); };
  double lo = 1e9, hi = -1e9;
  for (const auto& p : pts) {
    lo = std::min(lo, along(p));
    hi = std::max(hi, along(p));
  }
  std::vector<cv::Point2d> central;
  for (const auto& p : pts) {
    const double s = along(p);
    if (s >= lo + 0.2 * (hi - lo) && s <= hi - 0.2 * (hi - lo)) central.push_back(p);
  }
  if (central.size() >= 5) fit(central, c, d);
  if (d.x < 0 || (d.x == 0 && d.y < 0)) d = -d;
  angles.surfaceAngleDeg = std::atan2(d.y, d.x) / kDeg;
  if (angles.surfaceAngleDeg <= -90.0) angles.surfaceAngleDeg += 180.0;
  // Step 8: t = a s^2 + b s + c in the line's frame, s scaled to [-1, 1] over the extent.
  // n: across the surface, away from the bed (towards the empty part of the disc).
  cv::Point2d n(-d.y, d.x);
  const cv::Moments mo = cv::moments(main, true);
  const cv::Point2d centroid((mo.m10 / mo.m00 - kC) / kCanonicalRadius,
                             (kC - mo.m01 / mo.m00) / kCanonicalRadius);
  if ((centroid - c).dot(n) > 0) n = -n;
  lo = 1e9;
  hi = -1e9;
  for (const auto& p : pts) {
    lo = std::min(lo, (p - c).dot(d));
    hi = std::max(hi, (p - c).dot(d));
  }
  if (!(hi > lo)) return;
  const double mid = 0.5 * (hi + lo), half = 0.5 * (hi - lo);
  cv::Mat A(static_cast<int>(pts.size()), 3, CV_64F), t(static_cast<int>(pts.size()), 1, CV_64F);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double sv = ((pts[i] - c).dot(d) - mid) / half;
    A.at<double>(int(i), 0) = sv * sv;
    A.at<double>(int(i), 1) = sv;
    A.at<double>(int(i), 2) = 1.0;
    t.at<double>(int(i), 0) = (pts[i] - c).dot(n);
  }
  cv::Mat q;
  if (!cv::solve(A, t, q, cv::DECOMP_SVD)) return;
  f.surfaceBend = q.at<double>(0) / (hi - lo);
  const cv::Mat res = A * q - t;
  f.surfaceRoughness = std::sqrt(res.dot(res) / pts.size()) / (hi - lo);
}

}  // namespace

cv::Mat polarMask(const cv::Mat& canonicalMask) {
  checkMask(canonicalMask, "polarMask");
  cv::Mat f;
  canonicalMask.convertTo(f, CV_32F, 1.0 / 255.0);
  cv::threshold(f, f, 0.0, 1.0, cv::THRESH_BINARY);  // any non-zero value is bed
  cv::Mat mapX(kRhoRows, kPhiBins, CV_32F), mapY(kRhoRows, kPhiBins, CV_32F);
  for (int j = 0; j < kRhoRows; ++j)
    for (int k = 0; k < kPhiBins; ++k) {
      const double rho = (j + 0.5) / kRhoRows, phi = (lowerEdge(k) + 0.5 * kW) * kDeg;
      mapX.at<float>(j, k) = static_cast<float>(kC + kCanonicalRadius * rho * std::sin(phi));
      mapY.at<float>(j, k) = static_cast<float>(kC + kCanonicalRadius * rho * std::cos(phi));
    }
  cv::Mat polar;
  cv::remap(f, polar, mapX, mapY, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  return polar;
}

ImageRegime analyseBedMask(const cv::Mat& bed, const cv::Mat& flying, const cv::Mat& dilute) {
  checkMask(bed, "analyseBedMask: bed");
  if (!flying.empty()) checkMask(flying, "analyseBedMask: flying");
  if (!dilute.empty()) checkMask(dilute, "analyseBedMask: dilute");
  ImageRegime r;
  ImageFeatures& f = r.features;
  ImageAngles& a = r.angles;
  cv::Mat binary = bed != 0;
  const int bedPixels = cv::countNonZero(binary);
  if (bedPixels == 0) throw std::invalid_argument("no bed found: the bed mask is empty");
  const double discArea = std::numbers::pi * kCanonicalRadius * kCanonicalRadius;
  f.bedFraction = bedPixels / discArea;
  const cv::Moments mo = cv::moments(binary, true);
  f.centroidX = (mo.m10 / mo.m00 - kC) / kCanonicalRadius;
  f.centroidY = (kC - mo.m01 / mo.m00) / kCanonicalRadius;
  if (!flying.empty()) {
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(flying != 0, labels, stats, centroids, 8);
    f.flyingBlobs = n - 1;
    f.flyingArea = static_cast<double>(cv::countNonZero(flying)) / bedPixels;
  }
  if (!dilute.empty()) f.diluteArea = static_cast<double>(cv::countNonZero(dilute)) / bedPixels;
  f.thrownArea = f.flyingArea + f.diluteArea;
  // Main component.
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8);
  int mainLabel = 1;
  for (int k = 2; k < n; ++k)
    if (stats.at<int>(k, cv::CC_STAT_AREA) > stats.at<int>(mainLabel, cv::CC_STAT_AREA))
      mainLabel = k;
  const cv::Mat main = labels == mainLabel;

  // Steps 1-5 on the whole bed (a curtain touching the rim belongs to the rim arc).
  const cv::Mat polar = polarMask(binary);
  std::vector<int> bandRows;
  for (int j = 0; j < kRhoRows; ++j)
    if ((j + 0.5) / kRhoRows > 1.0 - kRimBand &&
        (j + 0.5) / kRhoRows <= 1.0 - 1.0 / kCanonicalRadius)
      bandRows.push_back(j);
  std::vector<double> band(kPhiBins, 0.0);
  std::vector<bool> on(kPhiBins);
  int onCount = 0;
  for (int k = 0; k < kPhiBins; ++k) {
    for (int j : bandRows) band[k] += polar.at<float>(j, k);
    band[k] /= bandRows.size();
    on[k] = band[k] >= 0.5;
    onCount += on[k];
  }
  // Bridge gaps of at most kMaxGapBins off bins between on bins (a missing bead or two).
  if (onCount > 0 && onCount < kPhiBins) {
    int start = 0;
    while (!on[start]) ++start;  // an on bin: walk the circle from it
    for (int i = 1; i <= kPhiBins; ++i) {
      if (on[wrap(start + i)]) continue;
      int len = 0;
      while (len < kPhiBins && !on[wrap(start + i + len)]) ++len;
      if (len <= kMaxGapBins)
        for (int g = 0; g < len; ++g) on[wrap(start + i + g)] = true;
      i += len;
    }
    onCount = static_cast<int>(std::count(on.begin(), on.end(), true));
  }
  f.rimCoverage = static_cast<double>(onCount) / kPhiBins;
  if (onCount == kPhiBins) {
    a.ring = true;
    a.wettedArcDeg = 360.0;
  } else if (onCount > 0) {
    // Arcs: start at an off bin so that no arc is cut by the wrap.
    int off = 0;
    while (on[off]) ++off;
    std::vector<Arc> arcs;
    for (long i = off + 1; i <= off + kPhiBins; ++i) {
      if (!on[wrap(i)]) continue;
      if (!arcs.empty() && arcs.back().last == i - 1)
        arcs.back().last = i;
      else
        arcs.push_back({i, i});
    }
    // Step 3: unwrapped so that the interval contains or lies nearest to 0.
    const Arc* best = nullptr;
    double bestDist = 1e9, bestShift = 0;
    for (const Arc& arc : arcs) {
      for (double shift : {-720.0, -360.0, 0.0, 360.0}) {
        const double s = lowerEdge(arc.first) + shift, e = lowerEdge(arc.last + 1) + shift;
        const double dist = (s <= 0 && e >= 0) ? 0.0 : std::min(std::abs(s), std::abs(e));
        const bool longer = best && (arc.last - arc.first) > (best->last - best->first);
        if (dist < bestDist - 1e-9 || (std::abs(dist - bestDist) <= 1e-9 && longer)) {
          best = &arc;
          bestDist = dist;
          bestShift = shift;
        }
      }
    }
    a.departureFromLowestDeg = endAngle(polar, bandRows, band, best->last, true) + bestShift;
    a.arcStartDeg = endAngle(polar, bandRows, band, best->first, false) + bestShift;
    a.departureFromHorizontalDeg = a.departureFromLowestDeg - 90.0;
    a.wettedArcDeg = a.departureFromLowestDeg - a.arcStartDeg;
  }
  surface(main, f, a);

  // Label and margin.
  std::vector<double> margins;
  auto test = [&](double value, double threshold) {
    margins.push_back(std::abs(value / threshold - 1.0));
    return value >= threshold;
  };
  if (test(f.rimCoverage, kRingCoverage)) {
    r.label = FlowRegime::Centrifuging;
  } else if (test(f.thrownArea, kThrownMin)) {
    r.label = FlowRegime::Cataracting;
  } else {
    r.label = std::isfinite(f.surfaceBend) && test(f.surfaceBend, kBendMin) ? FlowRegime::Cascading
                                                                            : FlowRegime::Rolling;
  }
  r.margin = *std::min_element(margins.begin(), margins.end());
  return r;
}

ImageClassification classifyImage(const cv::Mat& bgr, const ImageClassifyOptions& options) {
  ImageClassification out;
  out.frame.downDeg = options.downDeg;
  if (options.disc) {
    out.frame.disc = *options.disc;
  } else {
    out.detection = detectDisc(bgr);
    out.frame.disc = out.detection->disc;
  }
  out.frame.rotation = Rotation::Ccw;
  out.segmentation = segmentBed(bgr, out.frame);
  BedSegmentation& seg = out.segmentation;
  if (options.rotation) {
    if (*options.rotation == Rotation::Cw) {
      out.frame.rotation = Rotation::Cw;
      for (cv::Mat* m : {&seg.canonical, &seg.bed, &seg.main, &seg.flying, &seg.dilute})
        *m = mirrorCanonical(*m);
    }
  } else {
    out.rotationInferred = true;
    const cv::Moments mo = cv::moments(seg.main, true);
    const double x = (mo.m10 / mo.m00 - kC) / kCanonicalRadius;
    if (x < -kRotationShift) {
      out.frame.rotation = Rotation::Cw;
      for (cv::Mat* m : {&seg.canonical, &seg.bed, &seg.main, &seg.flying, &seg.dilute})
        *m = mirrorCanonical(*m);
    }
    out.rotationAmbiguous = std::abs(x) <= kRotationShift;
  }
  out.regime = analyseBedMask(seg.bed, seg.flying, seg.dilute);
  return out;
}

}  // namespace discsim
