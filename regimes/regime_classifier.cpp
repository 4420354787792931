// SPDX-License-Identifier: MIT
#include "regimes/regime_classifier.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>
#include <unordered_map>

namespace discsim {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kBallisticWindow = 0.1;  // s: the next snapshot must follow within this
constexpr double kRimTolerance = 0.1;     // x 2 r, as DepartureAngleEstimator's default

double mean(const std::vector<double>& v) {
  if (v.empty()) return RegimeFeatures::kNaN;
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double standardDeviation(const std::vector<double>& v) {
  if (v.size() < 2) return v.empty() ? RegimeFeatures::kNaN : 0.0;
  const double m = mean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size()));
}

/// Which beads touch another bead (centre distance < r_i + r_j + gap), by a uniform grid.
std::vector<std::uint8_t> touchingBeads(const std::vector<Eigen::Vector3d>& x,
                                        const std::vector<double>& r, double gap) {
  const std::size_t n = x.size();
  std::vector<std::uint8_t> touching(n, 0);
  if (n < 2) return touching;
  const double rMax = *std::max_element(r.begin(), r.end());
  const double cell = 2.0 * rMax + gap;
  auto key = [](long i, long j, long k) {
    return (i & 0x1fffff) | ((j & 0x1fffff) << 21) | ((k & 0x1fffff) << 42);
  };
  auto cellOf = [&](double v) { return static_cast<long>(std::floor(v / cell)); };
  std::unordered_map<long, std::vector<std::size_t>> grid;
  grid.reserve(n);
  for (std::size_t a = 0; a < n; ++a)
    grid[key(cellOf(x[a].x()), cellOf(x[a].y()), cellOf(x[a].z()))].push_back(a);
  for (std::size_t a = 0; a < n; ++a) {
    if (touching[a]) continue;
    const long ci = cellOf(x[a].x()), cj = cellOf(x[a].y()), ck = cellOf(x[a].z());
    for (long di = -1; di <= 1 && !touching[a]; ++di)
      for (long dj = -1; dj <= 1 && !touching[a]; ++dj)
        for (long dk = -1; dk <= 1 && !touching[a]; ++dk) {
          const auto it = grid.find(key(ci + di, cj + dj, ck + dk));
          if (it == grid.end()) continue;
          for (std::size_t b : it->second) {
            if (b == a) continue;
            const double reach = r[a] + r[b] + gap;
            if ((x[a] - x[b]).squaredNorm() < reach * reach) {
              touching[a] = touching[b] = 1;
              break;
            }
          }
        }
  }
  return touching;
}

/// Least-squares polynomial fit of degree `degree` (1 or 2); returns the coefficients (constant
/// first) and the RMS residual.
std::pair<Eigen::VectorXd, double> polyFit(const std::vector<double>& u,
                                           const std::vector<double>& h, int degree) {
  const Eigen::Index n = static_cast<Eigen::Index>(u.size());
  Eigen::MatrixXd a(n, degree + 1);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    double p = 1.0;
    for (int k = 0; k <= degree; ++k, p *= u[static_cast<std::size_t>(i)]) a(i, k) = p;
    b(i) = h[static_cast<std::size_t>(i)];
  }
  const Eigen::VectorXd c = a.colPivHouseholderQr().solve(b);
  const double rms = std::sqrt((a * c - b).squaredNorm() / static_cast<double>(n));
  return {c, rms};
}

}  // namespace

