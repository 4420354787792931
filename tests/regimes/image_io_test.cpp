// SPDX-License-Identifier: MIT
// regimes/image_io.h: images from files and from bytes, and clear errors for anything else.
#include "regimes/image_io.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

namespace discsim {
namespace {

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(ImageIo, DecodesPngAndJpegToBgr) {
  cv::Mat img(80, 120, CV_8UC3, cv::Scalar(10, 20, 200));
  for (const char* ext : {".png", ".jpg"}) {
    std::vector<uchar> bytes;
    ASSERT_TRUE(cv::imencode(ext, img, bytes));
    const cv::Mat back = loadImageBytes(bytes.data(), bytes.size());
    EXPECT_EQ(back.type(), CV_8UC3);
    EXPECT_EQ(back.cols, 120);
    EXPECT_EQ(back.rows, 80);
    const cv::Vec3b p = back.at<cv::Vec3b>(40, 60);
    EXPECT_NEAR(p[2], 200, 4) << ext;  // red stays red: BGR order kept
    EXPECT_NEAR(p[0], 10, 4) << ext;
  }
  // Grey 16-bit and RGBA become 8-bit BGR.
  cv::Mat grey16(70, 70, CV_16U, cv::Scalar(65535));
  std::vector<uchar> bytes;
  ASSERT_TRUE(cv::imencode(".png", grey16, bytes));
  const cv::Mat g = loadImageBytes(bytes.data(), bytes.size());
  EXPECT_EQ(g.type(), CV_8UC3);
  EXPECT_EQ(g.at<cv::Vec3b>(3, 3)[1], 255);
}

TEST(ImageIo, BadBytesAndFilesAreRefusedNamingThem) {
  EXPECT_NE(errorOf([] { loadImageBytes(nullptr, 0); }).find("empty"), std::string::npos);
  const std::vector<std::uint8_t> junk = {'n', 'o', 't', ' ', 'a', 'n', ' ', 'i', 'm', 'g'};
  EXPECT_NE(errorOf([&] { loadImageBytes(junk.data(), junk.size()); }).find("not a readable image"),
            std::string::npos);
  // A truncated PNG.
  cv::Mat img(100, 100, CV_8UC3, cv::Scalar(1, 2, 3));
  std::vector<uchar> png;
  cv::imencode(".png", img, png);
  EXPECT_NE(errorOf([&] { loadImageBytes(png.data(), 40); }), "<no error>");
  // Too small to hold a pan.
  cv::Mat tiny(20, 20, CV_8UC3);
  std::vector<uchar> small;
  cv::imencode(".png", tiny, small);
  EXPECT_NE(errorOf([&] { loadImageBytes(small.data(), small.size()); }).find("[64, 16384]"),
            std::string::npos);
  // A PNG header declaring 100000 x 100000 px is refused before decoding.
  std::vector<std::uint8_t> huge(png.begin(), png.begin() + 33);
  huge[16] = 0;
  huge[17] = 0x01;
  huge[18] = 0x86;
  huge[19] = 0xa0;
  EXPECT_NE(errorOf([&] { loadImageBytes(huge.data(), huge.size()); }).find("at most"),
            std::string::npos);
  const std::filesystem::path missing = "/nonexistent/photo.jpg";
  EXPECT_NE(errorOf([&] { loadImageFile(missing); }).find("/nonexistent/photo.jpg"),
            std::string::npos);
  const auto text = std::filesystem::temp_directory_path() / "discsim-image-io-test.png";
  std::ofstream(text) << "this is text, not a PNG\n";
  EXPECT_NE(errorOf([&] { loadImageFile(text); }).find(text.string()), std::string::npos);
  std::filesystem::remove(text);
}

TEST(ImageIo, OnlyPngAndJpegReachTheDecoders) {
  // A BMP that OpenCV would decode, and the start of a DICOM file (128-byte preamble, "DICM"):
  // GDCM's reader, behind imdecode, aborted the process on such a file (found by fuzzing).
  const cv::Mat img(80, 80, CV_8UC3, cv::Scalar(1, 2, 3));
  std::vector<uchar> bmp;
  ASSERT_TRUE(cv::imencode(".bmp", img, bmp));
  EXPECT_NE(errorOf([&] { loadImageBytes(bmp.data(), bmp.size()); }).find("PNG or JPEG expected"),
            std::string::npos);
  std::vector<std::uint8_t> dicom(128, '*');
  for (char c : {'D', 'I', 'C', 'M'}) dicom.push_back(static_cast<std::uint8_t>(c));
  EXPECT_NE(
      errorOf([&] { loadImageBytes(dicom.data(), dicom.size()); }).find("PNG or JPEG expected"),
      std::string::npos);
}

}  // namespace
}  // namespace discsim
