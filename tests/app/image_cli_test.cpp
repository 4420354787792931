// SPDX-License-Identifier: MIT
// `discsim classify IMAGE` and `discsim compare` run as the binary: the JSON and figures they
// write, the run-directory form of --sim, and bad input refused with exit code 2 and no file.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "app_test_util.h"
#include "render/png_io.h"

namespace discsim {
namespace {

namespace fs = std::filesystem;
using testutil::TempDir;

int discsim(const std::string& args, const fs::path& stdoutFile = "/dev/null") {
  const std::string cmd = std::string(DISCSIM_BINARY) + " " + args + " > " + stdoutFile.string() +
                          " 2> " + stdoutFile.string() + ".err";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

fs::path render10() {
  return fs::path(DISCSIM_SOURCE_DIR) / "tests" / "regimes" / "data" / "fd5-ai50-rs10.png";
}

nlohmann::json readJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

/// Files in `dir` (any name): nothing half-written may be left behind.
std::vector<std::string> filesIn(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename());
  return names;
}

TEST(ImageCli, ClassifyARenderWritesTheJsonItPrints) {
  TempDir tmp("image-cli-classify");
  const fs::path json = tmp.path() / "c.json", out = tmp.path() / "out";
  fs::create_directories(out);
  ASSERT_EQ(discsim("classify " + render10().string() + " --json " + json.string() + " -o " +
                        out.string(),
                    tmp.path() / "stdout"),
            0)
      << testutil::slurp(tmp.path() / "stdout.err");
  const nlohmann::json j = readJson(json);
  EXPECT_EQ(j["label"], "rolling");
  EXPECT_EQ(j["rotation"], "ccw");
  EXPECT_EQ(j["rotation_source"], "png metadata (discsim front view, RS >= 0: ccw)");
  EXPECT_EQ(j["png_metadata"]["speed_rpm"], 10.0);
  EXPECT_EQ(j["disc"]["source"], "detected");
  const double dep = j["angles"]["departure_angle_deg"].get<double>();
  EXPECT_GT(dep, 90.0);  // the rolling bed at 10 rpm leaves the rim above the horizontal
  EXPECT_LT(dep, 110.0);
  EXPECT_NEAR(j["angles"]["departure_angle_from_horizontal_deg"].get<double>(), dep - 90.0, 1e-9);
  EXPECT_GT(j["angles"]["surface_angle_deg"].get<double>(), 20.0);
  EXPECT_EQ(readJson(tmp.path() / "stdout"), j);
  EXPECT_EQ(readJson(out / "classify.json"), j);
  const render::Image png = render::readPng(out / "classify.png");
  EXPECT_EQ(png.width, 440);
  EXPECT_EQ(filesIn(out).size(), 2u);
}

TEST(ImageCli, ClassifyWithGivenFrame) {
  TempDir tmp("image-cli-frame");
  const fs::path json = tmp.path() / "c.json";
  // The render mirrored: a cw pan, told so.
  cv::Mat img = cv::imread(render10().string());
  cv::flip(img, img, 1);
  const fs::path jpg = tmp.path() / "mirrored.jpg";
  cv::imwrite(jpg.string(), img);
  ASSERT_EQ(discsim("classify " + jpg.string() +
                    " --disc 255.5,255.5,207.6 --down 0 "
                    "--rotation cw --json " +
                    json.string()),
            0);
  const nlohmann::json j = readJson(json);
  EXPECT_EQ(j["disc"]["source"], "--disc");
  EXPECT_EQ(j["rotation"], "cw");
  EXPECT_EQ(j["label"], "rolling");
  EXPECT_GT(j["angles"]["departure_angle_deg"].get<double>(), 90.0);
}

TEST(ImageCli, BadInputExitsWithCode2AndWritesNothing) {
  TempDir tmp("image-cli-bad");
  const fs::path out = tmp.path() / "out";
  fs::create_directories(out);
  const fs::path text = tmp.path() / "notes.png";
  std::ofstream(text) << "not an image\n";
  cv::Mat grey(200, 200, CV_8UC3, cv::Scalar(90, 90, 90));
  const fs::path blank = tmp.path() / "blank.png";
  cv::imwrite(blank.string(), grey);
  cv::Mat pan(300, 300, CV_8UC3, cv::Scalar(10, 10, 10));
  cv::circle(pan, {150, 150}, 120, cv::Scalar(150, 150, 150), cv::FILLED);
  cv::circle(pan, {150, 150}, 100, cv::Scalar(90, 90, 90), cv::FILLED);
  const fs::path empty = tmp.path() / "empty-pan.png";
  cv::imwrite(empty.string(), pan);
  const std::string o = " -o " + out.string() + " --json " + (out / "x.json").string();
  const std::string r10 = render10().string();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"classify " + text.string() + o, "not a readable image"},
      {"classify " + (tmp.path() / "missing.jpg").string() + o, "no such image file"},
      {"classify " + blank.string() + o, "no disc found"},
      {"classify " + empty.string() + o, "no bed found"},
      {"classify " + r10 + " --disc 1,2" + o, "--disc 1,2: expected cx,cy,r"},
      {"classify " + r10 + " --disc 255,255,-3" + o, "--disc 255,255,-3"},
      {"classify " + r10 + " --disc 900,255,200" + o, "inside the image"},
      {"classify " + r10 + " --down 400" + o, "[-360, 360]"},
      {"classify " + r10 + " --rotation left" + o, "--rotation"},
      {"classify " + r10 + " -o " + (tmp.path() / "nowhere").string(), "nowhere"},
      {"compare --photo " + text.string() + " --sim " + r10 + " -o " + out.string(),
       "not a readable image"},
      {"compare --photo " + r10 + " --sim " + tmp.path().string() + " -o " + out.string(),
       "front-photo.png is missing"},
      {"compare --photo " + r10 + " --sim " + r10 + " -o " + (tmp.path() / "nowhere").string(),
       "nowhere"},
      {"compare --photo " + r10 + " --sim " + blank.string() + " -o " + out.string(),
       "no disc found"},
      {"compare --photo " + r10 + " --sim " + r10 + " --photo-down 1000 -o " + out.string(),
       "--photo-down"}};
  for (const auto& [args, message] : cases) {
    SCOPED_TRACE(args);
    EXPECT_EQ(discsim(args, tmp.path() / "stdout"), 2);
    const std::string err = testutil::slurp(tmp.path() / "stdout.err");
    EXPECT_NE(err.find(message), std::string::npos) << err;
    EXPECT_TRUE(filesIn(out).empty());
  }
}

