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
  const int nr = static_cast<int>(std::floor((s.radius - clearance) / spacing));
  const int nz = static_cast<int>(std::floor((s.depth - 2.0 * clearance) / spacing)) + 1;
  // Calls visit(world position) for every lattice site inside the pan, always in the same order.
  auto forEachSite = [&](auto&& visit) {
    for (int kz = 0; kz < nz; ++kz) {
      const double z = clearance + kz * spacing;
      for (int kx = -nr; kx <= nr; ++kx) {
        for (int ky = -nr; ky <= nr; ++ky) {
          const double x = kx * spacing, y = ky * spacing;
          if (std::hypot(x, y) > s.radius - clearance) continue;
          visit(disc.toWorld(Eigen::Vector3d(x, y, z)));
        }
      }
    }
  };
  // The lowest `count` sites in world z, ties taken in the lattice's order. The pan holds about
  // 1 / FD times as many sites as beads (13 a bead at FD 5 %): only their heights are kept (8
  // bytes a site), and the count-th lowest is found in place, so that the filling's peak memory
  // stays below the world's own.
  std::vector<double> heights;
  long total = 0;
  forEachSite([&](const Eigen::Vector3d&) { ++total; });
  if (total < count)
    throw std::invalid_argument("the pan holds at most " + std::to_string(total) +
                                " beads at insertion spacing; asked for " + std::to_string(count));
  if (count <= 0) return {};
  heights.reserve(static_cast<std::size_t>(total));
  forEachSite([&](const Eigen::Vector3d& w) { heights.push_back(w.z()); });
  const auto nth = heights.begin() + (count - 1);
  std::nth_element(heights.begin(), nth, heights.end());
  const double top = *nth;  // the highest height taken
  const long below =
      std::count_if(heights.begin(), heights.end(), [top](double h) { return h < top; });
  std::vector<double>().swap(heights);
  // Numbered along a Z-order (Morton) curve of their lattice cells, so that beads close in space
  // are close in memory: the pair loop then finds a bead's partners in cache. Beads settle and
  // roll with their neighbours, so the order stays largely local. Sites whose rounded cells
  // meet (the layers sit half a cell off the cells' edges) keep the order of their heights,
  // then of the lattice, as the stable sorts of earlier fillings did.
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
  struct Site {
    std::uint64_t code;
    long index;  // in the lattice's order
    Eigen::Vector3d world;
  };
  std::vector<Site> sites;
  sites.reserve(static_cast<std::size_t>(count));
  long ties = count - below;  // sites at exactly the top height still to take
  long index = 0;
  forEachSite([&](const Eigen::Vector3d& w) {
    if (w.z() < top || (w.z() == top && ties-- > 0)) sites.push_back({morton(w), index, w});
    ++index;
  });
  std::sort(sites.begin(), sites.end(), [](const Site& a, const Site& b) {
    if (a.code != b.code) return a.code < b.code;
    if (a.world.z() != b.world.z()) return a.world.z() < b.world.z();
    return a.index < b.index;
  });
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.45 * gap * r, 0.45 * gap * r);
  std::vector<Eigen::Vector3d> out;
  out.reserve(static_cast<std::size_t>(count));
  for (const Site& site : sites) {
    // Drawn z, y, x: the order GCC evaluated the three arguments of one constructor call in,
    // which earlier fillings (and the trajectories measured from them) used.
    const double jz = jitter(rng);
    const double jy = jitter(rng);
    const double jx = jitter(rng);
    out.push_back(site.world + Eigen::Vector3d(jx, jy, jz));
  }
  return out;
}

}  // namespace discsim
