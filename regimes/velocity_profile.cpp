// SPDX-License-Identifier: MIT
#include "regimes/velocity_profile.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <ostream>
#include <stdexcept>
#include <utility>

namespace discsim {
namespace {

/// Nearest-rank 95th percentile: the ceil(0.95 N)-th smallest value (integer arithmetic).
double percentile95(std::vector<double> v) {
  const std::size_t n = v.size();
  const std::size_t rank = (95 * n + 99) / 100;  // ceil(0.95 n), >= 1 for n >= 1
  const auto it = v.begin() + static_cast<std::ptrdiff_t>(rank - 1);
  std::nth_element(v.begin(), it, v.end());
  return *it;
}

}  // namespace

VelocityProfileEstimator::VelocityProfileEstimator(const DiscSpec& spec, int points, int nearest)
    : geometry_(spec),
      sign_(spec.angularSpeed < 0.0 ? -1.0 : 1.0),
      points_(points),
      nearest_(nearest) {
  if (points < 2) throw std::invalid_argument("VelocityProfileEstimator: points must be >= 2");
  if (nearest < 1) throw std::invalid_argument("VelocityProfileEstimator: nearest must be >= 1");
  sumStreamwise_.assign(static_cast<std::size_t>(points), 0.0);
  sumSpeed_.assign(static_cast<std::size_t>(points), 0.0);
}

void VelocityProfileEstimator::bedBeads(const BedSnapshot& snapshot,
                                        std::vector<Eigen::Vector3d>& local,
                                        std::vector<std::size_t>& index) const {
  const DiscSpec& spec = geometry_.spec();
  local.clear();
  index.clear();
  for (std::size_t i = 0; i < snapshot.size(); ++i) {
    if (snapshot.isLost(i)) continue;
    const Eigen::Vector3d l = geometry_.toPan(snapshot.position[i]);
    if (!(l.z() >= 0.0 && l.z() <= spec.depth)) continue;
    if (!(l.x() * l.x() + l.y() * l.y() <= spec.radius * spec.radius)) continue;
    local.push_back(l);
    index.push_back(i);
  }
}

std::optional<ProfileLine> VelocityProfileEstimator::estimateLine(
    const BedSnapshot& snapshot) const {
  snapshot.validate(false);
  std::vector<Eigen::Vector3d> local;
  std::vector<std::size_t> index;
  bedBeads(snapshot, local, index);
  if (local.empty()) return std::nullopt;

  ProfileLine line;
  std::vector<double> tops;
  double sumRadius = 0.0;
  for (std::size_t j = 0; j < local.size(); ++j) {
    const double r = snapshot.radius[index[j]];
    tops.push_back(local[j].z() + r);
    sumRadius += r;
  }
  const double d = 2.0 * sumRadius / static_cast<double>(local.size());
  line.zMid = 0.5 * percentile95(tops);
  line.slabHalfWidth = d;
  line.stripHalfWidth = d;
  line.beadRadius = 0.5 * d;

  std::vector<Eigen::Vector2d> slab;
  for (const Eigen::Vector3d& l : local)
    if (std::abs(l.z() - line.zMid) < line.slabHalfWidth) slab.emplace_back(l.x(), l.y());
  if (slab.empty()) return std::nullopt;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : slab) c += p;
  c /= static_cast<double>(slab.size());
  if (c.norm() < d) return std::nullopt;
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector2d& p : slab) cov += (p - c) * (p - c).transpose();
  cov /= static_cast<double>(slab.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  Eigen::Vector2d t = eig.eigenvectors().col(1).normalized();  // largest eigenvalue
  Eigen::Vector2d n(-t.y(), t.x());
  if (n.dot(c) > 0.0) n = -n;  // towards the pan centre
  line.centroid = c;
  line.normal = n;
  const double R = geometry_.spec().radius;
  const double cn = c.dot(n);
  line.rimOffset = -cn - std::sqrt(std::max(0.0, cn * cn - c.squaredNorm() + R * R));
  const Eigen::Vector2d q = line.rimPoint();
  const Eigen::Vector2d wall = sign_ * Eigen::Vector2d(-q.y(), q.x());  // sign(Omega) e3 x q
  if (t.dot(wall) < 0.0) t = -t;
  line.streamwise = t;
  line.surfaceDistance = 0.0;
  const double D = surfaceDistance(snapshot, line);
  if (!std::isfinite(D)) return std::nullopt;
  line.surfaceDistance = D;
  return line;
}

double VelocityProfileEstimator::surfaceDistance(const BedSnapshot& snapshot,
                                                 const ProfileLine& line) const {
  std::vector<Eigen::Vector3d> local;
  std::vector<std::size_t> index;
  bedBeads(snapshot, local, index);
  std::vector<double> heights;
  for (const Eigen::Vector3d& l : local) {
    if (!(std::abs(l.z() - line.zMid) < line.slabHalfWidth)) continue;
    const Eigen::Vector2d rel = Eigen::Vector2d(l.x(), l.y()) - line.centroid;
    if (std::abs(rel.dot(line.streamwise)) < line.stripHalfWidth)
      heights.push_back(rel.dot(line.normal));
  }
  if (heights.empty()) return std::numeric_limits<double>::quiet_NaN();
  return percentile95(std::move(heights)) - line.rimOffset + line.beadRadius;
}

