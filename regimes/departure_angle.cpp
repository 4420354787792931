// SPDX-License-Identifier: MIT
#include "regimes/departure_angle.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace discsim {
namespace {

double median(std::vector<double> v) {
  const std::size_t n = v.size();
  std::sort(v.begin(), v.end());
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Arc {
  int first;        // bin index of the trailing end
  int length;       // bins
  double total;     // summed occupancy
  double distance;  // angular distance of [start, end] from phi = 0 (deg)
  double shift;     // multiple of 360 deg added to unwrap the arc towards phi = 0
};

}  // namespace

DepartureAngleEstimator::DepartureAngleEstimator(const DiscSpec& spec, double binDegrees,
                                                 double rimTolerance, double layerFraction,
                                                 double medianFraction)
    : geometry_(spec),
      sign_(spec.angularSpeed < 0.0 ? -1.0 : 1.0),
      tolerance_(rimTolerance),
      layerFraction_(layerFraction),
      medianFraction_(medianFraction) {
  if (!(binDegrees > 0.0) || binDegrees > 90.0)
    throw std::invalid_argument("DepartureAngleEstimator: binDegrees must be in (0, 90]");
  if (!(rimTolerance >= 0.0))
    throw std::invalid_argument("DepartureAngleEstimator: rimTolerance must be >= 0");
  if (!(layerFraction >= 0.0 && medianFraction >= 0.0) || layerFraction + medianFraction <= 0.0)
    throw std::invalid_argument(
        "DepartureAngleEstimator: layerFraction and medianFraction must be >= 0, not both 0");
  const int n = std::max(4, static_cast<int>(std::lround(360.0 / binDegrees)));
  width_ = 360.0 / n;
  counts_.assign(static_cast<std::size_t>(n), 0);
}

double DepartureAngleEstimator::polarAngleDeg(const Eigen::Vector3d& worldPoint) const {
  const Eigen::Vector3d l = geometry_.toPan(worldPoint);
  double phi = std::atan2(sign_ * l.x(), -l.y()) * (180.0 / std::numbers::pi);
  if (phi >= 180.0) phi -= 360.0;
  return phi;
}

bool DepartureAngleEstimator::touchesRim(const Eigen::Vector3d& worldPoint, double r) const {
  const DiscSpec& spec = geometry_.spec();
  const Eigen::Vector3d l = geometry_.toPan(worldPoint);
  if (!(l.z() >= 0.0 && l.z() <= spec.depth)) return false;
  const double rho = std::hypot(l.x(), l.y());
  return rho > spec.radius - r - tolerance_ * 2.0 * r;
}

void DepartureAngleEstimator::add(const BedSnapshot& snapshot) {
  snapshot.validate(false);
  const int n = bins();
  for (std::size_t i = 0; i < snapshot.size(); ++i) {
    if (snapshot.isLost(i)) continue;
    const Eigen::Vector3d& x = snapshot.position[i];
    if (!touchesRim(x, snapshot.radius[i])) continue;
    int k = static_cast<int>(std::floor((polarAngleDeg(x) + 180.0) / width_));
    k = std::clamp(k, 0, n - 1);
    ++counts_[static_cast<std::size_t>(k)];
    rimRadiusSum_ += snapshot.radius[i];
  }
  ++samples_;
}

std::vector<double> DepartureAngleEstimator::occupancy() const {
  std::vector<double> c(counts_.size(), 0.0);
  if (samples_ == 0) return c;
  for (std::size_t k = 0; k < c.size(); ++k)
    c[k] = static_cast<double>(counts_[k]) / static_cast<double>(samples_);
  return c;
}

void DepartureAngleEstimator::reset() {
  std::fill(counts_.begin(), counts_.end(), 0);
  rimRadiusSum_ = 0.0;
  samples_ = 0;
}

DepartureAngleResult DepartureAngleEstimator::result() const {
  DepartureAngleResult out;
  out.samples = samples_;
  const std::vector<double> c = occupancy();
  const int n = bins();
  std::vector<double> occupied;
  double total = 0.0;
  for (double v : c) {
    total += v;
    if (v > 0.0) occupied.push_back(v);
  }
  out.meanRimBeads = total;
  if (occupied.empty()) return out;
  out.valid = true;
  long seen = 0;
  for (long count : counts_) seen += count;
  const double r = rimRadiusSum_ / static_cast<double>(seen);
  const double spacingDeg = 2.0 * std::asin(std::min(1.0, r / (geometry_.spec().radius - r))) *
                            (180.0 / std::numbers::pi);
  out.layerBeads = width_ / spacingDeg;
  const double threshold =
      std::max(layerFraction_ * out.layerBeads, medianFraction_ * median(occupied));
  out.thresholdBeads = threshold;
  auto on = [&](int k) {
    const double v = c[static_cast<std::size_t>(((k % n) + n) % n)];
    return v > 0.0 && v >= threshold;
  };
  int onCount = 0;
  for (int k = 0; k < n; ++k) onCount += on(k) ? 1 : 0;
  out.rimOccupancy = static_cast<double>(onCount) / n;
  if (onCount == n) {
    out.centrifuging = true;
    return out;
  }
  // Rim beads were seen, but no bin reaches the threshold (a sparse bed whose rim contacts
  // wander): there is no arc, so no departure angle.
  if (onCount == 0) {
    out.valid = false;
    return out;
  }

  // Arcs: start scanning just after an "off" bin so that no arc is split by the wrap-around.
  int off = 0;
  while (on(off)) ++off;
  std::vector<Arc> arcs;
  for (int j = 1; j <= n; ++j) {
    const int k = (off + j) % n;
    if (!on(k)) continue;
    if (j > 1 && on((k - 1 + n) % n) && !arcs.empty()) {
      ++arcs.back().length;
      arcs.back().total += c[static_cast<std::size_t>(k)];
    } else {
      arcs.push_back({k, 1, c[static_cast<std::size_t>(k)], 0.0, 0.0});
    }
  }
  for (Arc& a : arcs) {
    const double start = binLowerEdgeDeg(a.first), end = start + a.length * width_;
    a.distance = 1e300;
    for (double shift : {-360.0, 0.0, 360.0}) {
      const double s = start + shift, e = end + shift;
      const double d = (s <= 0.0 && 0.0 <= e) ? 0.0 : std::min(std::abs(s), std::abs(e));
      if (d < a.distance) {
        a.distance = d;
        a.shift = shift;
      }
    }
  }
  const Arc* main = &arcs.front();
  for (const Arc& a : arcs) {
    const bool nearer = a.distance < main->distance - 1e-9;
    const bool tie = !nearer && a.distance <= main->distance + 1e-9;
    if (nearer ||
        (tie && (a.total > main->total || (a.total == main->total && a.first < main->first))))
      main = &a;
  }

  std::vector<double> arcValues;
  for (int j = 0; j < main->length; ++j)
    arcValues.push_back(c[static_cast<std::size_t>((main->first + j) % n)]);
  const double ref = median(arcValues);
  auto frac = [&](int k) {
    return std::min(1.0, c[static_cast<std::size_t>(((k % n) + n) % n)] / ref);
  };
  const int last = main->first + main->length - 1;  // may exceed n - 1: taken modulo n
  const double startEdge = binLowerEdgeDeg(main->first) + main->shift;
  const double endEdge = startEdge + main->length * width_;
  out.departureFromLowestDeg = endEdge - width_ + width_ * (frac(last) + frac(last + 1));
  out.arcStartDeg = startEdge + width_ - width_ * (frac(main->first) + frac(main->first - 1));
  out.departureFromHorizontalDeg = out.departureFromLowestDeg - 90.0;
  out.arcLengthDeg = out.departureFromLowestDeg - out.arcStartDeg;
  return out;
}

}  // namespace discsim
