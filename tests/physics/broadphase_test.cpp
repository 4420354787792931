// The candidate-pair pipeline (Bullet broadphase -> exact distance filter -> Verlet list) never
// misses a contact, checked against brute force O(N^2), and NeighborList::rebuild carries the
// contact history of surviving pairs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iterator>
#include <memory>
#include <numeric>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "physics/broadphase_bullet.h"
#include "physics/disc_setup.h"
#include "physics/neighbor_list.h"
#include "physics/thread_pool.h"
#include "physics/world.h"
#include "physics_test_util.h"

namespace discsim {
namespace {

using testutil::kBeadRadius;
using PairSet = std::set<std::pair<int, int>>;

/// A dense, partly overlapping packing: a face-centred cubic lattice (solid fraction 0.74,
/// 12 neighbours at distance d) of 2048 sites, every centre jittered by up to +-0.06 d per axis
/// and radii uniform in [0.9, 1.1] R. Neighbours range from ~20 % d overlap to gaps of ~20 % d;
/// the second shell (sqrt 2 d) stays beyond r_i + r_j + skin, so at most 6 pairs per bead can be
/// within the cut-off.
struct Packing {
  std::vector<Eigen::Vector3d> position;
  std::vector<double> radius;
};

Packing densePacking(std::uint64_t seed) {
  Packing p;
  std::mt19937_64 rng(seed);
  const double d = 2.0 * kBeadRadius, a = std::sqrt(2.0) * d;  // cubic cell of the fcc lattice
  std::uniform_real_distribution<double> jitter(-0.06 * d, 0.06 * d), size(0.9, 1.1);
  const Eigen::Vector3d basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  const int n = 8;  // 8^3 cells x 4 = 2048 beads
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        for (const auto& b : basis) {
          p.position.push_back(a * (Eigen::Vector3d(i, j, k) + b) +
                               Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng)));
          p.radius.push_back(size(rng) * kBeadRadius);
        }
  return p;
}

/// Brute force: all pairs (i < j) closer than r_i + r_j + extra.
PairSet bruteForcePairs(const std::vector<Eigen::Vector3d>& x, const std::vector<double>& r,
                        double extra) {
  PairSet out;
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j) {
      const double cut = r[i] + r[j] + extra;
      if ((x[i] - x[j]).squaredNorm() < cut * cut)
        out.emplace(static_cast<int>(i), static_cast<int>(j));
    }
  return out;
}

PairSet listPairs(const NeighborList& list) {
  PairSet out;
  for (std::size_t i = 0; i + 1 < list.rowStart.size(); ++i)
    for (int k = list.rowStart[i]; k < list.rowStart[i + 1]; ++k)
      out.emplace(static_cast<int>(i), list.partner[k]);
  return out;
}

/// How many pairs of `wanted` are missing from `have`.
std::size_t missing(const PairSet& wanted, const PairSet& have) {
  std::size_t m = 0;
  for (const auto& p : wanted) m += have.count(p) ? 0 : 1;
  return m;
}

/// Adds beads of another packing, every `step`-th of its 2000 sites, spread through the slab (x
/// stretched by 1.5).
void addSpreadBeads(Packing& p, std::vector<std::uint8_t>& lost, std::uint64_t seed,
                    std::size_t step) {
  const Packing more = densePacking(seed);
  for (std::size_t i = 0; i < 2000; i += step) {
    p.position.push_back(more.position[i] + Eigen::Vector3d(0.5 * more.position[i].x(), 0, 0));
    p.radius.push_back(more.radius[i]);
    lost.push_back(0);
  }
}

/// Brute force's pairs within 2 margin, without those of retired beads.
PairSet pairsInPlay(const Packing& p, const std::vector<std::uint8_t>& lost, double margin) {
  PairSet want = bruteForcePairs(p.position, p.radius, 2.0 * margin);
  for (auto it = want.begin(); it != want.end();)
    it = lost[static_cast<std::size_t>(it->first)] || lost[static_cast<std::size_t>(it->second)]
             ? want.erase(it)
             : std::next(it);
  return want;
}

/// A pan for the 144 x 72 x 72 mm slab of the tiling tests: it holds most of the beads, not all.
DiscSpec slabPan() {
  DiscSpec spec;
  spec.radius = 0.05;
  spec.depth = 0.05;
  spec.inclination = 0.6;
  spec.origin = Eigen::Vector3d(0.07, 0.036, -0.01);
  return spec;
}

/// Tiles side by side on the pool's threads (tile k on thread k mod T), as World runs them.
BulletBroadphase::ParallelFor onThreads(ThreadPool& pool) {
  return [&pool](int count, const std::function<void(int)>& body) {
    const int threads = pool.size();
    pool.run([&](int t) {
      for (int k = t; k < count; k += threads) body(k);
    });
  };
}

/// Renumbers the beads at random (bead i becomes newOfOld[i]), their flags with them, as the
/// World's spatial re-sort does; returns newOfOld for the broadphases' permute.
std::vector<int> renumberAtRandom(Packing& p, std::vector<std::uint8_t>& lost,
                                  std::mt19937_64& rng) {
  std::vector<int> newOfOld(p.position.size());
  std::iota(newOfOld.begin(), newOfOld.end(), 0);
  std::shuffle(newOfOld.begin(), newOfOld.end(), rng);
  Packing q = p;
  std::vector<std::uint8_t> l = lost;
  for (std::size_t i = 0; i < newOfOld.size(); ++i) {
    const std::size_t k = static_cast<std::size_t>(newOfOld[i]);
    q.position[k] = p.position[i];
    q.radius[k] = p.radius[i];
    l[k] = lost[i];
  }
  p = q;
  lost = l;
  return newOfOld;
}

/// The beads listed, as a set; each must be listed once.
std::set<int> distinctBeads(const std::vector<int>& beads) {
  std::vector<int> sorted = beads;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_TRUE(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end());
  return std::set<int>(sorted.begin(), sorted.end());
}

