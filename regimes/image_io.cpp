// SPDX-License-Identifier: MIT
#include "regimes/image_io.h"

#include <cstring>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace discsim {

namespace {

cv::Mat toBgr8(const cv::Mat& decoded, const std::string& what) {
  if (decoded.empty())
    throw std::invalid_argument(what + ": not a readable image (PNG or JPEG expected)");
  if (decoded.cols < kMinImageSide || decoded.rows < kMinImageSide ||
      decoded.cols > kMaxImageSide || decoded.rows > kMaxImageSide)
    throw std::invalid_argument(what + ": image of " + std::to_string(decoded.cols) + " x " +
                                std::to_string(decoded.rows) + " px; each side must be in [" +
                                std::to_string(kMinImageSide) + ", " +
                                std::to_string(kMaxImageSide) + "] px");
  cv::Mat img = decoded;
  if (img.depth() != CV_8U) {
    // 16-bit (or float) to 8 bit: scale the full range of the type onto 0..255.
    const double scale = img.depth() == CV_16U ? 1.0 / 257.0 : img.depth() == CV_32F ? 255.0 : 1.0;
    cv::Mat eight;
    img.convertTo(eight, CV_8U, scale);
    img = eight;
  }
  cv::Mat bgr;
  switch (img.channels()) {
    case 1:
      cv::cvtColor(img, bgr, cv::COLOR_GRAY2BGR);
      break;
    case 3:
      bgr = img;
      break;
    case 4:
      cv::cvtColor(img, bgr, cv::COLOR_BGRA2BGR);
      break;
    default:
      throw std::invalid_argument(what + ": image with " + std::to_string(img.channels()) +
                                  " channels; 1, 3 or 4 expected");
  }
  return bgr;
}

/// Refuses a declared size beyond kMaxImageSide before decoding (a tiny file can declare a huge
/// image); OpenCV's own limit is 2^30 pixels, too large for this tool.
void checkDeclaredPngSize(const std::uint8_t* data, std::size_t size, const std::string& what) {
  if (!isPngSignature(data, size) || size < 24) return;
  auto be32 = [&](std::size_t at) {
    return (std::uint32_t(data[at]) << 24) | (std::uint32_t(data[at + 1]) << 16) |
           (std::uint32_t(data[at + 2]) << 8) | std::uint32_t(data[at + 3]);
  };
  const std::uint32_t w = be32(16), h = be32(20);
  if (w > std::uint32_t(kMaxImageSide) || h > std::uint32_t(kMaxImageSide))
    throw std::invalid_argument(what + ": PNG declares " + std::to_string(w) + " x " +
                                std::to_string(h) + " px; each side must be at most " +
                                std::to_string(kMaxImageSide) + " px");
}

/// JPEG's start-of-image marker followed by the next marker's 0xff.
bool isJpegSignature(const std::uint8_t* data, std::size_t size) {
  return data != nullptr && size >= 3 && data[0] == 0xff && data[1] == 0xd8 && data[2] == 0xff;
}

cv::Mat decode(const std::uint8_t* data, std::size_t size, const std::string& what) {
  if (size == 0 || data == nullptr) throw std::invalid_argument(what + ": empty (no image data)");
  // Only PNG and JPEG reach imdecode: it would hand anything else to whichever of its decoders
  // claims it (DICOM, JPEG 2000, TIFF, ...), and GDCM's DICOM reader aborts the process on a
  // failed assertion for a 132-byte file (fuzz/regressions/fuzz_image_loader/).
  if (!isPngSignature(data, size) && !isJpegSignature(data, size))
    throw std::invalid_argument(what + ": not a readable image (PNG or JPEG expected)");
  checkDeclaredPngSize(data, size, what);
  const cv::Mat buffer(1, static_cast<int>(size), CV_8U, const_cast<std::uint8_t*>(data));
  cv::Mat decoded;
  try {
    decoded = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw std::invalid_argument(what + ": not a readable image (" + e.msg + ")");
  }
  return toBgr8(decoded, what);
}

}  // namespace

bool isPngSignature(const std::uint8_t* data, std::size_t size) {
  static constexpr std::uint8_t kSig[8] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};
  return data != nullptr && size >= 8 && std::memcmp(data, kSig, 8) == 0;
}

cv::Mat loadImageFile(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw std::invalid_argument(path.string() + ": no such image file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path.string() + ": cannot be read");
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  if (bytes.size() > (std::size_t(1) << 31) - 1)
    throw std::invalid_argument(path.string() + ": file larger than 2 GiB");
  return decode(bytes.data(), bytes.size(), path.string());
}

cv::Mat loadImageBytes(const std::uint8_t* data, std::size_t size) {
  if (size > (std::size_t(1) << 31) - 1)
    throw std::invalid_argument("image bytes: more than 2 GiB");
  return decode(data, size, "image bytes");
}

}  // namespace discsim
