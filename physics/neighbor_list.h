// SPDX-License-Identifier: MIT
// Verlet list of candidate bead pairs in CSR form, with each pair's contact history.
//
// Rows are sorted by j, so a rebuild carries every pair's history to the new list by merging the
// old and the new row of each bead (as LAMMPS' fix neigh/history does). A pair in contact is
// always in both lists (its distance is below the cut-off), so no history is ever lost while the
// contact lasts; Bullet's manifolds are never used for it.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "contact_model/contact_law.h"

namespace discsim {

struct NeighborList {
  std::vector<int> rowStart;            ///< CSR offsets                 (N+1)
  std::vector<int> partner;             ///< j of each pair, j > i       (P)
  std::vector<ContactHistory> history;  ///< per pair                    (P)
  std::vector<std::uint8_t> touching;   ///< in contact at the last step (P)
  // Forces are summed block by block: block b holds the rows [b kBlock, (b+1) kBlock), a fixed
  // split whatever the number of threads. A pair whose partner j lies in a later block than i is
  // a cross pair: its contribution to j is kept in a slot and added after the blocks' own sums.
  // The slots of the cross pairs with partner j are crossStart[j] .. crossStart[j+1], by
  // increasing i.
  static constexpr int kBlock = 256;
  std::vector<int> crossSlot;   ///< slot of each pair, -1 inside one block (P)
  std::vector<int> crossStart;  ///< (N+1)
  std::vector<int> crossPair;   ///< pair of each slot                       (cross pairs)

  std::size_t pairCount() const { return partner.size(); }

  /// Replaces the list with `pairs` (i < j, any order, no duplicates needed), keeping the history
  /// of every pair present in both lists.
  void rebuild(std::size_t particleCount, const std::vector<std::pair<int, int>>& pairs);
  /// Recomputes crossSlot/crossStart/crossPair from rowStart/partner (rebuild does it; loading a
  /// saved list needs it).
  void buildCrossPairs(std::size_t particleCount);

 private:
  std::vector<int> scratchStart_, scratchPartner_;
  std::vector<ContactHistory> scratchHistory_;
  std::vector<std::uint8_t> scratchTouching_;
};

}  // namespace discsim
