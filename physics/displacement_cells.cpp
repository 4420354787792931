// SPDX-License-Identifier: MIT
#include "physics/displacement_cells.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "physics/release_memory.h"

namespace discsim {

namespace {
/// Beads farther than this from the lab origin on any axis are binned nowhere (the broadphase
/// leaves them out of play too, broadphase_bullet.cpp) (unit: m).
constexpr double kReach = 1e4;
constexpr int kKeyBits = 21;
constexpr std::int64_t kKeyOffset = std::int64_t{1} << (kKeyBits - 1);

/// The bound on |D_i - D_j| for beads of two cells, squared, from their boxes of displacement
/// (lo xyz, hi xyz each) (unit: m^2).
double boxGap2(const double* ba, const double* bb) {
  double s2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double g = std::max(ba[3 + k] - bb[k], bb[3 + k] - ba[k]);
    s2 += g * g;
  }
  return s2;
}

std::uint64_t packKey(std::int64_t x, std::int64_t y, std::int64_t z) {
  const auto part = [](std::int64_t v) { return static_cast<std::uint64_t>(v + kKeyOffset); };
  return (part(x) << (2 * kKeyBits)) | (part(y) << kKeyBits) | part(z);
}
}  // namespace

void DisplacementCells::clear() {
  releaseMemory(beadStart_);
  releaseMemory(beadOfCell_);
  releaseMemory(radius_);
  releaseMemory(watched_);
  releaseMemory(watchedEntry_);
  releaseMemory(cellOfBead_);
  releaseMemory(neighborStart_);
  releaseMemory(neighbor_);
  releaseMemory(box_);
}

std::size_t DisplacementCells::bytes() const {
  return cellOfBead_.capacity() * sizeof(std::uint32_t) +
         (neighborStart_.capacity() + neighbor_.capacity()) * sizeof(std::uint32_t) +
         box_.capacity() * sizeof(double) +
         (beadStart_.capacity() + beadOfCell_.capacity()) * sizeof(std::uint32_t) +
         radius_.capacity() * sizeof(double) + watched_.capacity() * sizeof(Watched) +
         watchedEntry_.capacity();
}

void DisplacementCells::build(const std::vector<Eigen::Vector3d>& atBuild,
                              const std::vector<std::uint8_t>& lost, double cell) {
  const std::size_t n = atBuild.size();
  cellOfBead_.assign(n, kNoCell);
  std::unordered_map<std::uint64_t, std::uint32_t> idOf;
  std::vector<Eigen::Matrix<std::int64_t, 3, 1>> keyOfCell;
  // Cells far beyond kReach / cell would overflow the key: the grid then covers what it can.
  const double limit = std::min(kReach / cell, static_cast<double>(kKeyOffset - 2));
  for (std::size_t i = 0; i < n; ++i) {
    if (lost[i]) continue;
    const Eigen::Vector3d k = (atBuild[i] / cell).array().floor();
    // Each component on its own: Eigen's maxCoeff may pass over a NaN.
    if (!(std::abs(k.x()) < limit && std::abs(k.y()) < limit && std::abs(k.z()) < limit)) continue;
    const Eigen::Matrix<std::int64_t, 3, 1> key = k.cast<std::int64_t>();
    const auto [it, fresh] = idOf.try_emplace(packKey(key.x(), key.y(), key.z()),
                                              static_cast<std::uint32_t>(keyOfCell.size()));
    if (fresh) keyOfCell.push_back(key);
    cellOfBead_[i] = it->second;
  }
  // Each cell with itself and the 13 neighbours of positive offset (the first nonzero component
  // of (dx, dy, dz) positive): every pair of touching cells once. Gathered in a scratch array,
  // then copied into one of exactly that size.
  const std::size_t cells = keyOfCell.size();
  neighborStart_.assign(cells + 1, 0);
  std::vector<std::uint32_t> found;
  found.reserve(cells * 8);
  for (std::size_t a = 0; a < cells; ++a) {
    neighborStart_[a] = static_cast<std::uint32_t>(found.size());
    found.push_back(static_cast<std::uint32_t>(a));
    const auto& k = keyOfCell[a];
    for (int dx = 0; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          if (dx == 0 && (dy < 0 || (dy == 0 && dz <= 0))) continue;
          const auto it = idOf.find(packKey(k.x() + dx, k.y() + dy, k.z() + dz));
          if (it != idOf.end()) found.push_back(it->second);
        }
  }
  neighborStart_[cells] = static_cast<std::uint32_t>(found.size());
  neighbor_.assign(found.begin(), found.end());
  neighbor_.shrink_to_fit();
  box_.resize(cells * 6);
  box_.shrink_to_fit();
}

void DisplacementCells::build(const std::vector<Eigen::Vector3d>& atBuild,
                              const std::vector<std::uint8_t>& lost,
                              const std::vector<double>& radius, double cell) {
  build(atBuild, lost, cell);
  const std::size_t n = cellOfBead_.size(), cells = cellCount();
  radius_.assign(radius.begin(), radius.begin() + static_cast<std::ptrdiff_t>(n));
  beadStart_.assign(cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i)
    if (cellOfBead_[i] != kNoCell) ++beadStart_[cellOfBead_[i] + 1];
  for (std::size_t a = 0; a < cells; ++a) beadStart_[a + 1] += beadStart_[a];
  beadOfCell_.resize(beadStart_[cells]);
  beadOfCell_.shrink_to_fit();
  std::vector<std::uint32_t> next(beadStart_.begin(), beadStart_.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    if (cellOfBead_[i] != kNoCell)
      beadOfCell_[next[cellOfBead_[i]]++] = static_cast<std::uint32_t>(i);
  watched_.clear();
  watchedEntry_.assign(neighbor_.size(), 0);
}

void DisplacementCells::fillBoxes(const std::vector<Eigen::Vector3d>& position,
                                  const std::vector<Eigen::Vector3d>& atBuild,
                                  const std::vector<std::uint8_t>& lost) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const std::size_t cells = cellCount();
  for (std::size_t a = 0; a < cells; ++a) {
    double* b = &box_[6 * a];
    b[0] = b[1] = b[2] = kInf;
    b[3] = b[4] = b[5] = -kInf;
  }
  const std::size_t n = std::min(cellOfBead_.size(), position.size());
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t c = cellOfBead_[i];
    if (c == kNoCell || lost[i]) continue;
    double* b = &box_[6 * static_cast<std::size_t>(c)];
    for (int k = 0; k < 3; ++k) {
      const double d = position[i][k] - atBuild[i][k];
      b[k] = std::min(b[k], d);
      b[3 + k] = std::max(b[3 + k], d);
    }
  }
}

