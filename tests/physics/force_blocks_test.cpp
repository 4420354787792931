// The spatial re-sort of the beads (physics/force_blocks.h, World::reorder) and the force blocks
// built on it: the order is a permutation that keeps space compact, the neighbour list keeps
// every pair and its contact history through a renumbering, and a run that re-sorts its beads
// follows the same trajectories, bead by bead, as one that never does.
#include "physics/force_blocks.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <random>
#include <set>

#include "physics/disc_setup.h"
#include "physics/neighbor_list.h"

namespace discsim {
namespace {

std::vector<Eigen::Vector3d> randomCloud(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> x(n);
  for (auto& p : x) p = Eigen::Vector3d(u(rng), 0.5 * u(rng), 0.25 * u(rng));  // a slab
  return x;
}

TEST(SpatialOrder, IsAPermutationWithLostBeadsLast) {
  const std::size_t n = 1000;
  const std::vector<Eigen::Vector3d> x = randomCloud(n, 3);
  std::vector<std::uint8_t> lost(n, 0);
  lost[10] = lost[500] = lost[999] = 1;
  const std::vector<int> order = spatialOrder(x, lost);
  ASSERT_EQ(order.size(), n);
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t k = 0; k < n; ++k) ASSERT_EQ(sorted[k], static_cast<int>(k));
  EXPECT_EQ(order[n - 3], 10);
  EXPECT_EQ(order[n - 2], 500);
  EXPECT_EQ(order[n - 1], 999);
  EXPECT_EQ(spatialOrder(x, lost), order);  // a function of the positions alone
}

TEST(SpatialOrder, HalvesAreSeparatedAlongTheLongestSide) {
  // The first cut is at the median of x (the slab's longest side): every bead of the first half
  // lies at or left of every bead of the second.
  const std::size_t n = 1001;
  const std::vector<Eigen::Vector3d> x = randomCloud(n, 4);
  const std::vector<int> order = spatialOrder(x, std::vector<std::uint8_t>(n, 0));
  double leftMax = -1.0, rightMin = 2.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double xk = x[static_cast<std::size_t>(order[k])].x();
    if (k < n / 2)
      leftMax = std::max(leftMax, xk);
    else
      rightMin = std::min(rightMin, xk);
  }
  EXPECT_LE(leftMax, rightMin);
}

/// Pairs closer than `cut` by brute force, as (i, j), i < j.
std::vector<std::pair<int, int>> closePairs(const std::vector<Eigen::Vector3d>& x, double cut) {
  std::vector<std::pair<int, int>> pairs;
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j)
      if ((x[i] - x[j]).norm() < cut) pairs.emplace_back(static_cast<int>(i), static_cast<int>(j));
  return pairs;
}

double crossFraction(const std::vector<Eigen::Vector3d>& x, double cut, int levels) {
  NeighborList list;
  list.rebuild(x.size(), closePairs(x, cut));
  ForceBlocks blocks;
  blocks.build(x.size(), list, levels);
  return static_cast<double>(blocks.crossCount()) / static_cast<double>(list.pairCount());
}

TEST(ForceBlocks, SpatialOrderKeepsFewPairsAcrossBlocks) {
  const std::size_t n = 2000;
  const double cut = 0.04;
  const std::vector<Eigen::Vector3d> x = randomCloud(n, 5);
  std::vector<Eigen::Vector3d> sorted(n);
  const std::vector<int> order = spatialOrder(x, std::vector<std::uint8_t>(n, 0));
  for (std::size_t k = 0; k < n; ++k) sorted[k] = x[static_cast<std::size_t>(order[k])];
  // In random order about half of all pairs cross two blocks (3/4 with four); sorted, only the
  // pairs near the cutting planes do.
  const double randomTwo = crossFraction(x, cut, 1), sortedTwo = crossFraction(sorted, cut, 1);
  const double sortedFour = crossFraction(sorted, cut, 2);
  EXPECT_GT(randomTwo, 0.4);
  EXPECT_LT(sortedTwo, 0.1);
  EXPECT_LT(sortedFour, 0.2);
  EXPECT_GT(sortedFour, sortedTwo);
}