RegimeLabel classifyRegime(const RegimeFeatures& f, const RegimeThresholds& t) {
  struct Rule {
    FlowRegime regime;
    double feature, threshold;
    const char* name;
  };
  const Rule rules[] = {
      {FlowRegime::Centrifuging, f.rimCoverage, t.centrifugingCoverage, "rim_coverage"},
      {FlowRegime::Slipping, f.slipRatio, t.slippingSlip, "slip_ratio"},
      {FlowRegime::Cataracting, f.freeFlightFraction, t.cataractingFreeFlight,
       "free_flight_fraction"},
      {FlowRegime::Cascading, f.surfaceNonflatness, t.cascadingNonflatness, "surface_nonflatness"},
      {FlowRegime::Slumping, f.surfaceAngleStdDeg, t.slumpingAngleStd, "surface_angle_std_deg"},
  };
  RegimeLabel label;
  label.regime = FlowRegime::Rolling;
  double margin = std::numeric_limits<double>::infinity();
  FlowRegime runnerUp = FlowRegime::Rolling;
  for (std::size_t i = 0; i < std::size(rules); ++i) {
    const Rule& r = rules[i];
    if (!std::isfinite(r.feature)) {
      label.unmeasured.push_back(r.name);
      continue;
    }
    const double m = std::abs(std::log(std::max(r.feature, r.threshold / 100.0) / r.threshold));
    const bool holds = r.feature >= r.threshold;
    if (holds) {
      // The deciding rule: below its threshold the next rule that holds (or rolling) decides.
      FlowRegime next = FlowRegime::Rolling;
      for (std::size_t j = i + 1; j < std::size(rules); ++j)
        if (std::isfinite(rules[j].feature) && rules[j].feature >= rules[j].threshold) {
          next = rules[j].regime;
          break;
        }
      if (m < margin) margin = m, runnerUp = next;
      label.regime = r.regime;
      break;
    }
    if (m < margin) margin = m, runnerUp = r.regime;
  }
  label.margin = std::isfinite(margin) ? margin : 0.0;
  label.runnerUp = runnerUp;
  return label;
}

nlohmann::json regimeJson(const RegimeFeatures& f, const RegimeLabel& label,
                          const RegimeThresholds& t) {
  auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); };
  nlohmann::json j;
  j["label"] = std::string(regimeName(label.regime));
  j["margin"] = label.margin;
  j["runner_up"] = std::string(regimeName(label.runnerUp));
  j["unmeasured"] = label.unmeasured;
  j["features"] = {{"slip_ratio", num(f.slipRatio)},
                   {"rim_coverage", num(f.rimCoverage)},
                   {"free_flight_fraction", num(f.freeFlightFraction)},
                   {"surface_angle_deg", num(f.surfaceAngleDeg)},
                   {"surface_angle_std_deg", num(f.surfaceAngleStdDeg)},
                   {"surface_curvature", num(f.surfaceCurvature)},
                   {"surface_nonflatness", num(f.surfaceNonflatness)},
                   {"ballistic_checked", f.ballisticChecked},
                   {"samples", f.samples},
                   {"surface_samples", f.surfaceSamples}};
  j["thresholds"] = {{"centrifuging_rim_coverage", t.centrifugingCoverage},
                     {"slipping_slip_ratio", t.slippingSlip},
                     {"cataracting_free_flight_fraction", t.cataractingFreeFlight},
                     {"cascading_surface_nonflatness", t.cascadingNonflatness},
                     {"slumping_surface_angle_std_deg", t.slumpingAngleStd}};
  return j;
}

RegimeFeatures regimeFeaturesFromJson(const nlohmann::json& j) {
  if (!j.is_object()) throw std::invalid_argument("regime features: not a JSON object");
  auto num = [&](const char* key) {
    const auto it = j.find(key);
    return it != j.end() && it->is_number() ? it->get<double>() : RegimeFeatures::kNaN;
  };
  RegimeFeatures f;
  f.slipRatio = num("slip_ratio");
  f.rimCoverage = num("rim_coverage");
  f.freeFlightFraction = num("free_flight_fraction");
  f.surfaceAngleDeg = num("surface_angle_deg");
  f.surfaceAngleStdDeg = num("surface_angle_std_deg");
  f.surfaceCurvature = num("surface_curvature");
  f.surfaceNonflatness = num("surface_nonflatness");
  f.ballisticChecked = j.value("ballistic_checked", false);
  f.samples = j.value("samples", 0L);
  f.surfaceSamples = j.value("surface_samples", 0L);
  return f;
}

RegimeFeatureEstimator::RegimeFeatureEstimator(const DiscSpec& spec, const Eigen::Vector3d& gravity,
                                               double contactGap)
    : geometry_(spec),
      sign_(spec.angularSpeed < 0.0 ? -1.0 : 1.0),
      gravity_(gravity),
      contactGap_(contactGap),
      coverage_(spec) {
  if (!(contactGap >= 0.0))
    throw std::invalid_argument("RegimeFeatureEstimator: contactGap must be >= 0");
}

