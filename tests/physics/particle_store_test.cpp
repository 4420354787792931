// The bead arrays of a filled pan are exactly as long as the bed: no slack from growing by
// doubling (which cost up to 170 bytes per bead, 90 % more than the arrays, at the study's FD 5 %).
#include "physics/particle_store.h"

#include <gtest/gtest.h>

#include "physics/disc_setup.h"

namespace discsim {
namespace {

TEST(ParticleStore, AFilledPanHoldsNoSlack) {
  DiscCase c;
  c.fillFraction = 0.004;  // ~340 beads: not a power of two, so doubling would leave slack
  const auto world = makeDiscWorld(c);
  const ParticleStore& p = world->particles();
  ASSERT_GT(p.size(), 300u);
  EXPECT_EQ(p.position.capacity(), p.size());
  EXPECT_EQ(p.load.capacity(), p.size());
  EXPECT_EQ(p.radius.capacity(), p.size());
  EXPECT_EQ(p.lost.capacity(), p.size());
  EXPECT_EQ(p.id.capacity(), p.size());
}

}  // namespace
}  // namespace discsim