// Bullet alone: with AABBs of half-size r + margin every pair closer than r_i + r_j + 2 margin is
// reported (the AABBs of such spheres must overlap), pairs come as i < j without self pairs, and
// retired beads are paired with nothing.
TEST(Broadphase, BulletReportsEveryPairWithinTwiceTheMargin) {
  Packing p = densePacking(7);
  const double margin = 0.25e-3;
  std::vector<std::uint8_t> lost(p.position.size(), 0);
  BulletBroadphase bp;
  std::vector<std::pair<int, int>> pairs;
  std::vector<int> discBeads;
  bp.update(p.position, p.radius, lost, margin, pairs, discBeads);
  const PairSet wanted = bruteForcePairs(p.position, p.radius, 2.0 * margin);
  PairSet got;
  for (const auto& [i, j] : pairs) {
    ASSERT_LT(i, j);
    got.emplace(i, j);
  }
  std::printf(
      "bullet: %zu beads, %zu pairs reported (%.2f per bead), %zu within r_i+r_j+2m, "
      "%zu missing, %zu duplicates\n",
      p.position.size(), pairs.size(), double(pairs.size()) / p.position.size(), wanted.size(),
      missing(wanted, got), pairs.size() - got.size());
  EXPECT_EQ(missing(wanted, got), 0u);
  EXPECT_TRUE(discBeads.empty());

  // Move every bead by up to 2 mm per axis (well past Bullet's 0.5 mm fattening of its tree
  // leaves, so leaves are re-inserted), retire every tenth bead and update incrementally: still
  // complete, and nothing paired with a retired bead.
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> move(-2e-3, 2e-3);
  for (auto& x : p.position) x += Eigen::Vector3d(move(rng), move(rng), move(rng));
  for (std::size_t i = 0; i < lost.size(); i += 10) lost[i] = 1;  // retire every tenth bead
  bp.update(p.position, p.radius, lost, margin, pairs, discBeads);
  got.clear();
  for (const auto& [i, j] : pairs) {
    ASSERT_FALSE(lost[i] || lost[j]) << i << " " << j;
    got.emplace(i, j);
  }
  PairSet wantedActive;
  for (const auto& q : bruteForcePairs(p.position, p.radius, 2.0 * margin))
    if (!lost[q.first] && !lost[q.second]) wantedActive.insert(q);
  std::printf("bullet after moving and retiring 10 %%: %zu pairs, %zu wanted, %zu missing\n",
              pairs.size(), wantedActive.size(), missing(wantedActive, got));
  EXPECT_EQ(missing(wantedActive, got), 0u);
}

// With PairTest::Spheres the pairs read out of Bullet are exactly those closer than
// r_i + r_j + 2 margin: none missing and none farther, a subset of the boxes' pairs.
TEST(Broadphase, TheSphereTestReturnsExactlyThePairsWithinTwiceTheMargin) {
  Packing p = densePacking(7);
  const double margin = 1e-3;
  std::vector<std::uint8_t> lost(p.position.size(), 0);
  for (std::size_t i = 0; i < lost.size(); i += 7) lost[i] = 1;
  std::vector<std::pair<int, int>> boxes, spheres;
  std::vector<int> discBeads;
  BulletBroadphase a, b;
  a.update(p.position, p.radius, lost, margin, boxes, discBeads, PairTest::Boxes);
  b.update(p.position, p.radius, lost, margin, spheres, discBeads, PairTest::Spheres);
  PairSet wanted;
  for (const auto& q : bruteForcePairs(p.position, p.radius, 2.0 * margin))
    if (!lost[q.first] && !lost[q.second]) wanted.insert(q);
  const PairSet got(spheres.begin(), spheres.end());
  EXPECT_EQ(got.size(), spheres.size());  // no pair twice
  for (const auto& [i, j] : spheres) ASSERT_LT(i, j);
  EXPECT_EQ(got, wanted);
  EXPECT_EQ(missing(got, PairSet(boxes.begin(), boxes.end())), 0u);
  EXPECT_GT(boxes.size(), spheres.size());        // boxes overlap at their corners too
  EXPECT_EQ(b.stats().cachePairs, boxes.size());  // the stats count the boxes either way
}

// Many new beads go into the sweep and prune at once (edges sorted per axis, one sweep for the
// overlaps); a few at a time go one by one through Bullet's own insertion. Both must leave the
// same pairs in the cache. Two anchor beads far apart come first, so that both broadphases are
// made with the same bounds and quantize every box alike.
TEST(Broadphase, BulkInsertionFindsTheSamePairsAsOneByOne) {
  const Packing packing = densePacking(11);
  std::vector<Eigen::Vector3d> x{Eigen::Vector3d(-0.05, -0.05, -0.05),
                                 Eigen::Vector3d(0.12, 0.12, 0.12)};
  std::vector<double> r{kBeadRadius, kBeadRadius};
  for (std::size_t i = 0; i < 1000; ++i) {  // stays under the first capacity (1024 proxies)
    x.push_back(packing.position[i]);
    r.push_back(packing.radius[i]);
  }
  const double margin = 1e-3;
  std::vector<std::pair<int, int>> pairs;
  std::vector<int> discBeads;

  BulletBroadphase bulk;
  std::vector<std::uint8_t> lost(x.size(), 0);
  bulk.update(x, r, lost, margin, pairs, discBeads);
  const PairSet bulkPairs(pairs.begin(), pairs.end());
  EXPECT_EQ(bulkPairs.size(), pairs.size());  // no pair twice

  BulletBroadphase oneByOne;
  for (std::size_t n = 2;; n = std::min(n + 40, x.size())) {  // 40 new beads at a time
    const std::vector<Eigen::Vector3d> xs(x.begin(), x.begin() + static_cast<long>(n));
    const std::vector<double> rs(r.begin(), r.begin() + static_cast<long>(n));
    const std::vector<std::uint8_t> ls(n, 0);
    oneByOne.update(xs, rs, ls, margin, pairs, discBeads);
    if (n == x.size()) break;
  }
  const PairSet singlePairs(pairs.begin(), pairs.end());
  EXPECT_GT(bulkPairs.size(), 3000u);  // ~6 pairs per bead within the margins, and more boxes
  EXPECT_EQ(singlePairs, bulkPairs);
  EXPECT_EQ(missing(bruteForcePairs(x, r, 2.0 * margin), bulkPairs), 0u);

  // And moving on from a bulk insertion is the ordinary incremental sweep: still complete.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> move(-1e-3, 1e-3);
  for (std::size_t i = 2; i < x.size(); ++i)
    x[i] += Eigen::Vector3d(move(rng), move(rng), move(rng));
  bulk.update(x, r, lost, margin, pairs, discBeads);
  EXPECT_EQ(missing(bruteForcePairs(x, r, 2.0 * margin), PairSet(pairs.begin(), pairs.end())), 0u);
}

