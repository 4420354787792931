#include <gtest/gtest.h>
#include "physics/world.h"
TEST(Smoke, FreeFall) {
  discsim::WorldSettings s; s.timeStep = 1e-5;
  discsim::World w(discsim::studyMeasuredSet(), s);
  w.particles().add({0,0,1}, 3e-3, 2455);
  w.advance(0.1);
  EXPECT_NEAR(w.particles().position[0].z(), 1 - 0.5*9.81*0.01, 1e-9);
}
