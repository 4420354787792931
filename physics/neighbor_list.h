// SPDX-License-Identifier: MIT
// Verlet list of candidate bead pairs in CSR form, with each pair's contact history.
//
// Rows are sorted by j, so a rebuild carries every pair's history to the new list by merging the
// old list's live pairs, in row order, into the new rows (as LAMMPS' fix neigh/history does). A
// pair in contact is always in both lists (its distance is below the cut-off), so no history is
// ever lost while the contact lasts; Bullet's manifolds are never used for it.
#pragma once

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "physics/contact_histories.h"
#include "physics/pair_span.h"

namespace discsim {

struct NeighborList {
  std::vector<int> rowStart;           ///< CSR offsets                 (N+1)
  std::vector<int> partner;            ///< j of each pair, j > i       (P)
  ContactHistories history;            ///< per pair                    (P)
  std::vector<std::uint8_t> touching;  ///< in contact at the last step (P)

  std::size_t pairCount() const { return partner.size(); }

  /// Replaces the list with `pairs` (i < j, any order, no duplicates needed), keeping the history
  /// of every pair present in both lists.
  void rebuild(std::size_t particleCount, const std::vector<std::pair<int, int>>& pairs);
  /// The same from several runs of pairs, read as one (a pair may sit in more than one).
  void rebuild(std::size_t particleCount, std::span<const PairSpan> parts);
  /// Renumbers the beads (bead i becomes newOfOld[i]) keeping every pair's history. A pair whose
  /// order flips (new i > new j) has its history negated: the shear spring and the epsd2 torque
  /// are kept for bead i against bead j. The pairs are moved within the list's own arrays (8
  /// bytes a pair on top while it runs, freed after it).
  void permute(const std::vector<int>& newOfOld);
  /// A rebuild writes the new list over the old one's storage (grown with a little headroom when
  /// the pairs outgrow it); only the old list's live pairs (in contact or with a history) are
  /// copied aside first. keepScratch keeps that copy's arrays for the next rebuild, which then
  /// reuses their storage; by default they are freed (no memory held between calls, but fresh
  /// pages to fault in at each rebuild). Either way gives the same list.
  bool keepScratch = false;
  /// Bytes the scratch arrays hold between calls (0 unless keepScratch).
  std::size_t scratchBytes() const;

 private:
  // rebuild's copy of the old list's live pairs (i, j), their flags and histories
  std::vector<std::pair<int, int>> carriedPair_;
  std::vector<std::uint8_t> carriedTouching_;
  ContactHistories carriedHistory_;
};

}  // namespace discsim
