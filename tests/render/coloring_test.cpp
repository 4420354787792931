// SPDX-License-Identifier: MIT
// Colourings: the active/passive rule against the wall's motion, the speed scale's rounding,
// the discrete contacts scale, and the names.
#include "render/coloring.h"

#include <gtest/gtest.h>

namespace discsim::render {
namespace {

TEST(Coloring, BeadsMovingWithTheWallArePassiveTheOthersActive) {
  Scene scene;
  scene.pan.angularSpeed = 2.0;
  const Eigen::Vector3d p = scene.pan.toWorld({0.0, -0.15, 0.01});  // near the lowest point
  const Eigen::Vector3d wall = scene.pan.wallVelocity(p);
  ASSERT_GT(wall.norm(), 0.29);
  scene.position = {p, p, p};
  scene.radius = {0.003, 0.003, 0.003};
  scene.velocity = {0.9 * wall, -0.3 * wall,
                    wall.cross(scene.pan.axis())};  // with, against, across
  const auto passive = passiveBeads(scene);
  EXPECT_EQ(passive[0], 1);
  EXPECT_EQ(passive[1], 0);
  EXPECT_EQ(passive[2], 0);  // v . w = 0: not carried by the wall
  scene.pan.angularSpeed = 0.0;
  for (auto v : passiveBeads(scene)) EXPECT_EQ(v, 1);  // pan at rest: all with the wall
}

TEST(Coloring, SpeedScaleRoundsThe99thPercentileUp) {
  Scene scene;
  for (int i = 0; i < 1000; ++i) {
    scene.position.push_back(Eigen::Vector3d::Zero());
    scene.radius.push_back(0.003);
    scene.velocity.push_back(Eigen::Vector3d(i < 990 ? 0.37 * i / 989.0 : 50.0, 0, 0));
  }
  EXPECT_DOUBLE_EQ(speedScale(scene).max, 0.5);  // 0.37 -> 0.5; the fliers do not count
  EXPECT_DOUBLE_EQ(speedScale(scene, 2.0).max, 2.0);
  scene.velocity.assign(1000, Eigen::Vector3d(0.2, 0, 0));
  EXPECT_DOUBLE_EQ(speedScale(scene).max, 0.2);
}

TEST(Coloring, ContactsScaleIsDiscreteWithAnOpenTop) {
  const ColorScale s = contactScale();
  EXPECT_EQ(s.color(3.0), s.color(3.2));
  EXPECT_NE(s.color(3.0), s.color(4.0));
  EXPECT_EQ(s.color(8.0), s.color(20.0));
  EXPECT_NE(s.color(0.0), s.color(8.0));
}

TEST(Coloring, TurboRunsFromBlueToRed) {  // its ends are dark violet and dark red
  const Rgb lo = turbo(0.15), hi = turbo(0.9), mid = turbo(0.5);
  EXPECT_GT(lo[2], lo[0]);
  EXPECT_GT(hi[0], hi[2]);
  EXPECT_GT(mid[1], mid[0] * 0.8);
}

TEST(Coloring, Names) {
  for (auto c : {Coloring::Photo, Coloring::Speed, Coloring::Layer, Coloring::Contacts})
    EXPECT_EQ(parseColoring(coloringName(c)), c);
  EXPECT_THROW(parseColoring("rainbow"), std::invalid_argument);
}

}  // namespace
}  // namespace discsim::render
