// SPDX-License-Identifier: MIT
#include "physics/filling.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

namespace discsim {

long beadsForFillDegree(double fillFraction, const DiscSpec& disc, double solidFraction,
                        double beadDiameter) {
  const double panVolume = std::numbers::pi * disc.radius * disc.radius * disc.depth;
  const double beadVolume = std::numbers::pi * beadDiameter * beadDiameter * beadDiameter / 6.0;
  return std::lround(fillFraction * panVolume * solidFraction / beadVolume);
}

std::vector<Eigen::Vector3d> fillPan(const DiscGeometry& disc, long count, double r, double gap,
                                     std::uint64_t seed) {
  const DiscSpec& s = disc.spec();
  const double spacing = 2.0 * r * (1.0 + gap);
  const double clearance = r * (1.0 + gap);  // keeps the jittered bead off the walls
  struct Site {
    Eigen::Vector3d world;
    double height;
  };
  std::vector<Site> sites;
  const int nr = static_cast<int>(std::floor((s.radius - clearance) / spacing));
  const int nz = static_cast<int>(std::floor((s.depth - 2.0 * clearance) / spacing)) + 1;
  for (int kz = 0; kz < nz; ++kz) {
    const double z = clearance + kz * spacing;
    for (int kx = -nr; kx <= nr; ++kx) {
      for (int ky = -nr; ky <= nr; ++ky) {
        const double x = kx * spacing, y = ky * spacing;
        if (std::hypot(x, y) > s.radius - clearance) continue;
        const Eigen::Vector3d w = disc.toWorld(Eigen::Vector3d(x, y, z));
        sites.push_back({w, w.z()});
      }
    }
  }
  if (static_cast<long>(sites.size()) < count)
    throw std::invalid_argument("the pan holds at most " + std::to_string(sites.size()) +
                                " beads at insertion spacing; asked for " + std::to_string(count));
  std::stable_sort(sites.begin(), sites.end(),
                   [](const Site& a, const Site& b) { return a.height < b.height; });
  // The lowest `count` sites, numbered along a Z-order (Morton) curve of their lattice cells, so
  // that beads close in space are close in memory: the pair loop then finds a bead's partners
  // in cache. Beads settle and roll with their neighbours, so the order stays largely local.
  sites.resize(static_cast<std::size_t>(count));
  auto morton = [&](const Eigen::Vector3d& w) {
    const Eigen::Vector3d l = disc.toPan(w);
    const auto cell = [&](double v, double lo) {
      return static_cast<std::uint64_t>(std::max(0.0, std::floor((v - lo) / spacing + 0.5)));
    };
    const std::uint64_t c[3] = {cell(l.x(), -s.radius), cell(l.y(), -s.radius), cell(l.z(), 0.0)};
    std::uint64_t code = 0;
    for (int bit = 0; bit < 21; ++bit)
      for (int a = 0; a < 3; ++a) code |= ((c[a] >> bit) & 1ULL) << (3 * bit + a);
    return code;
  };
  std::stable_sort(sites.begin(), sites.end(),
                   [&](const Site& a, const Site& b) { return morton(a.world) < morton(b.world); });
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.45 * gap * r, 0.45 * gap * r);
  std::vector<Eigen::Vector3d> out;
  out.reserve(count);
  for (long k = 0; k < count; ++k)
    out.push_back(sites[k].world + Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng)));
  return out;
}

}  // namespace discsim