// Tiles (broadphase_bullet.h) change how the pairs are found, never which: each tile's sweep and
// prune holds its beads and the ghosts within reach, and a pair is reported by the tile of its
// lower bead alone. Over rounds of random moves (beads crossing tiles and ghost bands), retired
// beads, beads added, a renumbering and a drift of the whole cloud, 2, 4 (on two threads) and 6
// tiles report exactly the pairs and pan beads of one sweep and prune, each pair once.
TEST(Broadphase, TilesFindExactlyThePairsOfOneSweepAndPrune) {
  Packing p = densePacking(21);
  for (auto& x : p.position) x.x() *= 2.0;  // a slab 144 mm long, 72 mm wide and high
  const double margin = 1e-3;
  const DiscSpec spec = slabPan();
  ThreadPool pool(2);
  const BulletBroadphase::ParallelFor parallel = onThreads(pool);
  const std::vector<int> tileCounts{1, 2, 4, 6};
  std::vector<std::unique_ptr<BulletBroadphase>> bps;
  for (int tiles : tileCounts) {
    bps.push_back(std::make_unique<BulletBroadphase>());
    bps.back()->setDisc(spec);
    bps.back()->setTiles(tiles);
    if (tiles == 4) bps.back()->setParallelFor(2, parallel);
  }
  std::vector<std::uint8_t> lost(p.position.size(), 0);
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> move(-1.5e-3, 1.5e-3);
  std::vector<std::pair<int, int>> pairs;
  std::vector<int> discBeads;
  for (int round = 0; round < 12; ++round) {
    if (round == 3)
      for (std::size_t i = 0; i < lost.size(); i += 20) lost[i] = 1;
    if (round == 5) addSpreadBeads(p, lost, 22, 10);  // 200 beads added
    if (round == 7) {  // renumbered, as the World's spatial re-sort does
      const std::vector<int> newOfOld = renumberAtRandom(p, lost, rng);
      for (auto& bp : bps) bp->permute(newOfOld);
    }
    if (round == 9)  // the cloud drifts a quarter of its length: the tiles are cut again
      for (auto& x : p.position) x.x() += 0.036;
    for (auto& x : p.position) x += Eigen::Vector3d(move(rng), move(rng), move(rng));

    const PairSet want = pairsInPlay(p, lost, margin);
    std::set<int> wantDisc;
    for (std::size_t k = 0; k < bps.size(); ++k) {
      bps[k]->update(p.position, p.radius, lost, margin, pairs, discBeads, PairTest::Spheres);
      const PairSet got(pairs.begin(), pairs.end());
      EXPECT_EQ(got.size(), pairs.size()) << tileCounts[k] << " tiles, round " << round;
      EXPECT_EQ(got, want) << tileCounts[k] << " tiles, round " << round;
      const std::set<int> disc = distinctBeads(discBeads);
      if (k == 0) {
        wantDisc = disc;
        EXPECT_GT(disc.size(), 100u);
        EXPECT_LT(disc.size(), p.position.size() - 100);
      }
      EXPECT_EQ(disc, wantDisc) << tileCounts[k] << " tiles, round " << round;
      EXPECT_EQ(bps[k]->tileCount(), tileCounts[k]);
      // As World does after each build: the output and scratch freed, and the next update
      // finds the same pairs as without.
      EXPECT_GT(bps[k]->outputBytes(), 0u);
      if ((round + static_cast<int>(k)) % 2 == 1) {
        bps[k]->releaseOutput();
        EXPECT_EQ(bps[k]->outputBytes(), 0u);
      }
    }
    EXPECT_GT(want.size(), 2000u);
  }
}

