// SPDX-License-Identifier: MIT
#include "regimes/disc_detect.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace discsim {

namespace {

constexpr int kRays = 360;

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  return v[m];
}

float sampleBilinear(const cv::Mat& f, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= f.cols || y0 + 1 >= f.rows) return -1.0f;
  const double ax = x - x0, ay = y - y0;
  const float* r0 = f.ptr<float>(y0);
  const float* r1 = f.ptr<float>(y0 + 1);
  return static_cast<float>((1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x0 + 1]) +
                            ay * ((1 - ax) * r1[x0] + ax * r1[x0 + 1]));
}

/// |dI/dr| on each ray (rows) at radii rMin + k (columns); -1 where off the image.
struct Profile {
  double cx, cy, rMin;
  int samples;
  std::vector<std::vector<double>> edge;  // [ray][k]
  double radius(int k) const { return rMin + k; }
};

Profile radialProfile(const cv::Mat& f, double cx, double cy, double rMin, double rMax) {
  Profile p{cx, cy, rMin, std::max(3, static_cast<int>(rMax - rMin)), {}};
  p.edge.assign(kRays, std::vector<double>(p.samples, -1.0));
  for (int a = 0; a < kRays; ++a) {
    const double t = 2.0 * std::numbers::pi * a / kRays, c = std::cos(t), s = std::sin(t);
    std::vector<float> v(p.samples + 2);
    for (int k = 0; k < p.samples + 2; ++k) {
      const double r = rMin - 1 + k;
      v[k] = sampleBilinear(f, cx + r * c, cy + r * s);
    }
    for (int k = 0; k < p.samples; ++k)
      if (v[k] >= 0 && v[k + 2] >= 0) p.edge[a][k] = 0.5 * std::abs(v[k + 2] - v[k]);
  }
  return p;
}

std::vector<double> medianProfile(const Profile& p) {
  std::vector<double> s(p.samples, 0.0);
  for (int k = 0; k < p.samples; ++k) {
    std::vector<double> col;
    for (int a = 0; a < kRays; ++a)
      if (p.edge[a][k] >= 0) col.push_back(p.edge[a][k]);
    // A radius mostly off the image has no median worth the name.
    s[k] = col.size() * 2 >= kRays ? median(col) : 0.0;
  }
  return s;
}

/// Kasa fit of a circle to points; returns false for fewer than 5 points or a degenerate set.
bool fitCircle(const std::vector<cv::Point2d>& pts, DiscCircle& out) {
  if (pts.size() < 5) return false;
  // Minimise sum (x^2 + y^2 + D x + E y + F)^2.
  cv::Mat A(static_cast<int>(pts.size()), 3, CV_64F), b(static_cast<int>(pts.size()), 1, CV_64F);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    A.at<double>(int(i), 0) = pts[i].x;
    A.at<double>(int(i), 1) = pts[i].y;
    A.at<double>(int(i), 2) = 1.0;
    b.at<double>(int(i), 0) = -(pts[i].x * pts[i].x + pts[i].y * pts[i].y);
  }
  cv::Mat x;
  if (!cv::solve(A, b, x, cv::DECOMP_SVD)) return false;
  const double D = x.at<double>(0), E = x.at<double>(1), F = x.at<double>(2);
  const double cx = -0.5 * D, cy = -0.5 * E, r2 = cx * cx + cy * cy - F;
  if (!(r2 > 0) || !std::isfinite(r2)) return false;
  out = {cx, cy, std::sqrt(r2)};
  return true;
}

/// Step 5: edge points within +-3 % of radius r on every ray, robust circle fit.
DiscCircle refine(const cv::Mat& f, double cx, double cy, double r,
                  std::vector<cv::Point2d>* edgePoints) {
  const double half = std::max(2.0, 0.03 * r);
  const Profile p = radialProfile(f, cx, cy, std::max(1.0, r - half), r + half);
  std::vector<cv::Point2d> pts;
  for (int a = 0; a < kRays; ++a) {
    int best = -1;
    for (int k = 0; k < p.samples; ++k)
      if (p.edge[a][k] >= 0 && (best < 0 || p.edge[a][k] > p.edge[a][best])) best = k;
    if (best < 0) continue;
    const double t = 2.0 * std::numbers::pi * a / kRays, rr = p.radius(best);
    pts.emplace_back(cx + rr * std::cos(t), cy + rr * std::sin(t));
  }
  if (edgePoints) *edgePoints = pts;
  DiscCircle c{cx, cy, r};
  std::vector<cv::Point2d> kept = pts;
  for (int pass = 0; pass < 3; ++pass) {
    DiscCircle fit;
    if (!fitCircle(kept, fit)) break;
    c = fit;
    std::vector<double> res;
    for (const auto& q : pts) res.push_back(std::abs(std::hypot(q.x - c.cx, q.y - c.cy) - c.r));
    const double cut = std::max(1.0, 2.5 * median(res));
    kept.clear();
    for (std::size_t i = 0; i < pts.size(); ++i)
      if (res[i] <= cut) kept.push_back(pts[i]);
  }
  return c;
}

}  // namespace

