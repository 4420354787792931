// SPDX-License-Identifier: MIT
#include "physics/displacement_cells.h"

#include <algorithm>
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

std::uint64_t packKey(std::int64_t x, std::int64_t y, std::int64_t z) {
  const auto part = [](std::int64_t v) { return static_cast<std::uint64_t>(v + kKeyOffset); };
  return (part(x) << (2 * kKeyBits)) | (part(y) << kKeyBits) | part(z);
}
}  // namespace

void DisplacementCells::clear() {
  releaseMemory(cellOfBead_);
  releaseMemory(neighborStart_);
  releaseMemory(neighbor_);
  releaseMemory(box_);
}

std::size_t DisplacementCells::bytes() const {
  return cellOfBead_.capacity() * sizeof(std::uint32_t) +
         (neighborStart_.capacity() + neighbor_.capacity()) * sizeof(std::uint32_t) +
         box_.capacity() * sizeof(double);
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

double DisplacementCells::closingBound2(const std::vector<Eigen::Vector3d>& position,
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
  double worst = 0.0;
  for (std::size_t a = 0; a < cells; ++a) {
    const double* ba = &box_[6 * a];
    if (!(ba[0] <= ba[3])) continue;  // no bead in play left in it
    for (std::uint32_t e = neighborStart_[a]; e < neighborStart_[a + 1]; ++e) {
      const double* bb = &box_[6 * static_cast<std::size_t>(neighbor_[e])];
      if (!(bb[0] <= bb[3])) continue;
      double s2 = 0.0;
      for (int k = 0; k < 3; ++k) {
        const double g = std::max(ba[3 + k] - bb[k], bb[3 + k] - ba[k]);
        s2 += g * g;
      }
      worst = std::max(worst, s2);
    }
  }
  return worst;
}

}  // namespace discsim
