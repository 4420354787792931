// The thread count changes how fast a run goes, never what it computes: each bead sums its forces
// in an order fixed by the force blocks (physics/force_blocks.h), energies are summed per block,
// so runs with 1, 2 and 3 threads give bit-identical trajectories.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <cstring>

#include "physics/disc_setup.h"
#include "physics/thread_pool.h"

namespace discsim {
namespace {

struct Outcome {
  std::uint64_t hash;
  double kinetic, maxForce;
  int contacts;
  int tiles;  ///< sweep-and-prune tiles in use
  std::size_t beads;
};

Outcome runWith(int threads, rolling::Model model, int blockLevels = 1, int tiles = 0,
                std::size_t keepArraysBelow = WorldSettings{}.keepBuildArraysBelow,
                int group = WorldSettings{}.broadphaseGroup, double fill = 0.012) {
  DiscCase c;
  c.world.keepBuildArraysBelow = keepArraysBelow;
  c.world.broadphaseTiles = tiles;
  c.world.broadphaseGroup = group;
  c.world.forceBlockLevels = blockLevels;
  c.fillFraction = fill;  // 0.012: ~1 000 beads, several chunks of work per loop
  c.disc.inclination = 0.9;
  c.world.threads = threads;
  c.world.rollingModel = model;
  auto world = makeDiscWorld(c);
  world->advance(0.05);  // the bed falls in and collides
  world->disc()->setAngularSpeed(4.0);
  world->advance(0.02);
  const StepDiagnostics& d = world->diagnostics();
  return {stateHash(world->particles()), d.kineticEnergy,          d.maxForcePP, d.contactsPP,
          world->broadphaseTiles(),      world->particles().size()};
}

TEST(Threads, TrajectoryIsBitIdenticalForOneTwoAndThreeThreads) {
  for (rolling::Model model : {rolling::Model::Edem, rolling::Model::Cdt}) {
    const Outcome one = runWith(1, model), two = runWith(2, model), three = runWith(3, model);
    EXPECT_GT(one.contacts, 500);  // a bed in contact, not beads in free fall
    EXPECT_EQ(one.hash, two.hash);
    EXPECT_EQ(one.hash, three.hash);
    EXPECT_EQ(one.kinetic, two.kinetic);
    EXPECT_EQ(one.maxForce, three.maxForce);
    EXPECT_EQ(one.contacts, two.contacts);
  }
}

// A bed of about 4 300 beads (the study's FD 5 %): each force block holds more rows than one
// chunk of the pair loop (1 024 rows), so chunks end inside a block, on both threads.
TEST(Threads, TrajectoryIsBitIdenticalInABedOfSeveralChunksABlock) {
  const Outcome one = runWith(1, rolling::Model::Edem, 1, 0, WorldSettings{}.keepBuildArraysBelow,
                              WorldSettings{}.broadphaseGroup, 0.05);
  const Outcome two = runWith(2, rolling::Model::Edem, 1, 0, WorldSettings{}.keepBuildArraysBelow,
                              WorldSettings{}.broadphaseGroup, 0.05);
  ASSERT_GT(one.beads, 4u * 1024u);  // two blocks of more than 1 024 rows
  EXPECT_GT(one.contacts, 2000);
  EXPECT_EQ(one.hash, two.hash);
  EXPECT_EQ(one.kinetic, two.kinetic);
  EXPECT_EQ(one.contacts, two.contacts);
}

// Fewer chunks of 64 beads than threads (the loops over beads then leave some threads out):
// every bead is still moved and summed once, by one of the threads that run.
TEST(Threads, FewerBeadChunksThanThreadsGiveTheSameBits) {
  const WorldSettings defaults;
  const Outcome one = runWith(1, rolling::Model::Edem, 1, 0, defaults.keepBuildArraysBelow,
                              defaults.broadphaseGroup, 0.0012);
  ASSERT_GT(one.beads, 64u);  // two chunks
  ASSERT_LE(one.beads, 128u);
  EXPECT_GT(one.contacts, 20);
  for (int threads : {3, 4}) {
    const Outcome many = runWith(threads, rolling::Model::Edem, 1, 0, defaults.keepBuildArraysBelow,
                                 defaults.broadphaseGroup, 0.0012);
    EXPECT_EQ(one.hash, many.hash) << threads << " threads";
    EXPECT_EQ(one.kinetic, many.kinetic) << threads << " threads";
  }
}

TEST(Threads, FourBlocksGiveTheSameBitsOnOneTwoAndThreeThreads) {
  // Four blocks: two per thread with 2 threads, and 2 + 1 + 1 with 3 (block b on thread b mod 3).
  const Outcome one = runWith(1, rolling::Model::Epsd2, 2);
  const Outcome two = runWith(2, rolling::Model::Epsd2, 2);
  const Outcome three = runWith(3, rolling::Model::Epsd2, 2);
  EXPECT_GT(one.contacts, 500);
  EXPECT_EQ(one.hash, two.hash);
  EXPECT_EQ(one.hash, three.hash);
  EXPECT_EQ(one.kinetic, three.kinetic);
  // The block count is part of the model of summation: another count gives other last bits.
  EXPECT_NE(one.hash, runWith(1, rolling::Model::Epsd2, 1).hash);
}

// The sweep-and-prune tiles (one per thread by default) find the same pairs however many there
// are, so the tile count leaves the trajectory's bits alone too. With a proxy per bead (groups
// widen the tiles' ghost bands, and this bed is too small for 3 or 4 tiles of them), and with the
// default groups on a tile per thread.
TEST(Threads, BroadphaseTilesGiveTheSameBits) {
  const std::size_t keep = WorldSettings{}.keepBuildArraysBelow;
  const Outcome one = runWith(1, rolling::Model::Edem, 1, 1, keep, 1);
  const Outcome three = runWith(1, rolling::Model::Edem, 1, 3, keep, 1);
  const Outcome four = runWith(2, rolling::Model::Edem, 1, 4, keep, 1);
  const Outcome perThread = runWith(2, rolling::Model::Edem);
  EXPECT_EQ(one.tiles, 1);
  EXPECT_EQ(three.tiles, 3);
  EXPECT_EQ(four.tiles, 4);
  EXPECT_EQ(perThread.tiles, 2);
  EXPECT_GT(one.contacts, 500);
  EXPECT_EQ(one.hash, three.hash);
  EXPECT_EQ(one.hash, four.hash);
  EXPECT_EQ(one.hash, perThread.hash);
  EXPECT_EQ(one.contacts, four.contacts);
}

// Whether a list build reuses the last build's arrays or maps fresh ones (a memory setting) leaves
// the bits alone, with epsd2's rolling springs carried too, and on two tiles.
TEST(Threads, KeptOrFreedBuildArraysGiveTheSameBits) {
  for (int threads : {1, 2}) {
    const Outcome kept = runWith(threads, rolling::Model::Epsd2, 1, 0, 1u << 30);
    const Outcome freed = runWith(threads, rolling::Model::Epsd2, 1, 0, 0);
    EXPECT_GT(kept.contacts, 500);
    EXPECT_EQ(kept.hash, freed.hash) << threads << " thread(s)";
    EXPECT_EQ(kept.kinetic, freed.kinetic);
    EXPECT_EQ(kept.contacts, freed.contacts);
  }
}

// A bed of one kind of bead takes each partner's radius, 1/m and 1/I from the row's own bead
// (WorldSettings::uniformBeadPairs): the same numbers, so the same bits as loading the partner's,
// for every rolling model and on two threads. A bead fixed by hand between steps (1/m = 0) makes
// the beads unlike: the loop loads the partner's own from the next step on, and the bits still
// match the run that always loads them.
TEST(Threads, PartnersTakenFromTheRowsBeadGiveTheSameBits) {
  auto run = [](rolling::Model model, int threads, bool uniformPairs, bool fixOne) {
    DiscCase c;
    c.fillFraction = 0.012;
    c.disc.inclination = 0.9;
    c.world.threads = threads;
    c.world.rollingModel = model;
    c.world.uniformBeadPairs = uniformPairs;
    auto world = makeDiscWorld(c);
    world->advance(0.05);
    const bool alikeBefore = world->uniformBeads();
    if (fixOne) world->particles().fix(world->particles().size() / 2);
    world->disc()->setAngularSpeed(4.0);
    world->advance(0.02);
    struct {
      std::uint64_t hash;
      bool alikeBefore, alikeAfter;
      int contacts;
    } r{stateHash(world->particles()), alikeBefore, world->uniformBeads(),
        world->diagnostics().contactsPP};
    return r;
  };
  for (rolling::Model model : {rolling::Model::Edem, rolling::Model::Cdt, rolling::Model::Epsd2})
    for (int threads : {1, 2}) {
      const auto alike = run(model, threads, true, false),
                 loaded = run(model, threads, false, false);
      SCOPED_TRACE(testing::Message()
                   << "model " << static_cast<int>(model) << ", " << threads << " thread(s)");
      EXPECT_GT(alike.contacts, 500);
      EXPECT_TRUE(alike.alikeBefore);
      EXPECT_TRUE(alike.alikeAfter);
      EXPECT_FALSE(loaded.alikeAfter);
      EXPECT_EQ(alike.hash, loaded.hash);
    }
  const auto fixed = run(rolling::Model::Edem, 1, true, true);
  const auto fixedLoaded = run(rolling::Model::Edem, 1, false, true);
  EXPECT_TRUE(fixed.alikeBefore);
  EXPECT_FALSE(fixed.alikeAfter);
  EXPECT_EQ(fixed.hash, fixedLoaded.hash);
  EXPECT_NE(fixed.hash, run(rolling::Model::Edem, 1, true, false).hash);  // the fix took hold
}

TEST(Threads, PoolRunsTheJobOnceOnEveryThread) {
  ThreadPool pool(3);
  EXPECT_EQ(pool.size(), 3);
  std::vector<int> perThread(3, 0);
  std::vector<int> hits(10007, 0);
  for (int round = 0; round < 50; ++round)
    pool.run([&](int thread) {
      ++perThread[static_cast<std::size_t>(thread)];
      // Thread t takes every third item from t, as World hands out its blocks.
      for (std::size_t i = static_cast<std::size_t>(thread); i < hits.size(); i += 3) ++hits[i];
    });
  for (int h : hits) ASSERT_EQ(h, 50);
  EXPECT_EQ(perThread, (std::vector<int>{50, 50, 50}));
}

TEST(Threads, OnlyTheParticipantsRunAJob) {
  // Jobs alternate between 2 and 3 participants: a worker left out of one job must neither run
  // it nor run the next one twice (it may wake only after the caller has handed out the next).
  ThreadPool pool(3);
  std::vector<std::atomic<int>> perThread(3);
  int expectedLast = 0;
  for (int round = 0; round < 2000; ++round) {
    const int participants = round % 2 == 0 ? 2 : 3;
    expectedLast += participants == 3 ? 1 : 0;
    pool.run([&](int thread) { perThread[static_cast<std::size_t>(thread)]++; }, participants);
  }
  pool.run([&](int thread) { perThread[static_cast<std::size_t>(thread)]++; }, 1);
  EXPECT_EQ(perThread[0].load(), 2001);
  EXPECT_EQ(perThread[1].load(), 2000);
  EXPECT_EQ(perThread[2].load(), expectedLast);
}

TEST(Threads, BadThreadCountIsRejected) {
  EXPECT_THROW(ThreadPool(0), std::invalid_argument);
  EXPECT_THROW(ThreadPool(257), std::invalid_argument);
}

}  // namespace
}  // namespace discsim