DiscDetection detectDisc(const cv::Mat& bgr) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw std::invalid_argument("detectDisc: an 8-bit BGR image expected");
  cv::Mat gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  const double scale = std::min(1.0, 512.0 / std::max(bgr.cols, bgr.rows));
  cv::Mat small;
  if (scale < 1.0)
    cv::resize(gray, small, cv::Size(), scale, scale, cv::INTER_AREA);
  else
    small = gray;
  cv::GaussianBlur(small, small, cv::Size(0, 0), 1.5);
  const int minSide = std::min(small.cols, small.rows), maxSide = std::max(small.cols, small.rows);

  std::vector<cv::Vec3f> circles;
  for (double acc : {40.0, 25.0, 15.0}) {
    cv::HoughCircles(small, circles, cv::HOUGH_GRADIENT, 1.0, maxSide, 120.0, acc,
                     static_cast<int>(0.2 * minSide), static_cast<int>(0.75 * maxSide));
    if (!circles.empty()) break;
  }
  const std::string advice =
      " (is it a front view of a pan or drum? pass --disc cx,cy,r to give the disc's circle)";
  if (circles.empty())
    throw std::invalid_argument("no disc found: no circle in the image" + advice);

  cv::Mat f;
  small.convertTo(f, CV_32F);
  const double cx0 = circles[0][0], cy0 = circles[0][1], r0 = circles[0][2];
  const Profile p = radialProfile(f, cx0, cy0, 0.4 * r0, 1.3 * r0);
  const std::vector<double> s = medianProfile(p);
  const double sMax = *std::max_element(s.begin(), s.end());
  if (!(sMax > 0)) throw std::invalid_argument("no disc found: no circular edge" + advice);
  auto isPeak = [&](int k) {
    return k > 0 && k + 1 < p.samples && s[k] >= s[k - 1] && s[k] >= s[k + 1] && s[k] > 0;
  };
  int outer = -1;
  for (int k = p.samples - 2; k > 0 && outer < 0; --k)
    if (isPeak(k) && s[k] >= 0.5 * sMax) outer = k;
  if (outer < 0) outer = static_cast<int>(std::max_element(s.begin(), s.end()) - s.begin());
  DiscDetection d;
  d.outline = refine(f, cx0, cy0, p.radius(outer), nullptr);
  // The inner edge, on the profile about the refined outline's centre.
  const double rOuter = d.outline.r;
  const Profile q = radialProfile(f, d.outline.cx, d.outline.cy, 0.4 * rOuter, 1.05 * rOuter);
  const std::vector<double> sq = medianProfile(q);
  auto isPeakQ = [&](int k) {
    return k > 0 && k + 1 < q.samples && sq[k] >= sq[k - 1] && sq[k] >= sq[k + 1] && sq[k] > 0;
  };
  double sOuter = 0;
  for (int k = 0; k < q.samples; ++k)
    if (std::abs(q.radius(k) - rOuter) <= 2.0) sOuter = std::max(sOuter, sq[k]);
  int inner = -1;
  for (int k = 1; k + 1 < q.samples; ++k) {
    const double r = q.radius(k);
    if (r < 0.5 * rOuter || r > 0.97 * rOuter || !isPeakQ(k)) continue;
    if (inner < 0 || sq[k] > sq[inner]) inner = k;
  }
  std::vector<cv::Point2d> pts;
  if (inner >= 0 && sq[inner] >= 0.2 * sOuter) {
    d.disc = refine(f, d.outline.cx, d.outline.cy, q.radius(inner), &pts);
    d.innerEdge = true;
  } else {
    d.disc = refine(f, d.outline.cx, d.outline.cy, rOuter, &pts);
  }
  int near = 0;
  const double tol = std::max(2.0, 0.015 * d.disc.r);
  for (const auto& q : pts)
    if (std::abs(std::hypot(q.x - d.disc.cx, q.y - d.disc.cy) - d.disc.r) <= tol) ++near;
  d.support = static_cast<double>(near) / kRays;
  if (d.support < kMinSupport) {
    std::ostringstream m;
    m << "no disc found: the best circle (centre " << d.disc.cx / scale << ", " << d.disc.cy / scale
      << ", radius " << d.disc.r / scale << " px) is supported by only "
      << static_cast<int>(100 * d.support) << " % of the rim ("
      << static_cast<int>(100 * kMinSupport) << " % needed)" << advice;
    throw std::invalid_argument(m.str());
  }
  for (DiscCircle* c : {&d.disc, &d.outline}) {
    c->cx /= scale;
    c->cy /= scale;
    c->r /= scale;
  }
  // Reduction maps full-resolution pixel centre x to (x + 0.5) scale - 0.5.
  for (DiscCircle* c : {&d.disc, &d.outline}) {
    c->cx += 0.5 / scale - 0.5;
    c->cy += 0.5 / scale - 0.5;
  }
  return d;
}

DiscCircle parseDiscCircle(const std::string& text, const std::string& option) {
  std::stringstream in(text);
  double v[3];
  char sep[2] = {0, 0};
  const std::string expect = option + " " + text +
                             ": expected cx,cy,r in pixels (centre x, centre y from the top-left "
                             "corner, radius > 0)";
  if (!(in >> v[0] >> sep[0] >> v[1] >> sep[1] >> v[2]) || sep[0] != ',' || sep[1] != ',')
    throw std::invalid_argument(expect);
  in >> std::ws;
  if (!in.eof()) throw std::invalid_argument(expect);
  for (double x : v)
    if (!std::isfinite(x)) throw std::invalid_argument(expect);
  if (!(v[2] > 0)) throw std::invalid_argument(expect);
  return {v[0], v[1], v[2]};
}

}  // namespace discsim