// The blocks are cut for equal work counting the beads an upper block finishes after the others
// (those with a cross pair from below): the lower block takes more beads and pairs, by about
// kDeferredWeight for each such bead of the upper one.
TEST(ForceBlocks, LowerBlockTakesTheUpperBlocksDeferredBeadsWork) {
  const std::size_t n = 4000;
  std::vector<Eigen::Vector3d> x = randomCloud(n, 8), sorted(n);
  const std::vector<int> order = spatialOrder(x, std::vector<std::uint8_t>(n, 0));
  for (std::size_t k = 0; k < n; ++k) sorted[k] = x[static_cast<std::size_t>(order[k])];
  NeighborList list;
  list.rebuild(n, closePairs(sorted, 0.035));
  ForceBlocks blocks;
  blocks.build(n, list, 1);
  ASSERT_EQ(blocks.count(), 2);
  double work[2] = {0.0, 0.0};  // 2 a bead and 1 a candidate pair of its row, per block
  double deferred = 0.0;        // beads of block 1 with a cross pair
  for (std::size_t i = 0; i < n; ++i) {
    const int b = static_cast<int>(i) < blocks.blockStart[1] ? 0 : 1;
    work[b] += 2.0 + (list.rowStart[i + 1] - list.rowStart[i]);
    if (b == 1 && blocks.crossStart[i] != blocks.crossStart[i + 1]) deferred += 1.0;
  }
  ASSERT_GT(deferred, 50.0);
  const double extra = static_cast<double>(ForceBlocks::kDeferredWeight) * deferred;
  // Without the deferred beads' cost the two blocks' work would differ by one bead's at most.
  EXPECT_NEAR(work[0] - work[1], extra, 0.2 * extra);
  EXPECT_GT(work[0] - work[1], 0.5 * extra);
}

TEST(ForceBlocks, CrossPairsAreIndexedByPartnerInRowOrder) {
  const std::size_t n = 300;
  const std::vector<Eigen::Vector3d> x = randomCloud(n, 6);
  NeighborList list;
  list.rebuild(n, closePairs(x, 0.08));
  ForceBlocks blocks;
  blocks.build(n, list, 2);
  ASSERT_EQ(blocks.count(), 4);
  EXPECT_EQ(blocks.blockStart.front(), 0);
  EXPECT_EQ(blocks.blockStart.back(), static_cast<int>(n));
  auto blockOf = [&](int i) {
    int b = 0;
    while (blocks.blockStart[b + 1] <= i) ++b;
    return b;
  };
  std::size_t cross = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (int k = list.rowStart[i]; k < list.rowStart[i + 1]; ++k) {
      const int j = list.partner[k];
      const bool isCross = blockOf(static_cast<int>(i)) != blockOf(j);
      cross += isCross ? 1 : 0;
      const int slot = blocks.slotOf(k, j);
      ASSERT_EQ(slot >= 0, isCross);
      if (isCross) {
        ASSERT_EQ(blocks.crossPair[slot], k);
      }
    }
  EXPECT_EQ(cross, blocks.crossCount());
  EXPECT_GT(cross, 0u);
  // Each partner's slots run by increasing row bead i.
  for (std::size_t j = 0; j < n; ++j)
    for (int c = blocks.crossStart[j]; c + 1 < blocks.crossStart[j + 1]; ++c)
      EXPECT_LT(blocks.crossPair[c], blocks.crossPair[c + 1]);
  // crossBeadsIn gives, for any range of beads, exactly the partners in it with a cross pair,
  // by increasing index (the force loop adds cross shares and defers beads through it alone).
  std::set<int> withCross;
  for (std::size_t i = 0; i < n; ++i)
    for (int k = list.rowStart[i]; k < list.rowStart[i + 1]; ++k)
      if (blocks.slotOf(k, list.partner[k]) >= 0) withCross.insert(list.partner[k]);
  ASSERT_FALSE(withCross.empty());
  const auto [all, allEnd] = blocks.crossBeadsIn(0, n);
  EXPECT_EQ(std::vector<int>(all, allEnd), std::vector<int>(withCross.begin(), withCross.end()));
  for (std::size_t begin = 0; begin <= n; begin += 37)
    for (std::size_t end = begin; end <= n; end += 53) {
      const auto [first, last] = blocks.crossBeadsIn(begin, end);
      const std::vector<int> got(first, last);
      std::vector<int> want;
      for (int j : withCross)
        if (j >= static_cast<int>(begin) && j < static_cast<int>(end)) want.push_back(j);
      ASSERT_EQ(got, want) << "beads [" << begin << ", " << end << ")";
    }
}

