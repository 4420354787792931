// SPDX-License-Identifier: MIT
// The renderer on deterministic scenes of known geometry, headless (OSMesa, no display): the
// rim's circle where the camera model puts it, a bead's pixel area against the exact area of a
// sphere's perspective projection, occlusion, the overlays, and a golden image.
#include "render/renderer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numbers>

#include "render/gl_context.h"
#include "render/png_io.h"

namespace discsim::render {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;

// The clear colour of the renderer (0.045, 0.047, 0.052 written as bytes, no gamma).
bool isBackground(const std::uint8_t* p) {
  return std::abs(p[0] - 11) <= 2 && std::abs(p[1] - 12) <= 2 && std::abs(p[2] - 13) <= 2;
}

Renderer& sharedRenderer() {
  static Renderer renderer;
  return renderer;
}

RenderOptions bare(int size) {
  RenderOptions o;
  o.width = o.height = size;
  o.overlays = false;
  return o;
}

TEST(Renderer, ContextIsOpenGl33CoreOrLater) {
  const std::string d = sharedRenderer().description();
  int major = 0, minor = 0;
  ASSERT_EQ(std::sscanf(d.c_str(), "OpenGL %d.%d", &major, &minor), 2) << d;
  EXPECT_GE(major * 10 + minor, 33) << d;
}

TEST(Renderer, RimCircleLandsWhereTheCameraModelPutsIt) {
  Scene scene;  // the pan alone, tilted and turned
  scene.pan.inclination = 50.0 * kPi / 180.0;
  scene.pan.spinAngle = 0.7;
  scene.pan.origin = {0.01, -0.02, 0.03};
  RenderOptions options = bare(512);
  const Image img = sharedRenderer().render(scene, options);
  const Camera cam = makeCamera(scene.pan, options.camera, 512, 512);
  const double outer = scene.pan.radius + 2 * scene.pan.lipRadius;
  const Eigen::Vector2d centre = cam.project(scene.pan.toWorld({0, 0, scene.pan.depth}));
  for (int k = 0; k < 24; ++k) {
    const double phi = 2 * kPi * k / 24;
    const Eigen::Vector2d edge = cam.project(
        scene.pan.toWorld({outer * std::cos(phi), outer * std::sin(phi), scene.pan.depth}));
    const Eigen::Vector2d dir = (edge - centre).normalized();
    // The pan's silhouette along the ray from the lip's centre: the last pixel that is not
    // background, scanned in quarter pixels.
    double last = 0.0;
    for (double s = 0.0; s < 400.0; s += 0.25) {
      const Eigen::Vector2d q = centre + s * dir;
      const int x = static_cast<int>(std::floor(q.x())), y = static_cast<int>(std::floor(q.y()));
      if (x < 0 || y < 0 || x >= 512 || y >= 512) break;
      if (!isBackground(img.at(x, y))) last = s;
    }
    EXPECT_NEAR(last, (edge - centre).norm(), 1.0) << "at " << phi * 180 / kPi << " deg";
  }
  // The lowest point of the rim (world z) is at the bottom centre of the front view.
  const Eigen::Vector2d lowest = cam.project(scene.pan.toWorld({0, -outer, scene.pan.depth}));
  EXPECT_NEAR(lowest.x(), centre.x(), 1e-6);
  EXPECT_GT(lowest.y(), 500.0);
  EXPECT_FALSE(isBackground(img.at(256, static_cast<int>(lowest.y()) - 2)));
  EXPECT_TRUE(isBackground(img.at(256, 511)));
}

/// Area (px^2) of the perspective image of a sphere of radius r whose centre is at distance d
/// from the eye, at angle beta off the optical axis, for a focal length f (px): the view cone
/// of half-angle alpha = asin(r / d) cuts the image plane in an ellipse; with
/// (v . c)^2 = cos^2(alpha) |v|^2 for v = (x, y, f), c = (sin beta, 0, cos beta), completing the
/// square gives A = pi f^2 sin^2(alpha) cos(alpha) / (cos^2(alpha) - sin^2(beta))^(3/2)
/// (= pi f^2 tan^2(alpha) on the axis).
double sphereImageArea(double r, double d, double beta, double f) {
  const double sa = r / d, ca = std::sqrt(1 - sa * sa), sb = std::sin(beta);
  return kPi * f * f * sa * sa * ca / std::pow(ca * ca - sb * sb, 1.5);
}

TEST(Renderer, BeadPixelAreaMatchesTheProjectedSphereWithin2Percent) {
  const RenderOptions options = [] {
    RenderOptions o = bare(1024);
    o.drawPan = false;
    return o;
  }();
  const PanPose pan;
  const Camera cam = makeCamera(pan, options.camera, 1024, 1024);
  const Eigen::Vector3d forward = (cam.target - cam.eye).normalized();
  for (const Eigen::Vector3d& local :
       {Eigen::Vector3d(0, 0, 0.02), Eigen::Vector3d(0.1, -0.08, 0.01),
        Eigen::Vector3d(-0.12, 0.1, 0.15)}) {
    Scene scene;
    scene.position = {pan.toWorld(local)};
    scene.radius = {0.02};
    const Image img = sharedRenderer().render(scene, options);
    long covered = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) covered += isBackground(img.at(x, y)) ? 0 : 1;
    const Eigen::Vector3d toCentre = scene.position[0] - cam.eye;
    const double beta = std::acos(toCentre.normalized().dot(forward));
    const double expected = sphereImageArea(0.02, toCentre.norm(), beta, cam.focalPixels());
    EXPECT_NEAR(covered / expected, 1.0, 0.02)
        << "bead at pan (" << local.transpose() << "), beta " << beta * 180 / kPi << " deg";
  }
}