// A proxy may stand for a run of consecutive beads (setGroupSize): the pairs are read out of each
// overlapping pair of groups and within each group, by the same sphere test. Over rounds of
// moves, beads retired and added, a renumbering (which leaves the runs scattered, so the groups
// are made again, cut short by the group span), a drift across the tiles and a bead thrown far
// from its group (which has the beads grouped again), every group size and tiling returns
// exactly brute force's pairs, pairs every bead the one-bead proxies pair with the pan (and only
// beads of groups that meet it), and the box test returns pairs whose boxes overlap, every sphere
// pair among them. Bullet sees fewer than half the proxy pairs with groups of 8 (2.5-4 times
// fewer when written; the lattice order makes runs of 8 lines of beads, not clumps).
TEST(Broadphase, GroupsOfBeadsFindExactlyThePairsOfAProxyPerBead) {
  Packing p = densePacking(41);
  for (auto& x : p.position) x.x() *= 2.0;  // a slab 144 mm long, 72 mm wide and high
  const double margin = 1e-3;
  const DiscSpec spec = slabPan();
  ThreadPool pool(2);
  const BulletBroadphase::ParallelFor parallel = onThreads(pool);
  struct Variant {
    int group, tiles;
  };
  const std::vector<Variant> variants{{1, 1}, {8, 1}, {8, 4}, {3, 2}, {64, 1}};
  std::vector<std::unique_ptr<BulletBroadphase>> bps;
  for (const Variant& v : variants) {
    bps.push_back(std::make_unique<BulletBroadphase>());
    bps.back()->setDisc(spec);
    bps.back()->setTiles(v.tiles);
    bps.back()->setGroupSize(v.group);
    EXPECT_EQ(bps.back()->groupSize(), v.group);
    if (v.tiles == 4) bps.back()->setParallelFor(2, parallel);
  }
  // The packing's own order is a lattice sweep, as compact in runs as the World's spatial order.
  std::vector<std::uint8_t> lost(p.position.size(), 0);
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> move(-1.5e-3, 1.5e-3);
  std::vector<std::pair<int, int>> pairs;
  std::vector<int> discBeads;
  for (int round = 0; round < 12; ++round) {
    if (round == 3)
      for (std::size_t i = 0; i < lost.size(); i += 20) lost[i] = 1;
    if (round == 5) addSpreadBeads(p, lost, 43, 10);  // 200 beads added
    if (round == 7) {                                 // renumbered at random
      const std::vector<int> newOfOld = renumberAtRandom(p, lost, rng);
      for (auto& bp : bps) bp->permute(newOfOld);
    }
    if (round == 9)  // the cloud drifts a quarter of its length: the tiles are cut again
      for (auto& x : p.position) x.x() += 0.036;
    if (round == 2) p.position[100].z() += 0.08;  // thrown 80 mm up from its group
    for (auto& x : p.position) x += Eigen::Vector3d(move(rng), move(rng), move(rng));

    const PairSet want = pairsInPlay(p, lost, margin);
    std::set<int> panOfOne;
    std::size_t proxyPairsOfOne = 0;
    for (std::size_t k = 0; k < bps.size(); ++k) {
      const Variant& v = variants[k];
      const long regroupsBefore = bps[k]->stats().regroups;
      bps[k]->update(p.position, p.radius, lost, margin, pairs, discBeads, PairTest::Spheres);
      const PairSet got(pairs.begin(), pairs.end());
      EXPECT_EQ(got.size(), pairs.size()) << v.group << " a proxy, round " << round;
      EXPECT_EQ(got, want) << v.group << " a proxy, round " << round;
      EXPECT_EQ(bps[k]->tileCount(), v.tiles);
      // Thrown 80 mm, the bead's group spans more than twice 4 boxes of 8.3 mm: regrouped.
      const long regroups = bps[k]->stats().regroups - regroupsBefore;
      EXPECT_EQ(regroups, round == 2 && v.group > 1 ? 1 : 0) << v.group << ", round " << round;
      const std::set<int> disc = distinctBeads(discBeads);
      for (int i : disc) EXPECT_FALSE(lost[static_cast<std::size_t>(i)]);
      if (k == 0) {
        panOfOne = disc;
        proxyPairsOfOne = bps[k]->stats().groupPairs;
        EXPECT_GT(disc.size(), 100u);
        EXPECT_LT(disc.size(), p.position.size() - 100);
      }
      for (int i : panOfOne) EXPECT_TRUE(disc.count(i)) << v.group << " a proxy, bead " << i;
      // Groups pair the pan with a few more beads (those sharing a group with a bead that meets
      // its box), not with the whole slab.
      EXPECT_LT(disc.size(), panOfOne.size() + p.position.size() / 5);
      if (v.group == 8 && round < 7) {
        EXPECT_LT(2 * bps[k]->stats().groupPairs, proxyPairsOfOne);
      }
    }
    // The box test: pairs whose boxes (centre +- (r + margin)) overlap, every sphere pair among
    // them (the group of 8, against the one-bead proxies' Bullet answer).
    bps[1]->update(p.position, p.radius, lost, margin, pairs, discBeads, PairTest::Boxes);
    const PairSet boxes(pairs.begin(), pairs.end());
    EXPECT_EQ(boxes.size(), pairs.size());
    EXPECT_EQ(missing(want, boxes), 0u) << "round " << round;
    EXPECT_GT(boxes.size(), want.size());
    for (const auto& [i, j] : boxes) {
      const std::size_t a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j);
      const double reach = p.radius[a] + p.radius[b] + 2.0 * margin;
      ASSERT_LE((p.position[a] - p.position[b]).cwiseAbs().maxCoeff(), reach * (1.0 + 1e-9));
    }
    bps[0]->update(p.position, p.radius, lost, margin, pairs, discBeads, PairTest::Boxes);
    EXPECT_EQ(missing(boxes, PairSet(pairs.begin(), pairs.end())), 0u) << "round " << round;
    EXPECT_GT(want.size(), 2000u);
  }
}