// A list that keeps its scratch arrays for reuse (keepScratch) builds the same lists as one that
// frees them: reused storage holds the last rebuild's carried pairs and the old list's springs
// and flags, which must not leak into the pairs new to a rebuild.
TEST(NeighborList, KeptScratchGivesTheListsOfFreedScratch) {
  const std::size_t n = 300;
  NeighborList kept, freed;
  kept.keepScratch = true;
  for (NeighborList* list : {&kept, &freed}) list->history.withRollingTorque = true;
  auto expectSame = [&](const char* what) {
    ASSERT_EQ(kept.rowStart, freed.rowStart) << what;
    ASSERT_EQ(kept.partner, freed.partner) << what;
    ASSERT_EQ(kept.touching, freed.touching) << what;
    for (std::size_t k = 0; k < freed.pairCount(); ++k) {
      ASSERT_EQ(kept.history.shear[k], freed.history.shear[k]) << what << " pair " << k;
      ASSERT_EQ(kept.history.rollingTorque[k], freed.history.rollingTorque[k]) << what;
    }
  };
  std::size_t fresh = 0;  // pairs new to a rebuild, whose history must start at zero
  for (unsigned round = 0; round < 6; ++round) {
    // Every pair gets a nonzero spring and flag, so a stale one would show in a reused slot.
    for (NeighborList* list : {&kept, &freed})
      for (std::size_t k = 0; k < list->pairCount(); ++k) {
        list->history.shear[k] = Eigen::Vector3d(round + 1.0, k, 1.0);
        list->history.rollingTorque[k] = Eigen::Vector3d(0.5, round, k);
        list->touching[k] = 1;
      }
    // Another cloud each round (and other cut-offs), so pairs come and go.
    const std::vector<std::pair<int, int>> pairs =
        closePairs(randomCloud(n, 11 + round % 3), 0.08 + 0.01 * round);
    std::set<std::pair<int, int>> before;
    for (std::size_t i = 0; i + 1 < kept.rowStart.size(); ++i)
      for (int k = kept.rowStart[i]; k < kept.rowStart[i + 1]; ++k)
        before.emplace(static_cast<int>(i), kept.partner[k]);
    kept.rebuild(n, pairs);
    freed.rebuild(n, pairs);
    expectSame("rebuild");
    for (std::size_t i = 0; i < n; ++i)
      for (int k = kept.rowStart[i]; k < kept.rowStart[i + 1]; ++k)
        if (!before.count({static_cast<int>(i), kept.partner[k]})) {
          ++fresh;
          ASSERT_EQ(kept.history.shear[k], Eigen::Vector3d::Zero());
          ASSERT_EQ(kept.touching[k], 0);
        }
    if (round % 2 == 1) {
      std::vector<int> newOfOld(n);
      for (std::size_t i = 0; i < n; ++i) newOfOld[i] = static_cast<int>((i * 7 + round) % n);
      kept.permute(newOfOld);
      freed.permute(newOfOld);
      expectSame("permute");
    }
  }
  EXPECT_GT(fresh, 100u);
  EXPECT_GT(kept.scratchBytes(), 0u);  // the carried pairs, held for the next rebuild
  EXPECT_EQ(freed.scratchBytes(), 0u);
}

// A rebuild writes the new list over the old one's storage: with no more pairs than the old
// list's capacity, the arrays stay where they were (no second list is mapped), and only the live
// pairs (in contact or with a spring) are carried; the rest start fresh.
TEST(NeighborList, RebuildReusesTheListsOwnStorage) {
  const std::size_t n = 300;
  const std::vector<Eigen::Vector3d> x = randomCloud(n, 5);
  NeighborList list;
  list.rebuild(n, closePairs(x, 0.12));
  ASSERT_GT(list.pairCount(), 200u);
  // Every third pair in contact with a spring; the others have neither.
  for (std::size_t k = 0; k < list.pairCount(); ++k) {
    const bool live = k % 3 == 0;
    list.history.shear[k] = live ? Eigen::Vector3d(1.0, k, 2.0) : Eigen::Vector3d::Zero();
    list.touching[k] = live ? 1 : 0;
  }
  std::map<std::pair<int, int>, double> spring;  // the live pairs' springs, by (i, j)
  for (std::size_t i = 0; i < n; ++i)
    for (int k = list.rowStart[i]; k < list.rowStart[i + 1]; ++k)
      if (list.touching[k])
        spring[{static_cast<int>(i), list.partner[k]}] = list.history.shear[k].y();
  const int* partners = list.partner.data();
  const Eigen::Vector3d* springs = list.history.shear.data();
  const std::uint8_t* flags = list.touching.data();
  list.rebuild(n, closePairs(x, 0.10));  // fewer pairs: all fit in the old storage
  EXPECT_EQ(list.partner.data(), partners);
  EXPECT_EQ(list.history.shear.data(), springs);
  EXPECT_EQ(list.touching.data(), flags);
  EXPECT_EQ(list.scratchBytes(), 0u);  // the carried pairs are freed after the rebuild
  std::size_t carried = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (int k = list.rowStart[i]; k < list.rowStart[i + 1]; ++k) {
      const auto it = spring.find({static_cast<int>(i), list.partner[k]});
      if (it == spring.end()) {
        ASSERT_EQ(list.history.shear[k], Eigen::Vector3d::Zero());
        ASSERT_EQ(list.touching[k], 0);
        continue;
      }
      ++carried;
      ASSERT_EQ(list.history.shear[k], Eigen::Vector3d(1.0, it->second, 2.0));
      ASSERT_EQ(list.touching[k], 1);
    }
  EXPECT_GT(carried, 40u);
  EXPECT_LT(carried, spring.size());  // some live pairs fell outside the shorter cut-off
}

