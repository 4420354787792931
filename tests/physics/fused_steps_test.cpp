// World::advanceSteps fuses each step's second half-step, and the next step's first half, into
// the force loop, bead by bead: it must make exactly the steps that as many calls of step() make,
// on one thread (the blocks one after the other) and on two (beads with cross-block pairs wait
// for the other block), with beads retired along the way, and when stopped between two steps.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "physics/disc_setup.h"

namespace discsim {
namespace {

constexpr long kSteps = 2500;  // 0.1 s: the bed falls in, collides and the pan turns

enum class Drive { OneByOne, Fused, FusedStoppedAndResumed };

struct Outcome {
  std::uint64_t hash;
  StepDiagnostics d;
};

Outcome run(int threads, Drive drive) {
  DiscCase c;
  c.fillFraction = 0.012;  // ~1 000 beads
  c.disc.inclination = 0.9;
  c.world.threads = threads;
  auto world = makeDiscWorld(c);
  world->step();
  // Beads to retire during the fused steps: one whose state turns non-finite at the next step,
  // one thrown out of the pan along its axis (it leaves the pan's bounds after ~100 steps).
  ParticleStore& p = world->particles();
  p.velocity[5].x() = std::numeric_limits<double>::quiet_NaN();
  p.velocity[40] = 60.0 * world->disc()->axis();
  world->disc()->setAngularSpeed(4.0);
  switch (drive) {
    case Drive::OneByOne:
      for (long s = 0; s < kSteps; ++s) world->step();
      break;
    case Drive::Fused: {
      long seen = 0;
      world->advanceSteps(kSteps, [&] {
        ++seen;
        return true;
      });
      EXPECT_EQ(seen, kSteps);
      break;
    }
    case Drive::FusedStoppedAndResumed: {
      long seen = 0;
      world->advanceSteps(kSteps, [&] { return ++seen < 1000; });
      EXPECT_EQ(seen, 1000);
      EXPECT_EQ(world->diagnostics().step, 1001);  // the first step() above, then 1000
      // Stopped between two steps: the beads hold the next step's first half.
      EXPECT_TRUE(world->halfStepAhead());
      std::ostringstream state;
      EXPECT_THROW(world->saveState(state), std::logic_error);
      world->advanceSteps(kSteps - 1000);
      break;
    }
  }
  EXPECT_FALSE(world->halfStepAhead());
  return {stateHash(world->particles()), world->diagnostics()};
}

void expectSame(const Outcome& a, const Outcome& b) {
  EXPECT_EQ(a.hash, b.hash);
  EXPECT_EQ(a.d.step, b.d.step);
  EXPECT_EQ(a.d.kineticEnergy, b.d.kineticEnergy);
  EXPECT_EQ(a.d.potentialEnergy, b.d.potentialEnergy);
  EXPECT_EQ(a.d.maxForcePP, b.d.maxForcePP);
  EXPECT_EQ(a.d.contactsPP, b.d.contactsPP);
  EXPECT_EQ(a.d.listBuilds, b.d.listBuilds);
  EXPECT_EQ(a.d.beadsLost, b.d.beadsLost);
  EXPECT_EQ(a.d.nonFinite, b.d.nonFinite);
}

TEST(FusedSteps, MakeTheSameStepsAsOneStepAtATime) {
  for (int threads : {1, 2}) {
    SCOPED_TRACE(threads);
    const Outcome single = run(threads, Drive::OneByOne);
    EXPECT_GT(single.d.contactsPP, 500);  // a bed in contact, not beads in free fall
    EXPECT_GE(single.d.nonFinite, 1);     // the poisoned bead (and any partner it poisoned)
    EXPECT_GE(single.d.beadsLost, 1);     // the thrown one
    EXPECT_TRUE(std::isfinite(single.d.kineticEnergy));
    expectSame(single, run(threads, Drive::Fused));
    expectSame(single, run(threads, Drive::FusedStoppedAndResumed));
  }
}

TEST(FusedSteps, OneAndTwoThreadsGiveTheSameBits) {
  expectSame(run(1, Drive::Fused), run(2, Drive::Fused));
}

}  // namespace
}  // namespace discsim