/// Pixels whose red clearly exceeds blue, and the reverse.
std::pair<long, long> redAndBlue(const Image& img) {
  long red = 0, blue = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const auto* p = img.at(x, y);
      if (p[0] > p[2] + 40) ++red;
      if (p[2] > p[0] + 40) ++blue;
    }
  return {red, blue};
}

TEST(Renderer, BeadHiddenBehindAnotherIsNotDrawn) {
  RenderOptions options = bare(256);
  options.drawPan = false;
  options.coloring = Coloring::Speed;
  options.speedMax = 1.0;
  const PanPose pan;
  const Camera cam = makeCamera(pan, options.camera, 256, 256);
  // On one line of sight: the near bead slow (blue on the scale), the far one fast (red), as
  // large: its image is smaller, entirely behind the near one.
  const Eigen::Vector3d sight = (pan.toWorld({0.05, 0.03, 0.0}) - cam.eye).normalized();
  const Eigen::Vector3d nearBead = cam.eye + 1.0 * sight, farBead = cam.eye + 1.1 * sight;
  Scene farOnly;
  farOnly.position = {farBead};
  farOnly.radius = {0.03};
  farOnly.velocity = {Eigen::Vector3d(0.9, 0, 0)};
  const auto [farRed, farBlue] = redAndBlue(sharedRenderer().render(farOnly, options));
  EXPECT_GT(farRed, 100);  // drawn when alone
  for (bool nearFirst : {true, false}) {
    Scene both;
    both.position = nearFirst ? std::vector{nearBead, farBead} : std::vector{farBead, nearBead};
    both.radius = {0.03, 0.03};
    both.velocity = nearFirst ? std::vector{Eigen::Vector3d(0.15, 0, 0), farOnly.velocity[0]}
                              : std::vector{farOnly.velocity[0], Eigen::Vector3d(0.15, 0, 0)};
    const auto [red, blue] = redAndBlue(sharedRenderer().render(both, options));
    EXPECT_EQ(red, 0) << (nearFirst ? "near bead first" : "far bead first");
    EXPECT_GT(blue, 100);
  }
}

TEST(Renderer, SpeedColoringDrawsItsColourBarAndPhotoDoesNot) {
  Scene scene;
  RenderOptions options;
  options.width = options.height = 256;
  options.coloring = Coloring::Speed;
  const Image speed = sharedRenderer().render(scene, options);
  options.coloring = Coloring::Photo;
  const Image photo = sharedRenderer().render(scene, options);
  // The bar is in the top right corner: saturated colours only the speed image has there.
  auto saturated = [](const Image& img) {
    long n = 0;
    for (int y = 0; y < img.height / 2; ++y)
      for (int x = img.width * 3 / 4; x < img.width; ++x) {
        const auto* p = img.at(x, y);
        const int hi = std::max({p[0], p[1], p[2]}), lo = std::min({p[0], p[1], p[2]});
        n += hi - lo > 80 ? 1 : 0;
      }
    return n;
  };
  EXPECT_GT(saturated(speed), 200);
  EXPECT_EQ(saturated(photo), 0);
}

