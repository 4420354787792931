// SPDX-License-Identifier: MIT
// How far two beads that could meet may have closed in on each other since the Verlet list was
// built: the relative-displacement criterion of WorldSettings::VerletCriterion.
//
// The list holds every pair closer than r_i + r_j + s at the build (s: the skin). A pair left
// out can touch later only if |D_i - D_j| > s, with D the displacements since the build. The
// classic criterion bounds that by |D_i| + |D_j| <= 2 max |D| and rebuilds at max |D| > s / 2. In
// a flowing bed neighbours move together: what closes a gap is the difference of their motions,
// not the motion itself. Here the beads are binned at the build into cubic cells of side
// c = 2 r_max + 2 G (G: the largest displacement allowed before a rebuild). Two beads of cells
// that are not neighbours were more than c apart, so while max |D| < G they cannot touch
// (c - 2 G = 2 r_max). For the beads of two neighbouring cells (or one cell), |D_i - D_j| is at
// most the norm of the vector whose components are max(hi_a - lo_b, hi_b - lo_a), with [lo, hi]
// each cell's box of displacements. The list is valid while that bound is below s for every
// neighbouring pair of cells. The bound is exact arithmetic on the same displacements as the
// classic test; it never keeps a list that could miss a contact.
//
//
// The pair test (VerletCriterion::RelativePairs) goes on where that bound stops: the cell pairs
// whose bound reaches a share of the skin (the watch level) are looked at bead by bead. Their
// pairs that the list left out (r_i + r_j + s or more apart at the build) and that could still
// meet before the far limit (less than r_i + r_j + 2 G apart) are kept as watched pairs, and the
// list stays valid while none of them touches. Between evaluations, no bead has moved farther
// than the drift since: a watched pair with gap g cannot touch before the drift reaches g / 2, and
// a cell pair below the watch level cannot reach the skin before the drift reaches
// (s - bound) / (2 sqrt 3). The list is then rebuilt at the first step at which a pair it left out
// touches (or a bead reaches G), whatever the evaluations in between were.
//
// Grid methods for neighbour lists: Allen & Tildesley, Computer Simulation of Liquids (2nd ed.,
// 2017), sec. 5.3; the displacement bound on cell pairs is this project's.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace discsim {

class DisplacementCells {
 public:
  /// Bins the beads in play (lost[i] == 0) at their build positions into cells of side
  /// `cell` (unit: m) and lists each cell's neighbours (itself and the 13 cells of a half
  /// stencil, so that each pair of cells is listed once).
  void build(const std::vector<Eigen::Vector3d>& atBuild, const std::vector<std::uint8_t>& lost,
             double cell);
  /// The same, keeping the build's radii and each cell's beads for the pair test (unit: m).
  void build(const std::vector<Eigen::Vector3d>& atBuild, const std::vector<std::uint8_t>& lost,
             const std::vector<double>& radius, double cell);

  /// How far every bead may drift before the pair test must look again (unit: m).
  struct Slack {
    double boxes = 0.0;  ///< before the cells' boxes must be evaluated again
    double pairs = 0.0;  ///< before the watched pairs must be measured again
    /// A pair the list left out may touch now (the list must be built again).
    bool expired = false;
  };
  /// The pair test's full evaluation: the boxes of the displacements position - atBuild, and the
  /// watched pairs of the cell pairs whose bound reaches `watch` (unit: m), for a list built with
  /// skin `skin` whose beads all stay within `far` of their build positions (unit: m).
  Slack evaluatePairs(const std::vector<Eigen::Vector3d>& position,
                      const std::vector<Eigen::Vector3d>& atBuild,
                      const std::vector<std::uint8_t>& lost, double skin, double watch, double far);
  /// The watched pairs measured again at `position`: Slack::pairs and Slack::expired.
  Slack measureWatched(const std::vector<Eigen::Vector3d>& position,
                       const std::vector<std::uint8_t>& lost) const;
  /// The radii are those of the build (bit for bit, beads binned at the build only).
  bool radiiAre(const std::vector<double>& radius) const;
  std::size_t watchedPairs() const { return watched_.size(); }
  /// Bead pairs looked at by the evaluations so far (for the benches).
  std::size_t pairsExamined() const { return examined_; }

  /// The largest bound on |D_i - D_j| over beads of neighbouring cells, squared (unit: m^2), for
  /// the displacements position - atBuild of the beads in play (those in play at the build).
  double closingBound2(const std::vector<Eigen::Vector3d>& position,
                       const std::vector<Eigen::Vector3d>& atBuild,
                       const std::vector<std::uint8_t>& lost);
  std::size_t cellCount() const { return neighborStart_.empty() ? 0 : neighborStart_.size() - 1; }
  bool empty() const { return cellOfBead_.empty(); }
  void clear();
  std::size_t bytes() const;

 private:
  static constexpr std::uint32_t kNoCell = ~std::uint32_t{0};
  /// box_ from the displacements position - atBuild of the beads in play.
  void fillBoxes(const std::vector<Eigen::Vector3d>& position,
                 const std::vector<Eigen::Vector3d>& atBuild,
                 const std::vector<std::uint8_t>& lost);
  std::vector<std::uint32_t> cellOfBead_;  ///< (N) kNoCell for beads out of play at the build
  std::vector<std::uint32_t> neighborStart_, neighbor_;  ///< CSR: cell a's neighbour cells
  std::vector<double> box_;  ///< (cells x 6) this check's lo xyz, hi xyz of D (unit: m)
  // The pair test's (empty for the bound alone).
  std::vector<std::uint32_t> beadStart_, beadOfCell_;  ///< CSR: cell a's beads
  std::vector<double> radius_;                         ///< (N) at the build (unit: m)
  struct Watched {
    std::uint32_t i, j;
    double reach;  ///< r_i + r_j at the build (unit: m)
  };
  std::vector<Watched> watched_;  ///< the pairs of every cell pair watched since the build
  std::vector<std::uint8_t> watchedEntry_;  ///< (neighbor_) 1 = that cell pair is watched
  std::size_t examined_ = 0;
};

}  // namespace discsim