double DisplacementCells::closingBound2(const std::vector<Eigen::Vector3d>& position,
                                        const std::vector<Eigen::Vector3d>& atBuild,
                                        const std::vector<std::uint8_t>& lost) {
  fillBoxes(position, atBuild, lost);
  const std::size_t cells = cellCount();
  double worst = 0.0;
  for (std::size_t a = 0; a < cells; ++a) {
    const double* ba = &box_[6 * a];
    if (!(ba[0] <= ba[3])) continue;  // no bead in play left in it
    for (std::uint32_t e = neighborStart_[a]; e < neighborStart_[a + 1]; ++e) {
      const double* bb = &box_[6 * static_cast<std::size_t>(neighbor_[e])];
      if (!(bb[0] <= bb[3])) continue;
      const double s2 = boxGap2(ba, bb);
      worst = std::max(worst, s2);
    }
  }
  return worst;
}

DisplacementCells::Slack DisplacementCells::evaluatePairs(
    const std::vector<Eigen::Vector3d>& position, const std::vector<Eigen::Vector3d>& atBuild,
    const std::vector<std::uint8_t>& lost, double skin, double watch, double far) {
  fillBoxes(position, atBuild, lost);
  const std::size_t cells = cellCount();
  const double watch2 = watch * watch;
  if (watchedEntry_.size() != neighbor_.size()) watchedEntry_.assign(neighbor_.size(), 0);
  double calm2 = 0.0;  // the largest bound below the watch level, squared
  for (std::size_t a = 0; a < cells; ++a) {
    const double* ba = &box_[6 * a];
    if (!(ba[0] <= ba[3])) continue;  // no bead in play left in it
    for (std::uint32_t e = neighborStart_[a]; e < neighborStart_[a + 1]; ++e) {
      if (watchedEntry_[e]) continue;  // its pairs are watched already
      const std::uint32_t bc = neighbor_[e];
      const double* bb = &box_[6 * static_cast<std::size_t>(bc)];
      if (!(bb[0] <= bb[3])) continue;
      const double s2 = boxGap2(ba, bb);
      if (s2 < watch2) {
        calm2 = std::max(calm2, s2);
        continue;
      }
      // Watched from now until the next build, bead by bead: the pairs the list left out that
      // could still meet. Both limits with a rounding allowance on the side of watching (the
      // list's own test, BulletBroadphase, may have rounded its distance the other way, in
      // another frame).
      watchedEntry_[e] = 1;
      for (std::uint32_t u = beadStart_[a]; u < beadStart_[a + 1]; ++u) {
        const std::uint32_t i = beadOfCell_[u];
        for (std::uint32_t v = bc == a ? u + 1 : beadStart_[bc]; v < beadStart_[bc + 1]; ++v) {
          const std::uint32_t j = beadOfCell_[v];
          ++examined_;
          const double reach = radius_[i] + radius_[j];
          const double listed = reach + skin, meet = reach + 2.0 * far;
          const double d2 = (atBuild[i] - atBuild[j]).squaredNorm();
          if (d2 < listed * listed * (1.0 - 1e-9) || !(d2 < meet * meet * (1.0 + 1e-9))) continue;
          watched_.push_back({i, j, reach});
        }
      }
    }
  }
  Slack slack = measureWatched(position, lost);
  // (A bound that is not a number goes to the watched side above: its pairs are measured.)
  const double calm = std::sqrt(calm2);
  slack.boxes = calm < skin ? (skin - calm) / (2.0 * std::sqrt(3.0)) * (1.0 - 1e-9) : 0.0;
  return slack;
}

bool DisplacementCells::radiiAre(const std::vector<double>& radius) const {
  if (radius.size() < radius_.size()) return false;
  for (std::size_t i = 0; i < radius_.size(); ++i)
    if (cellOfBead_[i] != kNoCell &&
        std::bit_cast<std::uint64_t>(radius[i]) != std::bit_cast<std::uint64_t>(radius_[i]))
      return false;
  return true;
}

DisplacementCells::Slack DisplacementCells::measureWatched(
    const std::vector<Eigen::Vector3d>& position, const std::vector<std::uint8_t>& lost) const {
  Slack slack;
  double gap = std::numeric_limits<double>::infinity();
  for (const Watched& w : watched_) {
    if (lost[w.i] || lost[w.j]) continue;
    const double g = (position[w.i] - position[w.j]).norm() - w.reach;
    // Touching at a gap of a picometre or less (or a distance that is not a number): the list
    // is built again.
    if (!(g > 1e-12)) {
      slack.expired = true;
      return slack;
    }
    gap = std::min(gap, g);
  }
  slack.pairs = 0.5 * gap * (1.0 - 1e-9);
  return slack;
}

}  // namespace discsim