void VelocityProfileEstimator::setLine(const ProfileLine& line) {
  ProfileLine l = line;
  l.normal.normalize();
  l.streamwise.normalize();
  line_ = l;
  std::fill(sumStreamwise_.begin(), sumStreamwise_.end(), 0.0);
  std::fill(sumSpeed_.begin(), sumSpeed_.end(), 0.0);
  sumSurface_ = 0.0;
  samples_ = 0;
}

bool VelocityProfileEstimator::add(const BedSnapshot& snapshot) {
  snapshot.validate(true);
  if (!line_) {
    std::optional<ProfileLine> l = estimateLine(snapshot);
    if (!l) return false;
    setLine(*l);
  }
  const ProfileLine& line = *line_;
  const double D = surfaceDistance(snapshot, line);
  if (!std::isfinite(D)) return false;

  std::vector<Eigen::Vector3d> local;
  std::vector<std::size_t> index;
  bedBeads(snapshot, local, index);
  std::vector<Eigen::Vector2d> slab;
  std::vector<std::size_t> slabIndex;
  for (std::size_t j = 0; j < local.size(); ++j) {
    if (std::abs(local[j].z() - line.zMid) < line.slabHalfWidth) {
      slab.emplace_back(local[j].x(), local[j].y());
      slabIndex.push_back(index[j]);
    }
  }
  const std::size_t k = static_cast<std::size_t>(nearest_);
  if (slab.size() < k) return false;

  const Eigen::Vector3d T =
      line.streamwise.x() * geometry_.across() + line.streamwise.y() * geometry_.upSlope();
  const Eigen::Vector2d q = line.rimPoint();
  std::vector<std::pair<double, std::size_t>> order(slab.size());
  for (int m = 0; m < points_; ++m) {
    const double u = line.surfaceDistance * m / (points_ - 1);
    const Eigen::Vector2d p = q + u * line.normal;
    for (std::size_t j = 0; j < slab.size(); ++j) order[j] = {(slab[j] - p).squaredNorm(), j};
    std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(k), order.end());
    double streamwise = 0.0, speed = 0.0;
    for (std::size_t j = 0; j < k; ++j) {
      const Eigen::Vector3d& v = snapshot.velocity[slabIndex[order[j].second]];
      streamwise += v.dot(T);
      speed += v.norm();
    }
    sumStreamwise_[static_cast<std::size_t>(m)] += streamwise / static_cast<double>(k);
    sumSpeed_[static_cast<std::size_t>(m)] += speed / static_cast<double>(k);
  }
  sumSurface_ += D;
  ++samples_;
  return true;
}

VelocityProfileResult VelocityProfileEstimator::result() const {
  VelocityProfileResult out;
  out.line = line_;
  out.samples = samples_;
  if (!line_ || samples_ == 0) return out;
  const double n = static_cast<double>(samples_);
  for (int m = 0; m < points_; ++m) {
    const std::size_t i = static_cast<std::size_t>(m);
    out.profile.push_back(
        {line_->surfaceDistance * m / (points_ - 1), sumStreamwise_[i] / n, sumSpeed_[i] / n});
  }
  out.surfaceDistance_m = sumSurface_ / n;
  for (std::size_t i = 0; i + 1 < out.profile.size(); ++i) {
    const VelocityProfilePoint &a = out.profile[i], &b = out.profile[i + 1];
    if (a.streamwiseVelocity_mps > 0.0 && b.streamwiseVelocity_mps <= 0.0) {
      out.found = true;
      out.passiveLayer_m = a.distanceFromRim_m +
                           (b.distanceFromRim_m - a.distanceFromRim_m) * a.streamwiseVelocity_mps /
                               (a.streamwiseVelocity_mps - b.streamwiseVelocity_mps);
      out.activeLayer_m = out.surfaceDistance_m - out.passiveLayer_m;
      break;
    }
  }
  return out;
}

void VelocityProfileResult::toCsv(std::ostream& out) const {
  const auto precision = out.precision(std::numeric_limits<double>::max_digits10);
  out << "distance_from_rim_m,streamwise_velocity_mps,speed_mps\n";
  for (const VelocityProfilePoint& p : profile)
    out << p.distanceFromRim_m << ',' << p.streamwiseVelocity_mps << ',' << p.speed_mps << '\n';
  out.precision(precision);
}

void VelocityProfileResult::writeCsv(const std::filesystem::path& path) const {
  std::ofstream file(path);
  if (!file) throw std::runtime_error("cannot write " + path.string());
  toCsv(file);
  file.close();
  if (!file) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace discsim