RegimeFeatureEstimator::Frame RegimeFeatureEstimator::frameOf(const BedSnapshot& s,
                                                              double time) const {
  const DiscSpec& spec = geometry_.spec();
  Frame f;
  f.time = time;
  std::vector<double> radius;
  double sumRadius = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.isLost(i)) continue;
    const Eigen::Vector3d l = geometry_.toPan(s.position[i]);
    if (!(l.z() >= 0.0 && l.z() <= spec.depth)) continue;
    if (!(l.x() * l.x() + l.y() * l.y() <= spec.radius * spec.radius)) continue;
    f.index.push_back(i);
    f.local.push_back(l);
    f.velocity.push_back(s.velocity[i]);
    radius.push_back(s.radius[i]);
    sumRadius += s.radius[i];
  }
  if (f.index.empty()) return f;
  f.diameter = 2.0 * sumRadius / static_cast<double>(f.index.size());
  const double gap = contactGap_ * f.diameter;
  f.touching = touchingBeads(f.local, radius, gap);
  f.clear.assign(f.index.size(), 0);
  for (std::size_t j = 0; j < f.index.size(); ++j) {
    const Eigen::Vector3d& l = f.local[j];
    const double r = radius[j];
    const double baseGap = l.z() - r;
    const double rimGap = spec.radius - std::hypot(l.x(), l.y()) - r;
    if (baseGap < gap || rimGap < gap) f.touching[j] = 1;
    f.clear[j] = baseGap > f.diameter && rimGap > f.diameter;
  }
  return f;
}

RegimeFeatureEstimator::Surface RegimeFeatureEstimator::surfaceOf(const Frame& f) const {
  Surface out;
  const double R = geometry_.spec().radius;
  const double d = f.diameter;
  std::vector<Eigen::Vector2d> p;
  for (std::size_t j = 0; j < f.local.size(); ++j)
    if (f.touching[j]) p.emplace_back(f.local[j].x(), f.local[j].y());
  if (p.size() < 10) return out;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& q : p) c += q;
  c /= static_cast<double>(p.size());
  if (c.norm() < 0.25 * R) return out;  // no heap against one side of the rim (e.g. a ring)
  // For a heap against one side of the rim the line from its centroid to the pan centre is its
  // axis of symmetry (exactly so for a circular segment): n along it, t across.
  const Eigen::Vector2d n = -c.normalized();
  const Eigen::Vector2d t(-n.y(), n.x());
  // Strips of width d along t; the surface point of each is the bead furthest along n.
  std::map<long, std::pair<int, double>> strips;  // strip -> (beads, max h)
  for (const auto& q : p) {
    const double u = t.dot(q - c), h = n.dot(q - c);
    auto& s = strips.try_emplace(static_cast<long>(std::floor(u / d)), 0, -1e300).first->second;
    ++s.first;
    s.second = std::max(s.second, h);
  }
  std::vector<double> us, hs;
  for (const auto& [k, s] : strips) {
    if (s.first < 3) continue;
    const double u = (static_cast<double>(k) + 0.5) * d;
    const Eigen::Vector2d q = c + u * t + s.second * n;
    if (R - q.norm() <= 2.0 * d) continue;  // the bed meets the rim here, not the free surface
    us.push_back(u);
    hs.push_back(s.second);
  }
  if (us.size() < 5) return out;
  const auto [line, rmsLine] = polyFit(us, hs, 1);
  const Eigen::VectorXd quad = polyFit(us, hs, 2).first;
  Eigen::Vector2d dir = (t + line(1) * n).normalized();
  if (sign_ * dir.x() < 0.0) dir = -dir;  // towards the rising side
  out.angleDeg = std::atan2(dir.y(), std::abs(dir.x())) * kRadToDeg;
  out.curvature = quad(2) * R;
  out.nonflatness = rmsLine / R;
  return out;
}

RegimeFeatureEstimator::Surface RegimeFeatureEstimator::surfaceOf(
    const BedSnapshot& snapshot) const {
  snapshot.validate(false);
  return surfaceOf(frameOf(snapshot, 0.0));
}