// Ghosts come and go at every build of a tiled bed (broadphase_bullet.h), and the sweep and
// prune takes them in and gives them back in batches (addBulk, removeBulk: one pass over each
// axis), the ghosts past the keep distance a few dozen at a time. Over rounds of moves of up to
// 4 mm a round (tens of ghosts crossing the bands each round), beads retired and beads added, 4
// tiles report exactly the box pairs of one sweep and prune, and the sphere pairs of brute force.
TEST(Broadphase, GhostsComingAndGoingInBatchesKeepThePairsExact) {
  Packing p = densePacking(31);
  for (auto& x : p.position) x.x() *= 2.0;  // a slab 144 mm long, 72 mm wide and high
  const double margin = 1e-3;
  BulletBroadphase one, four;
  one.setTiles(1);
  four.setTiles(4);
  std::vector<std::uint8_t> lost(p.position.size(), 0);
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> move(-4e-3, 4e-3);
  std::vector<std::pair<int, int>> pairs;
  std::vector<int> discBeads;
  long removedBefore = 0, addedBefore = 0, roundsWithAdditions = 0, batchedRemovals = 0;
  for (int round = 0; round < 10; ++round) {
    if (round == 4)
      for (std::size_t i = 3; i < lost.size(); i += 15) lost[i] = 1;
    if (round == 6) addSpreadBeads(p, lost, 32, 20);  // 100 beads added
    if (round > 0)
      for (auto& x : p.position) x += Eigen::Vector3d(move(rng), move(rng), move(rng));

    one.update(p.position, p.radius, lost, margin, pairs, discBeads, PairTest::Boxes);
    const PairSet boxesOne(pairs.begin(), pairs.end());
    four.update(p.position, p.radius, lost, margin, pairs, discBeads, PairTest::Boxes);
    const PairSet boxesFour(pairs.begin(), pairs.end());
    EXPECT_EQ(boxesFour.size(), pairs.size()) << "round " << round;  // no pair twice
    EXPECT_EQ(boxesFour, boxesOne) << "round " << round;

    const PairSet want = pairsInPlay(p, lost, margin);
    four.update(p.position, p.radius, lost, margin, pairs, discBeads, PairTest::Spheres);
    EXPECT_EQ(PairSet(pairs.begin(), pairs.end()), want) << "round " << round;
    EXPECT_GT(want.size(), 1000u);
    EXPECT_EQ(four.tileCount(), 4);

    const BroadphaseStats& s = four.stats();
    const long removed = s.proxiesRemoved - removedBefore, added = s.proxiesAdded - addedBefore;
    removedBefore = s.proxiesRemoved;
    addedBefore = s.proxiesAdded;
    if (round == 0) continue;
    roundsWithAdditions += added >= 30 ? 1 : 0;
    if (round == 4) continue;  // the retired beads leave at once
    // Ghosts past the keep distance leave a tile in batches of at least 32.
    EXPECT_TRUE(removed == 0 || removed >= 32) << removed << " removed in round " << round;
    batchedRemovals += removed >= 32 ? 1 : 0;
  }
  // The cases under test happened: tens of ghosts came in every round (33-134 when written,
  // against 2 884 proxies at the first update), and batches of them left in some.
  EXPECT_GE(roundsWithAdditions, 8);
  EXPECT_GE(batchedRemovals, 2);
}

// Bullet may look at the scene from any rigid frame: the boxes of two beads closer than
// r_i + r_j + skin overlap whatever the axes, and the exact filter keeps the same pairs. So a run
// whose pairs are found in the pan's turning frame follows the lab-frame run bit for bit, while
// Bullet's cache (box overlaps, frame-dependent) holds other pairs.
// Auto starts in the lab frame and, here, changes to the pan's once the bed rides with the pan:
// it follows the same trajectory too, across the change (the tiles made again).
TEST(Broadphase, PairsFoundInThePanFrameGiveTheLabFrameTrajectory) {
  struct Run {
    std::uint64_t hash;
    StepDiagnostics diag;
    BroadphaseFrameChoice frame;
  };
  auto run = [](BroadphaseFrame frame) {
    DiscCase c;
    c.fillFraction = 0.012;  // ~1 000 beads
    c.disc.inclination = 0.9;
    c.world.broadphaseFrame = frame;
    auto world = makeDiscWorld(c);
    world->advance(0.05);
    world->disc()->setAngularSpeed(4.0);
    world->advance(0.1);
    return Run{stateHash(world->particles()), world->diagnostics(), world->broadphaseFrame()};
  };
  const Run pan = run(BroadphaseFrame::Pan);
  const Run lab = run(BroadphaseFrame::Lab);
  const Run automatic = run(BroadphaseFrame::Auto);
  EXPECT_GT(lab.diag.contactsPP, 500);
  EXPECT_GT(lab.diag.listBuilds, 5);
  EXPECT_EQ(pan.hash, lab.hash);
  EXPECT_EQ(pan.diag.listBuilds, lab.diag.listBuilds);
  EXPECT_EQ(pan.diag.candidatePairsPerBead, lab.diag.candidatePairsPerBead);
  EXPECT_NE(pan.diag.cachePairsPerBead, lab.diag.cachePairsPerBead);
  EXPECT_TRUE(pan.frame.pan);
  EXPECT_FALSE(lab.frame.pan);
  EXPECT_EQ(pan.frame.switches + lab.frame.switches, 0);

  EXPECT_TRUE(automatic.frame.pan);
  EXPECT_EQ(automatic.frame.switches, 1);
  EXPECT_LT(automatic.frame.panMotion, kFrameSwitchRatio * automatic.frame.labMotion);
  EXPECT_EQ(automatic.hash, lab.hash);
  EXPECT_EQ(automatic.diag.listBuilds, lab.diag.listBuilds);
  EXPECT_EQ(automatic.diag.candidatePairsPerBead, lab.diag.candidatePairsPerBead);
}

// Groups of beads per proxy find the same pairs, so a disc run with groups of 8 follows the run
// with a proxy per bead bit for bit (the beads re-sorted in space as the disc cases do, the
// groups made again with each re-sort), with far fewer pairs in Bullet's cache.
TEST(Broadphase, GroupsOfBeadsGiveTheTrajectoryOfAProxyPerBead) {
  struct Run {
    std::uint64_t hash;
    StepDiagnostics diag;
    BroadphaseStats stats;
  };
  auto run = [](int group, int tiles) {
    DiscCase c;
    c.fillFraction = 0.012;  // ~1 000 beads
    c.disc.inclination = 0.9;
    c.world.broadphaseGroup = group;
    c.world.broadphaseTiles = tiles;
    c.world.reorderInterval = 4;  // several re-sorts (and so regroupings) in the run's builds
    auto world = makeDiscWorld(c);
    world->advance(0.05);
    world->disc()->setAngularSpeed(4.0);
    world->advance(0.1);
    return Run{stateHash(world->particles()), world->diagnostics(), world->broadphaseStats()};
  };
  const Run one = run(1, 1);
  const Run eight = run(8, 1);
  const Run eightTiled = run(8, 2);
  const Run byDefault = run(WorldSettings{}.broadphaseGroup, 0);
  EXPECT_GT(one.diag.contactsPP, 500);
  EXPECT_GT(one.diag.listBuilds, 5);
  EXPECT_GT(one.diag.reorders, 1);
  EXPECT_EQ(eight.hash, one.hash);
  EXPECT_EQ(eightTiled.hash, one.hash);
  EXPECT_EQ(byDefault.hash, one.hash);
  EXPECT_EQ(eight.diag.listBuilds, one.diag.listBuilds);
  EXPECT_EQ(eight.diag.candidatePairsPerBead, one.diag.candidatePairsPerBead);
  EXPECT_LT(3 * eight.stats.groupPairs, one.stats.groupPairs);
}

