// A world saved mid-run and loaded into a fresh world built from the same case continues bit for
// bit as the original (the basis of `discsim run --resume`).
#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

#include "physics/disc_setup.h"

namespace discsim {
namespace {

DiscCase smallSpinningCase() {
  DiscCase c;
  c.fillFraction = 0.004;  // ~340 beads
  c.disc.inclination = 0.8;
  return c;
}

bool bitwiseEqual(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0;
}

TEST(Checkpoint, ResumedWorldContinuesBitForBit) {
  const DiscCase c = smallSpinningCase();
  auto original = makeDiscWorld(c);
  original->advance(0.05);  // bed falling and colliding
  original->disc()->setAngularSpeed(3.0);
  original->advance(0.05);
  std::stringstream state;
  original->saveState(state);
  original->advance(0.1);

  auto resumed = makeDiscWorld(c);
  resumed->loadState(state);
  resumed->advance(0.1);

  const ParticleStore& a = original->particles();
  const ParticleStore& b = resumed->particles();
  EXPECT_GT(original->diagnostics().contactsPP, 0);
  EXPECT_TRUE(bitwiseEqual(a.position, b.position));
  EXPECT_TRUE(bitwiseEqual(a.velocity, b.velocity));
  EXPECT_TRUE(bitwiseEqual(a.angularVelocity, b.angularVelocity));
  EXPECT_EQ(original->diagnostics().step, resumed->diagnostics().step);
  EXPECT_EQ(original->time(), resumed->time());
  EXPECT_EQ(original->disc()->spinAngle(), resumed->disc()->spinAngle());
  EXPECT_EQ(original->diagnostics().maxForcePP, resumed->diagnostics().maxForcePP);
}

// A state is read in chunks of 1 MiB an array (a damaged size field cannot make it allocate more
// than the stream holds); the arrays read back hold no more room than their beads take. 50 000
// beads: the vectors' arrays (24 bytes a bead) take two chunks, which grown by resize would have
// left room for 87 380.
TEST(Checkpoint, StateReadBackHoldsNoSlack) {
  const MaterialSet ms = studyMeasuredSet();
  WorldSettings s;
  s.gravity.setZero();
  World original(ms, s);
  constexpr int kSide = 37;  // 37^3 = 50 653 beads on a loose lattice
  for (int i = 0; i < kSide; ++i)
    for (int j = 0; j < kSide; ++j)
      for (int k = 0; k < kSide; ++k)
        original.particles().add(Eigen::Vector3d(i, j, k) * 0.01, 3.175e-3, ms.particle.density);
  original.step();  // a state holds the list and its build positions
  std::stringstream state;
  original.saveState(state);

  World resumed(ms, s);
  resumed.loadState(state);
  const ParticleStore& p = resumed.particles();
  ASSERT_EQ(p.size(), original.particles().size());
  EXPECT_TRUE(bitwiseEqual(p.position, original.particles().position));
  EXPECT_EQ(p.position.capacity(), p.size());
  EXPECT_EQ(p.velocity.capacity(), p.size());
  EXPECT_EQ(p.angularVelocity.capacity(), p.size());
  EXPECT_EQ(p.load.capacity(), p.size());
  EXPECT_EQ(p.radius.capacity(), p.size());
  EXPECT_EQ(p.id.capacity(), p.size());
}

TEST(Checkpoint, ForeignOrTruncatedStateIsRejected) {
  const DiscCase c = smallSpinningCase();
  auto world = makeDiscWorld(c);
  world->advance(0.01);
  std::stringstream state;
  world->saveState(state);
  const std::string bytes = state.str();
  std::stringstream truncated(bytes.substr(0, bytes.size() / 2));
  auto other = makeDiscWorld(c);
  EXPECT_THROW(other->loadState(truncated), std::runtime_error);
  std::stringstream garbage("not a state file at all, clearly");
  EXPECT_THROW(other->loadState(garbage), std::runtime_error);
}

}  // namespace
}  // namespace discsim
