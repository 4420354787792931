// SPDX-License-Identifier: MIT
// A fixed split of the beads into blocks that fixes the order in which each bead sums its contact
// forces, whatever the number of threads.
//
// Blocks are 2^levels contiguous ranges of bead indices with about equal work (beads, candidate
// pairs, and the beads a block finishes after the others), cut anew at each list build from the
// list alone. World keeps the bead arrays in a spatial order (spatialOrder, re-applied every few
// list builds), so each block is a compact region of the bed and few pairs cross between blocks.
// A pair (i, j) of the Verlet list (i < j) is "cross" when i and j sit in different blocks.
//
// The force order this gives (World::computeForces): a block's thread visits its rows in order;
// each pair is evaluated by the thread of its row bead i, which adds it to i at once, and to j at
// once if j is in the same block. A cross pair's share for j goes to a slot; each bead adds its
// slots (by increasing i) after all blocks are done. So a bead sums: gravity, its walls (added by
// its block's thread before the block's pairs), its in-block pairs in list order, then its cross
// slots by increasing i. One thread visiting the blocks one after the other makes exactly the
// same additions as a team running them side by side: the trajectories are bit-identical for any
// thread count.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "physics/neighbor_list.h"

namespace discsim {

struct ForceBlocks {
  /// The work counted for a bead finished after the other blocks (one with a cross pair from a
  /// block below), in candidate pairs, on top of its own 2 (ForceBlocks::build).
  static constexpr std::uint64_t kDeferredWeight = 12;

  std::vector<int> blockStart;  ///< first bead of each block, then N                 (K+1)
  std::vector<int> crossStart;  ///< CSR offsets into crossPair, per partner j        (N+1)
  std::vector<int> crossPair;   ///< cross pairs k of each partner j, by increasing i (C)
  std::vector<int> crossBead;   ///< the partners j with a cross pair, increasing     (<= N)

  int count() const { return blockStart.empty() ? 0 : static_cast<int>(blockStart.size()) - 1; }
  std::size_t crossCount() const { return crossPair.size(); }
  /// The partners with a cross pair in [begin, end), as a range of crossBead: a pass over them
  /// reads no entry of the beads without one (most of the bed).
  std::pair<const int*, const int*> crossBeadsIn(std::size_t begin, std::size_t end) const {
    const int* first = std::lower_bound(crossBead.data(), crossBead.data() + crossBead.size(),
                                        static_cast<int>(begin));
    const int* last =
        std::lower_bound(first, crossBead.data() + crossBead.size(), static_cast<int>(end));
    return {first, last};
  }
  /// The slot (index into crossPair) of pair k with partner j, or -1 if it is not a cross pair.
  /// A search of j's few slots (they run by increasing k): no per-pair array (4 bytes a pair).
  int slotOf(int k, int j) const {
    for (int c = crossStart[static_cast<std::size_t>(j)];
         c < crossStart[static_cast<std::size_t>(j) + 1]; ++c) {
      const int pair = crossPair[static_cast<std::size_t>(c)];
      if (pair >= k) return pair == k ? c : -1;
    }
    return -1;
  }

  /// Splits n beads into 2^levels ranges (levels in [0, 7]) of about equal work for `list`
  /// (counting the beads each block must finish after the others) and indexes its cross pairs.
  void build(std::size_t n, const NeighborList& list, int levels);

 private:
  /// crossStart and crossPair for the current blockStart.
  void indexCrossPairs(std::size_t n, const NeighborList& list);
};

/// A spatial order of the beads, as oldOfNew (the bead to put at each index): the beads are
/// bisected recursively at the median along the longest side of their bounding box, down to
/// groups of 8, so every range of 2^-k of the order is a compact region (a k-d tree order). Lost
/// beads come last, by index. A function of the positions alone (ties broken by index).
std::vector<int> spatialOrder(const std::vector<Eigen::Vector3d>& position,
                              const std::vector<std::uint8_t>& lost);

}  // namespace discsim
