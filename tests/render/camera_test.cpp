// SPDX-License-Identifier: MIT
// The camera model: the views' orientation (front: the lowest rim point at the bottom, e1 to the
// right, the lip filling the frame; side: the base tilted by the inclination), and projection
// against a hand calculation.
#include "render/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace discsim::render {
namespace {

constexpr double kPi = std::numbers::pi;

PanPose tilted(double degrees) {
  PanPose pan;
  pan.inclination = degrees * kPi / 180.0;
  return pan;
}

TEST(Camera, FrontViewHasTheLowestRimPointAtTheBottomAndTheLipFillingTheFrame) {
  for (double ai : {35.0, 50.0, 64.7}) {
    const PanPose pan = tilted(ai);
    const Camera cam = makeCamera(pan, {}, 800, 800);
    const double outer = pan.radius + 2 * pan.lipRadius;
    const Eigen::Vector2d bottom = cam.project(pan.toWorld({0, -outer, pan.depth}));
    const Eigen::Vector2d top = cam.project(pan.toWorld({0, outer, pan.depth}));
    const Eigen::Vector2d right = cam.project(pan.toWorld({outer, 0, pan.depth}));
    EXPECT_NEAR(bottom.x(), 400.0, 1e-9);
    EXPECT_NEAR(top.x(), 400.0, 1e-9);
    EXPECT_GT(right.x(), 400.0);  // e1 to the right
    // 2 % margin: the lip's circle spans 800 / 1.02 px.
    EXPECT_NEAR(bottom.y() - top.y(), 800.0 / 1.02, 1e-6);
    EXPECT_NEAR(right.x() - 400.0, 400.0 / 1.02, 1e-6);
    // The bottom of the image is the lowest point in the world.
    EXPECT_LT(pan.toWorld({0, -outer, pan.depth}).z(), pan.toWorld({outer, 0, pan.depth}).z());
  }
}

TEST(Camera, ProjectionMatchesThePinholeModel) {
  const PanPose pan = tilted(50);
  CameraOptions options;
  options.fovDeg = 40;
  options.distance = 1.5;
  const Camera cam = makeCamera(pan, options, 640, 480);
  EXPECT_NEAR(cam.focalPixels(), 240.0 / std::tan(20.0 * kPi / 180.0), 1e-9);
  // A point 0.1 m to the right (e1) and 0.05 m up (e2) in the base plane, 1.5 m in front.
  const Eigen::Vector2d p = cam.project(pan.toWorld({0.1, 0.05, 0.0}));
  EXPECT_NEAR(p.x(), 320.0 + cam.focalPixels() * 0.1 / 1.5, 1e-9);
  EXPECT_NEAR(p.y(), 240.0 - cam.focalPixels() * 0.05 / 1.5, 1e-9);
}

TEST(Camera, SideViewShowsTheBaseTiltedByTheInclination) {
  for (double ai : {40.0, 60.0}) {
    const PanPose pan = tilted(ai);
    CameraOptions options;
    options.view = View::Side;
    options.distance = 50.0;  // far: almost orthographic
    options.fovDeg = 2.0;
    const Camera cam = makeCamera(pan, options, 1000, 1000);
    const Eigen::Vector2d a = cam.project(pan.toWorld({0, -pan.radius, 0}));
    const Eigen::Vector2d b = cam.project(pan.toWorld({0, pan.radius, 0}));
    const double angle = std::atan2(a.y() - b.y(), std::abs(b.x() - a.x())) * 180 / kPi;
    EXPECT_NEAR(angle, ai, 0.05);  // image y down: the up-slope end is higher
  }
}

TEST(Camera, ViewNamesAndBadOptions) {
  EXPECT_EQ(parseView("oblique"), View::Oblique);
  EXPECT_STREQ(viewName(View::Side), "side");
  EXPECT_THROW(parseView("top"), std::invalid_argument);
  CameraOptions o;
  o.fovDeg = 0.5;
  EXPECT_THROW(makeCamera(PanPose{}, o, 100, 100), std::invalid_argument);
  o.fovDeg = 30;
  o.distance = -1;
  EXPECT_THROW(makeCamera(PanPose{}, o, 100, 100), std::invalid_argument);
}

}  // namespace
}  // namespace discsim::render
