// SPDX-License-Identifier: MIT
// The image classifier on discsim renders of real runs (tests/regimes/data, 512 px front
// photo views of FD 5 %, AI 50 deg runs, see data/README.md) and on the same renders perturbed
// to look like photographs: sensor noise, blur, a colour cast, a brightness shift, vignetting,
// the camera turned +-5 deg, a slight perspective, another scale, JPEG compression. Each must
// give the clean render's label and a departure angle within 2 deg of it, with the disc
// detected (no --disc) and the rotation inferred from the bed (no metadata: OpenCV decoding).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "regimes/image_io.h"
#include "regimes/image_regime.h"
#include "regimes/mask_compare.h"

namespace discsim {
namespace {

namespace fs = std::filesystem;

fs::path asset(const std::string& name) {
  return fs::path(DISCSIM_SOURCE_DIR) / "tests" / "regimes" / "data" / name;
}

struct Perturbation {
  std::string name;
  std::function<cv::Mat(const cv::Mat&)> apply;
  double downDeg = 0.0;  ///< where the lowest rim point ends up (the photographer knows)
};

cv::Mat addNoise(const cv::Mat& img, double sigma) {
  cv::Mat noise(img.size(), CV_32FC3);
  cv::RNG rng(12345);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, sigma);
  cv::Mat f;
  img.convertTo(f, CV_32FC3);
  f += noise;
  cv::Mat out;
  f.convertTo(out, CV_8UC3);
  return out;
}

cv::Mat rotate(const cv::Mat& img, double deg) {
  // OpenCV: a positive angle turns the picture counter-clockwise as displayed.
  const cv::Mat m =
      cv::getRotationMatrix2D(cv::Point2f(0.5f * (img.cols - 1), 0.5f * (img.rows - 1)), deg, 1.0);
  cv::Mat out;
  cv::warpAffine(img, out, m, img.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                 cv::Scalar(10, 10, 12));
  return out;
}

std::vector<Perturbation> perturbations() {
  std::vector<Perturbation> p;
  p.push_back({"noise sigma 8", [](const cv::Mat& m) { return addNoise(m, 8.0); }});
  p.push_back({"blur sigma 1.5 px", [](const cv::Mat& m) {
                 cv::Mat o;
                 cv::GaussianBlur(m, o, cv::Size(0, 0), 1.5);
                 return o;
               }});
  p.push_back({"warm colour cast", [](const cv::Mat& m) {
                 cv::Mat o;
                 cv::transform(m, o, cv::Matx33f(0.75f, 0, 0, 0, 0.95f, 0, 0, 0, 1.2f));
                 return o;
               }});
  p.push_back({"brighter +40 and contrast 0.8", [](const cv::Mat& m) {
                 cv::Mat o;
                 m.convertTo(o, -1, 0.8, 40.0);
                 return o;
               }});
  p.push_back({"darker x0.6", [](const cv::Mat& m) {
                 cv::Mat o;
                 m.convertTo(o, -1, 0.6, 0.0);
                 return o;
               }});
  p.push_back({"vignetting", [](const cv::Mat& m) {
                 cv::Mat o = m.clone();
                 const double c = 0.5 * (m.cols - 1), r2 = c * c * 2;
                 for (int y = 0; y < m.rows; ++y)
                   for (int x = 0; x < m.cols; ++x) {
                     const double k = 1.0 - 0.6 * ((x - c) * (x - c) + (y - c) * (y - c)) / r2;
                     auto& px = o.at<cv::Vec3b>(y, x);
                     for (int ch = 0; ch < 3; ++ch) px[ch] = cv::saturate_cast<uchar>(px[ch] * k);
                   }
                 return o;
               }});
  p.push_back({"turned +5 deg", [](const cv::Mat& m) { return rotate(m, 5.0); }, 5.0});
  p.push_back({"turned -5 deg", [](const cv::Mat& m) { return rotate(m, -5.0); }, -5.0});
  p.push_back({"slight perspective (top 3 % narrower)", [](const cv::Mat& m) {
                 const float w = float(m.cols - 1), h = float(m.rows - 1), d = 0.015f * w;
                 const cv::Point2f src[4] = {{0, 0}, {w, 0}, {w, h}, {0, h}};
                 const cv::Point2f dst[4] = {{d, 0}, {w - d, 0}, {w, h}, {0, h}};
                 cv::Mat o;
                 cv::warpPerspective(m, o, cv::getPerspectiveTransform(src, dst), m.size(),
                                     cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(10, 10, 12));
                 return o;
               }});
  p.push_back({"scaled 0.6 and padded", [](const cv::Mat& m) {
                 cv::Mat s;
                 cv::resize(m, s, cv::Size(), 0.6, 0.6, cv::INTER_AREA);
                 cv::Mat o(int(m.rows * 0.8), int(m.cols * 0.9), CV_8UC3, cv::Scalar(30, 28, 25));
                 s.copyTo(o(cv::Rect(40, 20, s.cols, s.rows)));
                 return o;
               }});
  p.push_back({"scaled 1.7", [](const cv::Mat& m) {
                 cv::Mat o;
                 cv::resize(m, o, cv::Size(), 1.7, 1.7, cv::INTER_CUBIC);
                 return o;
               }});
  p.push_back({"JPEG quality 60", [](const cv::Mat& m) {
                 std::vector<uchar> bytes;
                 cv::imencode(".jpg", m, bytes, {cv::IMWRITE_JPEG_QUALITY, 60});
                 return loadImageBytes(bytes.data(), bytes.size());
               }});
  p.push_back({"all of noise, blur, cast, vignetting, turned 3 deg",
               [](const cv::Mat& m) {
                 cv::Mat o;
                 cv::GaussianBlur(m, o, cv::Size(0, 0), 1.0);
                 cv::transform(o, o, cv::Matx33f(0.85f, 0, 0, 0, 1.0f, 0, 0, 0, 1.1f));
                 o = addNoise(rotate(o, 3.0), 6.0);
                 return o;
               },
               3.0});
  return p;
}

struct Case {
  const char* file;
  FlowRegime label;
};

class RenderTest : public ::testing::TestWithParam<Case> {};

TEST_P(RenderTest, CleanRenderHasTheRunsRegimeAndPhotoLikeVersionsAgree) {
  const Case c = GetParam();
  const cv::Mat clean = loadImageFile(asset(c.file));
  const ImageClassification ref = classifyImage(clean, {});
  ASSERT_TRUE(ref.detection.has_value());
  // The render's base circle: R = 0.175 m seen from 1.224 m with a 20 deg field of view
  // fills 0.4055 of the 512 px side (render/camera.cpp).
  EXPECT_NEAR(ref.frame.disc.r, 207.6, 2.0);
  EXPECT_NEAR(ref.frame.disc.cx, 255.5, 1.5);
  EXPECT_NEAR(ref.frame.disc.cy, 255.5, 1.5);
  EXPECT_EQ(ref.frame.rotation, Rotation::Ccw);  // discsim's front view, RS > 0
  EXPECT_EQ(ref.regime.label, c.label) << c.file;
  const double dep = ref.regime.angles.departureFromLowestDeg;
  for (const Perturbation& p : perturbations()) {
    SCOPED_TRACE(std::string(c.file) + ", " + p.name);
    ImageClassifyOptions options;
    options.downDeg = p.downDeg;
    const ImageClassification got = classifyImage(p.apply(clean), options);
    EXPECT_EQ(got.regime.label, c.label);
    EXPECT_EQ(got.frame.rotation, Rotation::Ccw);
    if (std::isfinite(dep)) {
      EXPECT_NEAR(got.regime.angles.departureFromLowestDeg, dep, 2.0);
    }
    EXPECT_GT(maskIoU(got.segmentation.bed, ref.segmentation.bed), 0.85);
  }
}

INSTANTIATE_TEST_SUITE_P(Runs, RenderTest,
                         ::testing::Values(Case{"fd5-ai50-rs10.png", FlowRegime::Rolling},
                                           Case{"fd5-ai50-rs40.png", FlowRegime::Cascading}));

TEST(RenderTest, MirroredRenderIsAClockwisePanWithTheSameAngles) {
  const cv::Mat clean = loadImageFile(asset("fd5-ai50-rs10.png"));
  cv::Mat mirrored;
  cv::flip(clean, mirrored, 1);
  const ImageClassification ref = classifyImage(clean, {});
  const ImageClassification got = classifyImage(mirrored, {});
  EXPECT_TRUE(got.rotationInferred);
  EXPECT_EQ(got.frame.rotation, Rotation::Cw);
  EXPECT_NEAR(got.regime.angles.departureFromLowestDeg, ref.regime.angles.departureFromLowestDeg,
              1.0);
  EXPECT_GT(maskIoU(got.segmentation.bed, ref.segmentation.bed), 0.95);
}

TEST(RenderTest, UpsideDownPhotoWithDownGivenMeasuresTheSame) {
  const cv::Mat clean = loadImageFile(asset("fd5-ai50-rs10.png"));
  cv::Mat turned;
  cv::rotate(clean, turned, cv::ROTATE_180);
  ImageClassifyOptions options;
  options.downDeg = 180.0;
  const ImageClassification ref = classifyImage(clean, {});
  const ImageClassification got = classifyImage(turned, options);
  EXPECT_EQ(got.frame.rotation, Rotation::Ccw);  // turning a picture keeps its handedness
  EXPECT_NEAR(got.regime.angles.departureFromLowestDeg, ref.regime.angles.departureFromLowestDeg,
              1.0);
}

TEST(RenderTest, GivenDiscSkipsDetection) {
  const cv::Mat clean = loadImageFile(asset("fd5-ai50-rs10.png"));
  ImageClassifyOptions options;
  options.disc = DiscCircle{255.5, 255.5, 207.6};
  const ImageClassification got = classifyImage(clean, options);
  EXPECT_FALSE(got.detection.has_value());
  EXPECT_NEAR(got.regime.angles.departureFromLowestDeg,
              classifyImage(clean, {}).regime.angles.departureFromLowestDeg, 1.0);
}

/// A drawn pan (outline radius 180 px, base radius 150 px, centre (200, 200)) holding a packed
/// bed of beads (5.4 px, the study's d/R) filling the segment between rim angles -30 and 110
/// deg, and `thrown` beads scattered over the empty part above the bed's shoulder.
cv::Mat drawnPan(int thrown) {
  cv::Mat img(400, 400, CV_8UC3, cv::Scalar(12, 12, 12));
  const cv::Point2d c(200, 200);
  cv::circle(img, c, 180, cv::Scalar(150, 150, 150), cv::FILLED, cv::LINE_AA);
  cv::circle(img, c, 150, cv::Scalar(95, 95, 95), cv::FILLED, cv::LINE_AA);
  const double R = 150, r = 2.7, kRad = M_PI / 180;
  auto at = [&](double phiDeg, double rho) {  // ccw image, lowest point at the bottom
    return cv::Point2d(c.x + R * rho * std::sin(phiDeg * kRad),
                       c.y + R * rho * std::cos(phiDeg * kRad));
  };
  auto bead = [&](const cv::Point2d& p) {
    // Shaded glass: a dark edge, a lighter body, a highlight (the gaps and shading that make a
    // packed bed textured).
    cv::circle(img, p, 3, cv::Scalar(70, 75, 72), cv::FILLED, cv::LINE_AA);
    cv::circle(img, p, 2, cv::Scalar(185, 195, 190), cv::FILLED, cv::LINE_AA);
    cv::circle(img, p + cv::Point2d(-1, -1), 1, cv::Scalar(250, 250, 250), cv::FILLED);
  };
  const cv::Point2d a = at(-30, 1), b = at(110, 1), mid = at(40, 1);
  auto side = [&](const cv::Point2d& p) {
    return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
  };
  for (double y = 0; y < 400; y += 2 * r * 0.866)
    for (double x = std::fmod(y, 4 * r * 0.866) < 1 ? 0 : r; x < 400; x += 2 * r) {
      const cv::Point2d p(x, y);
      if (std::hypot(p.x - c.x, p.y - c.y) <= R - r && side(p) * side(mid) > 0) bead(p);
    }
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> phi(115, 200), rho(0.35, 0.85);
  std::vector<cv::Point2d> placed;
  while (static_cast<int>(placed.size()) < thrown) {
    const cv::Point2d p = at(phi(rng), rho(rng));
    if (side(p) * side(mid) > -2 * R * 12) continue;  // keep clear of the bed's surface
    bool apart = true;
    for (const auto& q : placed) apart = apart && std::hypot(p.x - q.x, p.y - q.y) > 4 * r;
    if (!apart) continue;
    placed.push_back(p);
    bead(p);
  }
  return img;
}

TEST(DrawnPan, PackedBedIsRollingAndAThrownCurtainIsCataracting) {
  const ImageClassification packed = classifyImage(drawnPan(0), {});
  EXPECT_NEAR(packed.frame.disc.r, 150.0, 1.5);
  EXPECT_EQ(packed.regime.label, FlowRegime::Rolling);
  EXPECT_NEAR(packed.regime.angles.departureFromLowestDeg, 110.0, 2.0);
  EXPECT_NEAR(packed.regime.angles.arcStartDeg, -30.0, 2.0);
  EXPECT_LT(packed.regime.features.thrownArea, 0.5 * kThrownMin);
  // 60 beads in flight over the shoulder, a few bead diameters apart.
  const ImageClassification thrown = classifyImage(drawnPan(60), {});
  EXPECT_EQ(thrown.regime.label, FlowRegime::Cataracting);
  EXPECT_GT(thrown.regime.features.thrownArea, kThrownMin);
  EXPECT_NEAR(thrown.regime.angles.departureFromLowestDeg, 110.0, 2.0);
}

TEST(ImageErrors, NoDiscAndNoBedAreClearErrors) {
  // Uniform grey: no circle at all.
  const cv::Mat grey(300, 300, CV_8UC3, cv::Scalar(128, 128, 128));
  try {
    classifyImage(grey, {});
    FAIL() << "no error for a uniform image";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no disc found"), std::string::npos) << e.what();
  }
  // An empty pan: a smooth disc on a dark background.
  cv::Mat pan(400, 400, CV_8UC3, cv::Scalar(12, 12, 12));
  cv::circle(pan, cv::Point(200, 200), 160, cv::Scalar(150, 150, 150), cv::FILLED, cv::LINE_AA);
  cv::circle(pan, cv::Point(200, 200), 130, cv::Scalar(95, 95, 95), cv::FILLED, cv::LINE_AA);
  const cv::Mat noisyPan = [&] {
    cv::Mat n(pan.size(), CV_8UC3);
    cv::randn(n, 0, 3);
    return cv::Mat(pan + n);
  }();
  try {
    const ImageClassification c = classifyImage(noisyPan, {});
    FAIL() << "no error for an empty pan; found a bed of " << c.regime.features.bedFraction;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no bed found"), std::string::npos) << e.what();
  }
  // The empty pan's disc is found: the base's edge inside the outline.
  const DiscDetection d = detectDisc(pan);
  EXPECT_TRUE(d.innerEdge);
  EXPECT_NEAR(d.disc.r, 130.0, 2.0);
  EXPECT_NEAR(d.outline.r, 160.0, 2.0);
}

}  // namespace
}  // namespace discsim