// Auto's choice follows the beads: free beads in zero gravity, far apart, either flying along
// one line in the lab (they move less in the lab frame) or set turning with the pan (less in
// its frame). Only the second changes frame, after kFrameSwitchBuilds builds; when the beads
// then fly along a line again, it changes back to the lab frame.
TEST(Broadphase, AutoFrameIsTheOneTheBeadsMoveLessIn) {
  const MaterialSet ms = studyMeasuredSet();
  WorldSettings s;
  s.gravity.setZero();
  s.broadphaseGroup = 1;  // a proxy per bead: the proxies added at a change of frame are the beads
  s.skin = 2e-3;          // builds every few steps of these beads' flight
  DiscSpec spec;
  spec.angularSpeed = 4.0;  // rad/s
  auto makeWorld = [&](bool withThePan) {
    auto w = std::make_unique<World>(ms, s);
    w->setDisc(spec);
    const Eigen::Vector3d axis = w->disc()->axis();
    const Eigen::Vector3d e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
    for (int a = -6; a <= 6; ++a)
      for (int b = -6; b <= 6; ++b)
        for (int k = 0; k < 3; ++k) {
          if (std::hypot(a, b) * 0.02 > 0.13) continue;
          const Eigen::Vector3d x = spec.origin + 0.02 * (a * e1 + b * e2) + 0.03 * (k + 1) * axis;
          const std::size_t i = w->particles().add(x, kBeadRadius, ms.particle.density);
          w->particles().velocity[i] =
              withThePan ? Eigen::Vector3d(spec.angularSpeed * axis.cross(x - spec.origin))
                         : Eigen::Vector3d(0.3 * e1);
        }
    return w;
  };
  // Steps until the frame has changed `switches` times in all (or 2 000 steps); returns the
  // builds made meanwhile, or -1 if it did not change.
  auto stepUntil = [](World& w, long switches) {
    const long builds0 = w.diagnostics().listBuilds;
    for (int step = 0; step < 2000; ++step) {
      w.step();
      EXPECT_EQ(w.diagnostics().contactsPP, 0);  // free beads
      if (w.broadphaseFrame().switches == switches) return w.diagnostics().listBuilds - builds0;
    }
    EXPECT_GT(w.diagnostics().listBuilds - builds0, 8);
    return -1L;
  };

  auto line = makeWorld(false);
  EXPECT_EQ(stepUntil(*line, 1), -1);
  EXPECT_FALSE(line->broadphaseFrame().pan);
  EXPECT_GT(line->broadphaseFrame().panMotion, line->broadphaseFrame().labMotion);

  auto turning = makeWorld(true);
  const long beads = static_cast<long>(turning->particles().size());
  // The first build has no earlier one to compare with; each of the next ones votes.
  long addedBefore = 0;
  const long builds0 = turning->diagnostics().listBuilds;
  for (int step = 0; step < 2000 && turning->broadphaseFrame().switches == 0; ++step) {
    addedBefore = turning->broadphaseStats().proxiesAdded;
    turning->step();
  }
  EXPECT_EQ(turning->diagnostics().listBuilds - builds0, kFrameSwitchBuilds + 1);
  // The change of frame made the broadphase again: every bead went in at once.
  EXPECT_EQ(turning->broadphaseStats().proxiesAdded - addedBefore, beads);
  const BroadphaseFrameChoice atSwitch = turning->broadphaseFrame();
  EXPECT_TRUE(atSwitch.pan);
  EXPECT_LT(atSwitch.panMotion, 0.1 * atSwitch.labMotion);  // flying off the circle, slowly
  const Eigen::Vector3d along = 0.3 * turning->disc()->axis().unitOrthogonal();
  for (auto& v : turning->particles().velocity) v = along;
  turning->invalidateNeighbors();
  const long back = stepUntil(*turning, 2);
  EXPECT_GE(back, kFrameSwitchBuilds);
  EXPECT_LE(back, kFrameSwitchBuilds + 1);
  EXPECT_FALSE(turning->broadphaseFrame().pan);
  EXPECT_LT(turning->broadphaseFrame().labMotion, turning->broadphaseFrame().panMotion);
}