void RegimeFeatureEstimator::closePending(const Frame* next) {
  if (!hasPending_) return;
  const Frame& f = pending_;
  if (f.index.empty()) return;
  const bool ballistic = next && next->time > f.time && next->time - f.time <= kBallisticWindow;
  std::unordered_map<std::size_t, std::size_t> nextPos;
  if (ballistic)
    for (std::size_t j = 0; j < next->index.size(); ++j) nextPos[next->index[j]] = j;
  long flying = 0;
  for (std::size_t j = 0; j < f.index.size(); ++j) {
    if (f.touching[j] || !f.clear[j]) continue;
    if (ballistic) {
      const auto it = nextPos.find(f.index[j]);
      if (it == nextPos.end()) continue;
      const std::size_t m = it->second;
      if (next->touching[m]) continue;
      const double dt = next->time - f.time;
      const double err = (next->velocity[m] - f.velocity[j] - gravity_ * dt).norm();
      if (err >= 0.25 * gravity_.norm() * dt + 0.05) continue;
    }
    ++flying;
  }
  if (ballistic) anyBallistic_ = true;
  sumFree_ += static_cast<double>(flying) / static_cast<double>(f.index.size());
  ++freeSamples_;
}

void RegimeFeatureEstimator::add(const BedSnapshot& snapshot, double time) {
  snapshot.validate(true);
  if (hasPending_ && time < pending_.time)
    throw std::invalid_argument("RegimeFeatureEstimator: snapshots out of time order");
  Frame f = frameOf(snapshot, time);
  ++samples_;

  // Slip of the rim beads against the wall, and the co-moving beads for the coverage.
  const double R = geometry_.spec().radius;
  const double omega = geometry_.angularSpeed();
  coverageLost_.assign(snapshot.size(), 1);
  double along = 0.0, wall = 0.0;
  for (std::size_t j = 0; j < f.index.size(); ++j) {
    const Eigen::Vector3d& l = f.local[j];
    const Eigen::Vector2d w(-omega * l.y(), omega * l.x());
    const double wn = w.norm();
    if (wn <= 0.0) continue;
    const Eigen::Vector3d v = geometry_.toPan(geometry_.spec().origin + f.velocity[j]);
    const double vAlong = Eigen::Vector2d(v.x(), v.y()).dot(w) / wn;
    if (vAlong >= 0.5 * wn) coverageLost_[f.index[j]] = 0;
    const double r = snapshot.radius[f.index[j]];
    if (std::hypot(l.x(), l.y()) > R - r - kRimTolerance * 2.0 * r) {
      along += vAlong;
      wall += wn;
    }
  }
  if (wall > 0.0) {
    sumSlip_ += 1.0 - along / wall;
    ++slipSamples_;
  }
  if (omega != 0.0)
    coverage_.add(
        BedSnapshot{snapshot.position, snapshot.velocity, snapshot.radius, coverageLost_});

  const Surface s = surfaceOf(f);
  if (std::isfinite(s.angleDeg)) {
    angles_.push_back(s.angleDeg);
    curvatures_.push_back(s.curvature);
    nonflatness_.push_back(s.nonflatness);
  }
  closePending(&f);
  pending_ = std::move(f);
  hasPending_ = true;
}

RegimeFeatures RegimeFeatureEstimator::result() const {
  RegimeFeatures out;
  out.samples = samples_;
  out.surfaceSamples = static_cast<long>(angles_.size());
  out.slipRatio = slipSamples_ ? sumSlip_ / static_cast<double>(slipSamples_) : out.kNaN;
  if (coverage_.samples() > 0) out.rimCoverage = coverage_.result().rimOccupancy;
  // The last frame has no successor yet: count it with the one-snapshot test.
  RegimeFeatureEstimator copy = *this;
  copy.closePending(nullptr);
  out.freeFlightFraction =
      copy.freeSamples_ ? copy.sumFree_ / static_cast<double>(copy.freeSamples_) : out.kNaN;
  out.ballisticChecked = copy.anyBallistic_;
  out.surfaceAngleDeg = mean(angles_);
  out.surfaceAngleStdDeg = standardDeviation(angles_);
  out.surfaceCurvature = mean(curvatures_);
  out.surfaceNonflatness = mean(nonflatness_);
  return out;
}

}  // namespace discsim