TEST(ImageCli, CompareARunWithAPhotoLikeImage) {
  TempDir tmp("image-cli-compare");
  const fs::path run = tmp.path() / "run", out = tmp.path() / "out";
  fs::create_directories(run);
  fs::create_directories(out);
  fs::copy_file(render10(), run / "front-photo.png");
  std::ofstream(run / "summary.json") << R"({"speed_rpm": 10, "regime": {"label": "rolling"}})";
  // The "photo": the render turned 4 deg, blurred, warmer, as a JPEG.
  cv::Mat img = cv::imread(render10().string());
  const cv::Mat m = cv::getRotationMatrix2D(cv::Point2f(255.5f, 255.5f), 4.0, 1.0);
  cv::warpAffine(img, img, m, img.size());
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
  cv::transform(img, img, cv::Matx33f(0.8f, 0, 0, 0, 1, 0, 0, 0, 1.15f));
  const fs::path photo = tmp.path() / "photo.jpg";
  cv::imwrite(photo.string(), img, {cv::IMWRITE_JPEG_QUALITY, 80});
  ASSERT_EQ(discsim("compare --photo " + photo.string() + " --photo-down 4 --sim " + run.string() +
                        " -o " + out.string(),
                    tmp.path() / "stdout"),
            0)
      << testutil::slurp(tmp.path() / "stdout.err");
  const nlohmann::json j = readJson(out / "compare.json");
  EXPECT_EQ(j["sim_particle_label"], "rolling");
  EXPECT_EQ(j["photo_label"], "rolling");
  EXPECT_EQ(j["sim_label"], "rolling");
  EXPECT_TRUE(j["regime_agree"].get<bool>());
  EXPECT_GT(j["iou"].get<double>(), 0.9);
  EXPECT_LT(std::abs(j["departure_diff_deg"].get<double>()), 2.0);
  EXPECT_LT(std::abs(j["surface_angle_diff_deg"].get<double>()), 2.0);
  EXPECT_EQ(j["photo"]["rotation_source"], "inferred from the bed's shift towards the rising side");
  const render::Image fig = render::readPng(out / "compare.png");
  EXPECT_EQ(fig.width, 3 * 440);
  EXPECT_EQ(filesIn(out).size(), 2u);
}

TEST(ImageCli, ClassifyRunDirectoryIsTheParticleClassifiers) {
  TempDir tmp("image-cli-rundir");
  EXPECT_EQ(discsim("classify " + tmp.path().string(), tmp.path() / "stdout"), 2);
}

}  // namespace
}  // namespace discsim