// The World's Verlet list: after the first step it holds every pair closer than r_i + r_j + skin
// (so every contact), and while no bead has moved more than skin/2 since the build it still
// holds every contact, without a rebuild: the forces see all overlapping pairs.
TEST(Broadphase, VerletListHoldsEveryContactUntilBeadsMoveHalfTheSkin) {
  const Packing p = densePacking(3);
  MaterialSet ms = studyMeasuredSet();
  WorldSettings s;
  s.verletCriterion = VerletCriterion::HalfSkin;  // (the relative one: displacement_cells_test)
  s.skin = 2e-3;          // the packing's second shell lies beyond r_i + r_j + 2 mm (densePacking)
  s.broadphaseGroup = 1;  // a proxy per bead: the raw count below is Bullet's box pairs
  s.gravity.setZero();
  s.timeStep = 2.0e-5;  // the smallest beads (0.9 R) need dt <= t_c/20 = 3.9e-5 s
  World w(ms, s);
  for (std::size_t i = 0; i < p.position.size(); ++i)
    w.particles().add(p.position[i], p.radius[i], ms.particle.density);

  w.step();  // builds the list at p.position, then moves the beads by < 1 um
  const PairSet list = listPairs(w.neighbors());
  const PairSet within = bruteForcePairs(p.position, p.radius, s.skin);
  const PairSet contacts0 = bruteForcePairs(w.particles().position, w.particles().radius, 0.0);
  const double raw = w.diagnostics().cachePairsPerBead * static_cast<double>(p.position.size());
  std::printf(
      "verlet: %zu beads, %zu contacts (%.2f per bead, max overlap %.1f %% d), list %zu "
      "pairs (%.2f per bead), Bullet raw %.0f (%.2f per bead), brute force within skin %zu\n",
      p.position.size(), contacts0.size(), double(contacts0.size()) / p.position.size(),
      100.0 * w.diagnostics().maxOverlapRatio, list.size(), w.diagnostics().candidatePairsPerBead,
      raw, raw / static_cast<double>(p.position.size()), within.size());
  EXPECT_EQ(w.diagnostics().listBuilds, 1);
  EXPECT_EQ(missing(within, list), 0u);
  EXPECT_EQ(list.size(), within.size());  // exact filter: nothing beyond the cut-off either
  EXPECT_EQ(missing(contacts0, list), 0u);
  EXPECT_EQ(w.diagnostics().contactsPP, static_cast<int>(contacts0.size()));
  // Sensible sizes: at most the 6 first-shell pairs per bead of fcc, and most of them (the
  // packing is dense); Bullet's cubes (fattened by 0.5 mm) hold more candidates than the
  // spheres, but not wildly more (an unscaled 0.05 m fat margin would give hundreds per bead).
  EXPECT_GT(w.diagnostics().candidatePairsPerBead, 3.0);
  EXPECT_LE(w.diagnostics().candidatePairsPerBead, 6.0);
  EXPECT_GE(raw, static_cast<double>(list.size()));
  EXPECT_LT(raw / static_cast<double>(list.size()), 4.0);

  // Displace every bead from where the list was built by a random vector shorter than
  // 0.49 skin / 2 (including what the first step moved them), then step: no rebuild may happen
  // and every overlapping pair must be evaluated.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double maxMove = 0.49 * 0.5 * s.skin;
  for (int round = 0; round < 3; ++round) {
    for (std::size_t i = 0; i < p.position.size(); ++i) {
      Eigen::Vector3d dir;
      do dir = Eigen::Vector3d(u(rng), u(rng), u(rng));
      while (dir.squaredNorm() > 1.0);
      w.particles().position[i] = p.position[i] + maxMove * dir;
      w.particles().velocity[i].setZero();
    }
    w.step();
    const PairSet contacts = bruteForcePairs(w.particles().position, w.particles().radius, 0.0);
    double maxDisp = 0.0;
    for (std::size_t i = 0; i < p.position.size(); ++i)
      maxDisp = std::max(maxDisp, (w.particles().position[i] - p.position[i]).norm());
    std::printf(
        "verlet round %d: max displacement %.1f um (skin/2 = %.0f um), contacts %zu, "
        "evaluated %d, missing from list %zu, list builds %ld\n",
        round, 1e6 * maxDisp, 0.5e6 * s.skin, contacts.size(), w.diagnostics().contactsPP,
        missing(contacts, listPairs(w.neighbors())), w.diagnostics().listBuilds);
    ASSERT_LT(maxDisp, 0.5 * s.skin);
    EXPECT_EQ(w.diagnostics().listBuilds, 1);
    EXPECT_EQ(missing(contacts, listPairs(w.neighbors())), 0u);
    EXPECT_EQ(w.diagnostics().contactsPP, static_cast<int>(contacts.size()));
  }

  // One bead past skin/2 forces a rebuild; the new list is again complete.
  w.particles().position[100] = p.position[100] + Eigen::Vector3d(0.6 * s.skin, 0, 0);
  w.step();
  EXPECT_EQ(w.diagnostics().listBuilds, 2);
  const PairSet rebuilt = listPairs(w.neighbors());
  EXPECT_EQ(missing(bruteForcePairs(w.particles().position, w.particles().radius, 0.0), rebuilt),
            0u);
}

