// SPDX-License-Identifier: MIT
#include "physics/force_blocks.h"

#include <algorithm>
#include <stdexcept>

namespace discsim {

namespace {

/// Bisects order[lo, hi) recursively down to groups of at most kLeaf beads.
void bisect(const std::vector<Eigen::Vector3d>& x, std::vector<int>& order, std::size_t lo,
            std::size_t hi) {
  constexpr std::size_t kLeaf = 8;
  if (hi - lo <= kLeaf) return;
  Eigen::Vector3d lower = x[static_cast<std::size_t>(order[lo])], upper = lower;
  for (std::size_t c = lo + 1; c < hi; ++c) {
    lower = lower.cwiseMin(x[static_cast<std::size_t>(order[c])]);
    upper = upper.cwiseMax(x[static_cast<std::size_t>(order[c])]);
  }
  int axis = 0;
  (upper - lower).maxCoeff(&axis);
  const std::size_t mid = lo + (hi - lo) / 2;
  std::nth_element(order.begin() + static_cast<long>(lo), order.begin() + static_cast<long>(mid),
                   order.begin() + static_cast<long>(hi), [&](int a, int b) {
                     const double xa = x[static_cast<std::size_t>(a)][axis];
                     const double xb = x[static_cast<std::size_t>(b)][axis];
                     return xa < xb || (xa == xb && a < b);
                   });
  bisect(x, order, lo, mid);
  bisect(x, order, mid, hi);
}

/// The rows of `list` among n beads.
std::size_t rowsOf(std::size_t n, const NeighborList& list) {
  return list.rowStart.empty() ? 0 : std::min(n, list.rowStart.size() - 1);
}

/// Calls visit(k, j) for each cross pair k = (i, j) of `list` under the blocks `blockStart` (j
/// past the end of i's block), by increasing i, then k.
template <class Visit>
void forEachCrossPair(const std::vector<int>& blockStart, std::size_t rows,
                      const NeighborList& list, Visit&& visit) {
  // The block of bead i: blocks are contiguous ranges, found by a short walk.
  for (std::size_t i = 0, bi = 0; i < rows; ++i) {
    while (static_cast<std::size_t>(blockStart[bi + 1]) <= i) ++bi;
    const std::size_t end = static_cast<std::size_t>(blockStart[bi + 1]);
    for (int k = list.rowStart[i]; k < list.rowStart[i + 1]; ++k) {
      const std::size_t j = static_cast<std::size_t>(list.partner[static_cast<std::size_t>(k)]);
      if (j >= end) visit(k, j);
    }
  }
}

}  // namespace

std::vector<int> spatialOrder(const std::vector<Eigen::Vector3d>& position,
                              const std::vector<std::uint8_t>& lost) {
  const std::size_t n = position.size();
  std::vector<int> order;
  order.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    if (!lost[i]) order.push_back(static_cast<int>(i));
  bisect(position, order, 0, order.size());
  for (std::size_t i = 0; i < n; ++i)
    if (lost[i]) order.push_back(static_cast<int>(i));
  return order;
}

void ForceBlocks::build(std::size_t n, const NeighborList& list, int levels) {
  if (levels < 0 || levels > 7) throw std::invalid_argument("force block levels must be in [0, 7]");
  const std::size_t blocks = std::size_t{1} << levels;
  const std::size_t rows = rowsOf(n, list);
  // Equal work rather than equal beads: a bead costs about as much as two candidate pairs (its
  // integration, pan contacts and slots against the pair tests of its row), and since i < j in
  // every pair, the rows of a lower block hold all its pairs with the blocks above.
  auto weight = [&](std::size_t i) -> std::uint64_t {
    return 2 + (i < rows ? static_cast<std::uint64_t>(list.rowStart[i + 1] - list.rowStart[i]) : 0);
  };
  std::uint64_t total = 0;
  for (std::size_t i = 0; i < n; ++i) total += weight(i);
  // Cuts the beads into blocks whose weights plus extra[b] are about equal (extra: none, or the
  // deferred beads' cost below).
  auto cut = [&](const std::vector<std::uint64_t>& extra) {
    std::uint64_t all = total;
    for (std::uint64_t e : extra) all += e;
    blockStart.assign(blocks + 1, static_cast<int>(n));
    blockStart[0] = 0;
    // Block b starts where the weight before it reaches b / K of everything less the extras of
    // the blocks before it.
    std::uint64_t sum = 0, extraBefore = extra[0];
    std::size_t b = 1;
    for (std::size_t i = 0; i < n && b < blocks; ++i) {
      while (b < blocks && (sum + extraBefore) * blocks >= all * b) {
        blockStart[b] = static_cast<int>(i);
        extraBefore += extra[b++];
      }
      sum += weight(i);
    }
  };
  cut(std::vector<std::uint64_t>(blocks, 0));
  if (blocks == 1) {
    indexCrossPairs(n, list);
    return;
  }
  // A bead with a cross pair from a block below is finished (its second half-step) after all
  // blocks when they run side by side, and its block's rows work on the lines at the boundary
  // that the thread below reads too. On two threads with the vCPUs far apart, at FD 5 % the upper
  // of two blocks took 203 us a step against the lower's 175 us with 182 such beads (about 150 ns
  // each, some 16 candidate pairs' worth), and at FD 2 % 79 against 73 us with 82 (about 9
  // pairs' worth): bench/results/performance-block-balance-2026-12-22.md. So the blocks are cut
  // again, once, with kDeferredWeight for each deferred bead of the first cut (a function of the
  // list alone, as before: the same blocks for any thread count). The extra is capped at a quarter
  // of a block's share: in a bead order that is not spatial, nearly every bead of an upper block
  // has a cross pair, and the uncapped extra would empty it.
  std::vector<std::uint8_t> deferred(n, 0);  // has a cross pair from a block below
  forEachCrossPair(blockStart, rows, list, [&](int, std::size_t j) { deferred[j] = 1; });
  std::vector<std::uint64_t> extra(blocks, 0);
  const std::uint64_t cap = total / (4 * blocks);
  for (std::size_t b = 1; b < blocks; ++b) {
    for (int j = blockStart[b]; j < blockStart[b + 1]; ++j)
      extra[b] += deferred[static_cast<std::size_t>(j)] != 0 ? kDeferredWeight : 0;
    extra[b] = std::min(extra[b], cap);
  }
  cut(extra);
  indexCrossPairs(n, list);
}

void ForceBlocks::indexCrossPairs(std::size_t n, const NeighborList& list) {
  const std::size_t rows = rowsOf(n, list);
  // The cross pairs, bucketed by partner; rows are visited by increasing i, so each partner's
  // pairs come out by increasing i.
  crossStart.assign(n + 1, 0);
  forEachCrossPair(blockStart, rows, list, [&](int, std::size_t j) { ++crossStart[j + 1]; });
  for (std::size_t j = 0; j < n; ++j) crossStart[j + 1] += crossStart[j];
  crossPair.resize(static_cast<std::size_t>(crossStart[n]));
  std::vector<int> fill(crossStart.begin(), crossStart.end() - 1);
  forEachCrossPair(blockStart, rows, list, [&](int k, std::size_t j) {
    crossPair[static_cast<std::size_t>(fill[j]++)] = k;
  });
  crossBead.clear();
  for (std::size_t j = 0; j < n; ++j)
    if (crossStart[j] < crossStart[j + 1]) crossBead.push_back(static_cast<int>(j));
}

}  // namespace discsim