// Renumbering negates the spring of a pair whose order flips; a zero spring stays +0 (not -0),
// bit for bit a fresh one, so that a rebuild may start such a pair afresh and give the same bits.
TEST(NeighborListPermute, AZeroSpringStaysPositiveZero) {
  NeighborList list;
  list.history.withRollingTorque = true;
  list.rebuild(3, {{0, 1}, {1, 2}});
  list.permute({2, 1, 0});  // both pairs flip
  for (std::size_t k = 0; k < list.pairCount(); ++k)
    for (int c = 0; c < 3; ++c) {
      EXPECT_FALSE(std::signbit(list.history.shear[k][c])) << k;
      EXPECT_FALSE(std::signbit(list.history.rollingTorque[k][c])) << k;
    }
}

TEST(NeighborListPermute, KeepsEveryPairAndFlipsTheHistoryOfReversedPairs) {
  const std::size_t n = 200;
  const std::vector<Eigen::Vector3d> x = randomCloud(n, 7);
  NeighborList list;
  list.history.withRollingTorque = true;
  list.rebuild(n, closePairs(x, 0.1));
  ASSERT_GT(list.pairCount(), 100u);
  std::map<std::pair<int, int>, Eigen::Vector3d> shear;
  for (std::size_t i = 0; i < n; ++i)
    for (int k = list.rowStart[i]; k < list.rowStart[i + 1]; ++k) {
      list.history.shear[k] = Eigen::Vector3d(static_cast<double>(i), list.partner[k], k);
      list.history.rollingTorque[k] = 2.0 * list.history.shear[k];
      list.touching[k] = static_cast<std::uint8_t>(k % 2);
      shear[{static_cast<int>(i), list.partner[k]}] = list.history.shear[k];
    }
  std::vector<int> newOfOld(n);
  for (std::size_t i = 0; i < n; ++i)
    newOfOld[i] = static_cast<int>((i * 37 + 11) % n);  // 37 coprime to 200
  const NeighborList before = list;
  list.permute(newOfOld);
  ASSERT_EQ(list.pairCount(), before.pairCount());
  EXPECT_EQ(list.scratchBytes(), 0u);  // the old arrays are freed, not kept
  std::vector<int> oldOfNew(n);
  for (std::size_t i = 0; i < n; ++i)
    oldOfNew[static_cast<std::size_t>(newOfOld[i])] = static_cast<int>(i);
  std::size_t flipped = 0;
  for (std::size_t a = 0; a < n; ++a)
    for (int k = list.rowStart[a]; k < list.rowStart[a + 1]; ++k) {
      const int b = list.partner[k];
      ASSERT_GT(b, static_cast<int>(a));
      if (k > list.rowStart[a]) {
        ASSERT_GT(b, list.partner[k - 1]);
      }
      const int i = oldOfNew[a], j = oldOfNew[static_cast<std::size_t>(b)];
      const bool reversed = i > j;
      const auto it = shear.find(reversed ? std::make_pair(j, i) : std::make_pair(i, j));
      ASSERT_NE(it, shear.end());
      const Eigen::Vector3d want = reversed ? Eigen::Vector3d(-it->second) : it->second;
      EXPECT_EQ(list.history.shear[k], want);
      EXPECT_EQ(list.history.rollingTorque[k], 2.0 * want);
      flipped += reversed ? 1 : 0;
    }
  EXPECT_GT(flipped, 0u);
}