// NeighborList::rebuild keeps the history (and the touching flag) of pairs in both lists, starts
// new pairs from zero, drops vanished ones and writes sorted, duplicate-free CSR rows.
TEST(NeighborList, RebuildCarriesHistoryOfSurvivingPairsOnly) {
  NeighborList list;
  list.history.withRollingTorque = true;  // epsd2's: both springs are carried
  list.rebuild(5, {{0, 1}, {0, 3}, {1, 2}, {2, 4}, {3, 4}});
  ASSERT_EQ(list.pairCount(), 5u);
  auto find = [&](int i, int j) -> int {
    for (int k = list.rowStart[i]; k < list.rowStart[i + 1]; ++k)
      if (list.partner[k] == j) return k;
    return -1;
  };
  // Give every pair a distinctive history.
  for (int i = 0; i < 5; ++i)
    for (int k = list.rowStart[i]; k < list.rowStart[i + 1]; ++k) {
      const int j = list.partner[k];
      list.history.shear[k] = Eigen::Vector3d(i, j, 1.0);
      list.history.rollingTorque[k] = Eigen::Vector3d(-i, -j, 2.0);
      list.touching[k] = 1;
    }
  // New list: (0,3), (1,2), (3,4) survive; (0,1), (2,4) vanish; (0,2), (1,4), (5,6) are new (the
  // particle count grows to 7); unsorted with a duplicate.
  list.rebuild(7, {{3, 4}, {0, 2}, {1, 4}, {0, 3}, {5, 6}, {1, 2}, {0, 3}});
  ASSERT_EQ(list.rowStart.size(), 8u);
  ASSERT_EQ(list.pairCount(), 6u);
  ASSERT_EQ(list.history.size(), 6u);
  ASSERT_EQ(list.touching.size(), 6u);
  for (int i = 0; i < 7; ++i)
    for (int k = list.rowStart[i]; k < list.rowStart[i + 1]; ++k) {
      EXPECT_GT(list.partner[k], i);
      if (k > list.rowStart[i]) {
        EXPECT_LT(list.partner[k - 1], list.partner[k]);
      }
    }
  for (auto [i, j] : {std::pair{0, 3}, {1, 2}, {3, 4}}) {
    const int k = find(i, j);
    ASSERT_GE(k, 0) << i << "," << j;
    EXPECT_EQ(list.history.shear[k], Eigen::Vector3d(i, j, 1.0)) << i << "," << j;
    EXPECT_EQ(list.history.rollingTorque[k], Eigen::Vector3d(-i, -j, 2.0)) << i << "," << j;
    EXPECT_EQ(list.touching[k], 1) << i << "," << j;
  }
  for (auto [i, j] : {std::pair{0, 2}, {1, 4}, {5, 6}}) {
    const int k = find(i, j);
    ASSERT_GE(k, 0) << i << "," << j;
    EXPECT_EQ(list.history.shear[k], Eigen::Vector3d::Zero()) << i << "," << j;
    EXPECT_EQ(list.history.rollingTorque[k], Eigen::Vector3d::Zero()) << i << "," << j;
    EXPECT_EQ(list.touching[k], 0) << i << "," << j;
  }
  EXPECT_EQ(find(0, 1), -1);
  EXPECT_EQ(find(2, 4), -1);

  // A pair that vanishes and comes back later starts fresh.
  list.rebuild(7, {{0, 3}});
  list.rebuild(7, {{0, 3}, {3, 4}});
  EXPECT_EQ(list.history.shear[find(0, 3)], Eigen::Vector3d(0, 3, 1.0));
  EXPECT_EQ(list.history.shear[find(3, 4)], Eigen::Vector3d::Zero());
}

// The broadphase's tiles hand their pairs over as separate runs (no copy): a rebuild from runs
// (an empty one, a pair found by two runs) gives the list one array of the same pairs gives, and
// carries the same histories.
TEST(NeighborList, RebuildFromRunsEqualsRebuildFromOneArray) {
  const std::vector<std::pair<int, int>> first{{0, 1}, {2, 5}, {1, 3}};
  const std::vector<std::pair<int, int>> second{{3, 4}, {0, 1}, {0, 5}, {4, 5}};
  const std::vector<std::pair<int, int>> none;
  std::vector<std::pair<int, int>> all = first;
  all.insert(all.end(), second.begin(), second.end());
  NeighborList one, runs;
  // A history to carry: the same start for both lists.
  for (NeighborList* list : {&one, &runs}) {
    list->rebuild(6, {{0, 1}, {4, 5}, {1, 2}});
    for (int k = 0; k < 3; ++k) {
      list->history.shear[k] = Eigen::Vector3d(k + 1, 0, 0);
      list->touching[k] = 1;
    }
  }
  one.rebuild(6, all);
  const PairSpan parts[] = {PairSpan(first), PairSpan(none), PairSpan(second)};
  runs.rebuild(6, std::span<const PairSpan>(parts));
  ASSERT_EQ(runs.pairCount(), 6u);  // (0,1) once
  EXPECT_EQ(runs.rowStart, one.rowStart);
  EXPECT_EQ(runs.partner, one.partner);
  EXPECT_EQ(runs.touching, one.touching);
  ASSERT_EQ(runs.history.shear.size(), one.history.shear.size());
  for (std::size_t k = 0; k < one.history.shear.size(); ++k)
    EXPECT_EQ(runs.history.shear[k], one.history.shear[k]) << k;
  // (0,1) and (4,5) survived with their springs (1 and 3), (1,2) vanished, (2,5) is new.
  EXPECT_EQ(runs.history.shear[static_cast<std::size_t>(runs.rowStart[0])].x(), 1.0);
  EXPECT_EQ(runs.history.shear[static_cast<std::size_t>(runs.rowStart[4])].x(), 3.0);
  EXPECT_EQ(runs.partner[static_cast<std::size_t>(runs.rowStart[1])], 3);
  EXPECT_EQ(runs.touching[static_cast<std::size_t>(runs.rowStart[2])], 0);
  // Neither list holds scratch between builds (the old list is freed, not kept for reuse).
  EXPECT_EQ(one.scratchBytes(), 0u);
  EXPECT_EQ(runs.scratchBytes(), 0u);
}

// With edem and cdt the list keeps no rolling torques (24 bytes a pair): the tangential spring
// alone is carried through a rebuild and a renumbering.
TEST(NeighborList, WithoutRollingTorquesCarriesTheShearAlone) {
  NeighborList list;
  list.rebuild(4, {{0, 1}, {1, 2}, {2, 3}});
  ASSERT_EQ(list.history.shear.size(), 3u);
  EXPECT_TRUE(list.history.rollingTorque.empty());
  list.history.shear[1] = Eigen::Vector3d(1, 2, 3);  // pair (1, 2)
  list.rebuild(4, {{1, 2}, {0, 3}});
  EXPECT_TRUE(list.history.rollingTorque.empty());
  ASSERT_EQ(list.partner[1], 2);  // rows: 0 -> 3, 1 -> 2
  EXPECT_EQ(list.history.shear[1], Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(list.history.get(1).rollingTorque, Eigen::Vector3d::Zero());
  list.permute({3, 2, 1, 0});  // (1, 2) becomes (2, 1): stored as (1, 2), spring negated
  EXPECT_TRUE(list.history.rollingTorque.empty());
  ASSERT_EQ(list.partner[list.rowStart[1]], 2);
  EXPECT_EQ(list.history.shear[static_cast<std::size_t>(list.rowStart[1])],
            Eigen::Vector3d(-1, -2, -3));
}

}  // namespace
}  // namespace discsim