TEST(Renderer, PngCarriesTimeViewAndSceneMetadata) {
  Scene scene;
  scene.time = 1.25;
  scene.metadata = {{"discsim.speed_rpm", "40"}};
  RenderOptions options = bare(64);
  options.camera.view = View::Oblique;
  const fs::path out =
      fs::temp_directory_path() / ("discsim-render-meta-" + std::to_string(::getpid()) + ".png");
  renderToPng(sharedRenderer(), scene, options, out);
  std::vector<TextChunk> text;
  const Image img = readPng(out, &text);
  fs::remove(out);
  EXPECT_EQ(img.width, 64);
  auto value = [&](const std::string& key) {
    for (const auto& [k, v] : text)
      if (k == key) return v;
    return std::string("<missing>");
  };
  EXPECT_EQ(value("discsim.time_s"), "1.250000");
  EXPECT_EQ(value("discsim.view"), "oblique");
  EXPECT_EQ(value("discsim.coloring"), "photo");
  EXPECT_EQ(value("discsim.speed_rpm"), "40");
  EXPECT_EQ(value("Software"), "discsim");
}

TEST(Renderer, BadSceneOrOptionsAreRefused) {
  Scene scene;
  scene.position = {Eigen::Vector3d::Zero()};
  EXPECT_THROW(sharedRenderer().render(scene, bare(64)), std::invalid_argument);  // no radius
  scene.radius = {-1.0};
  EXPECT_THROW(sharedRenderer().render(scene, bare(64)), std::invalid_argument);
  scene.radius = {0.003};
  EXPECT_THROW(sharedRenderer().render(scene, bare(8)), std::invalid_argument);
  RenderOptions wide = bare(64);
  wide.camera.fovDeg = 170;
  EXPECT_THROW(sharedRenderer().render(scene, wide), std::invalid_argument);
}

// The golden image: a fixed bed in the oblique view, photo colouring, 128 x 128, no text (fonts
// are not part of what it checks). To regenerate it after a deliberate change of the look, run
//   DISCSIM_UPDATE_GOLDEN=1 ./build/tests/render_tests --gtest_filter='*Golden*'
// and look at tests/render/golden/oblique-photo-128.png before committing it.
// Tolerance: llvmpipe's results do not depend on its thread count (LP_NUM_THREADS=1, 2, 8 give
// identical bytes on this machine), but its code generation follows the CPU's vector width, so
// rounding may differ by a level or two elsewhere, and a pixel centre right on a silhouette may
// flip: every channel within 6 of 255 on at least 99.5 % of the pixels, and the mean absolute
// difference below 1 level.
Scene goldenScene() {
  Scene scene;
  scene.pan.inclination = 50.0 * kPi / 180.0;
  scene.pan.angularSpeed = 2.0;
  scene.pan.spinAngle = 0.4;
  const double r = 3.175e-3 * 2;  // beads twice the real size so that they show at 128 px
  for (int layer = 0; layer < 3; ++layer)
    for (double x = -0.15; x <= 0.15; x += 2.1 * r)
      for (double y = -0.165; y <= -0.09; y += 2.1 * r) {
        const Eigen::Vector3d local(x + layer * r, y + layer * r, r + layer * 1.7 * r);
        if (std::hypot(local.x(), local.y()) > scene.pan.radius - r) continue;
        scene.position.push_back(scene.pan.toWorld(local));
        scene.radius.push_back(r);
      }
  return scene;
}

TEST(Renderer, GoldenImageWithinPerPixelTolerance) {
  RenderOptions options = bare(128);
  options.camera.view = View::Oblique;
  const Image img = sharedRenderer().render(goldenScene(), options);
  const fs::path golden =
      fs::path(DISCSIM_SOURCE_DIR) / "tests" / "render" / "golden" / "oblique-photo-128.png";
  if (std::getenv("DISCSIM_UPDATE_GOLDEN")) {
    fs::create_directories(golden.parent_path());
    writePng(golden, img);
    GTEST_SKIP() << "wrote " << golden;
  }
  const Image ref = readPng(golden);
  ASSERT_EQ(ref.width, img.width);
  ASSERT_EQ(ref.height, img.height);
  long off = 0;
  double sum = 0;
  for (std::size_t k = 0; k < img.rgba.size(); k += 4) {
    int worst = 0;
    for (int c = 0; c < 3; ++c) {
      const int d = std::abs(img.rgba[k + c] - ref.rgba[k + c]);
      worst = std::max(worst, d);
      sum += d;
    }
    off += worst > 6 ? 1 : 0;
  }
  const double pixels = static_cast<double>(img.width) * img.height;
  EXPECT_LE(off, 0.005 * pixels);
  EXPECT_LT(sum / (3 * pixels), 1.0);
  // And it is not blank: beads, pan and background all there.
  long background = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) background += isBackground(img.at(x, y)) ? 1 : 0;
  EXPECT_GT(background, 0.05 * pixels);
  EXPECT_LT(background, 0.9 * pixels);
}

}  // namespace
}  // namespace discsim::render