// Renumbering moves the pairs within the list's own arrays (no second list is mapped: about
// 190 bytes a bead at a list's size), each pair's contact flag with it.
TEST(NeighborListPermute, MovesThePairsWithinTheListsOwnStorage) {
  const std::size_t n = 300;
  const std::vector<Eigen::Vector3d> x = randomCloud(n, 9);
  NeighborList list;
  list.rebuild(n, closePairs(x, 0.12));
  ASSERT_GT(list.pairCount(), 200u);
  std::map<std::pair<int, int>, std::uint8_t> flag;  // by (i, j)
  for (std::size_t i = 0; i < n; ++i)
    for (int k = list.rowStart[i]; k < list.rowStart[i + 1]; ++k) {
      list.touching[k] = static_cast<std::uint8_t>(k % 3 == 0);
      flag[{static_cast<int>(i), list.partner[k]}] = list.touching[k];
    }
  const int* partners = list.partner.data();
  const Eigen::Vector3d* springs = list.history.shear.data();
  const std::uint8_t* flags = list.touching.data();
  std::vector<int> newOfOld(n);
  for (std::size_t i = 0; i < n; ++i) newOfOld[i] = static_cast<int>(n - 1 - (i * 7) % n);
  list.permute(newOfOld);
  EXPECT_EQ(list.partner.data(), partners);
  EXPECT_EQ(list.history.shear.data(), springs);
  EXPECT_EQ(list.touching.data(), flags);
  std::vector<int> oldOfNew(n);
  for (std::size_t i = 0; i < n; ++i)
    oldOfNew[static_cast<std::size_t>(newOfOld[i])] = static_cast<int>(i);
  std::size_t pairs = 0, touching = 0;
  for (std::size_t a = 0; a < n; ++a)
    for (int k = list.rowStart[a]; k < list.rowStart[a + 1]; ++k) {
      const int i = oldOfNew[a], j = oldOfNew[static_cast<std::size_t>(list.partner[k])];
      const auto it = flag.find({std::min(i, j), std::max(i, j)});
      ASSERT_NE(it, flag.end());
      EXPECT_EQ(list.touching[k], it->second);
      ++pairs;
      touching += list.touching[k];
    }
  EXPECT_EQ(pairs, flag.size());
  EXPECT_GT(touching, 0u);
  EXPECT_LT(touching, pairs);
}

TEST(WorldReorder, ResortedRunFollowsTheSameBeadsAsAnUnsortedOne) {
  // The same settling bed with and without re-sorting (every 2nd list build, epsd2 so that the
  // rolling spring history is carried too): only the order of the additions differs, so bead by
  // bead (by id) the two runs agree to rounding. A lost or sign-flipped contact history would
  // show at the scale of the shear springs' displacements (micrometres).
  auto run = [](int interval) {
    DiscCase c;
    c.fillFraction = 0.006;
    c.world.reorderInterval = interval;
    c.world.rollingModel = rolling::Model::Epsd2;
    auto world = makeDiscWorld(c);
    world->advance(0.1);  // the bed lands
    world->disc()->setAngularSpeed(3.0);
    world->advance(0.03);
    return world;
  };
  const auto plain = run(0), sorted = run(2);
  EXPECT_EQ(plain->diagnostics().reorders, 0);
  EXPECT_GT(sorted->diagnostics().reorders, 3);
  const ParticleStore &a = plain->particles(), &b = sorted->particles();
  ASSERT_EQ(a.size(), b.size());
  const std::vector<int> at = b.indexOfId();
  std::size_t moved = 0;
  double worst = 0.0, travel = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.id[i], static_cast<int>(i));
    const std::size_t k = static_cast<std::size_t>(at[i]);
    moved += k != i ? 1 : 0;
    worst = std::max(worst, (a.position[i] - b.position[k]).norm());
    travel = std::max(travel, a.velocity[i].norm());
  }
  EXPECT_GT(moved, a.size() / 2);
  EXPECT_GT(plain->diagnostics().contactsPP, static_cast<int>(a.size()));
  EXPECT_GT(travel, 0.05);  // the bed is moving (m/s)
  EXPECT_LT(worst, 1e-9) << "largest position difference (m)";
  std::cout << "largest position difference " << worst << " m over " << a.size() << " beads, "
            << sorted->diagnostics().reorders << " re-sorts\n";
}

}  // namespace
}  // namespace discsim
