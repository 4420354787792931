// SPDX-License-Identifier: MIT
// Loading the images the image classifier reads (renders and photographs): PNG and JPEG, decoded
// by OpenCV's imgcodecs, from a file or from bytes in memory (the fuzzer's entry point). Anything
// else is refused by its signature before OpenCV sees it. Pixels are returned as 8-bit BGR
// (OpenCV's order); an alpha channel is dropped and a grey or 16-bit image converted.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>

namespace discsim {

/// Smallest and largest accepted side of an image (unit: pixels).
inline constexpr int kMinImageSide = 64;
inline constexpr int kMaxImageSide = 16384;

/// Reads an image file. Throws std::invalid_argument naming the path when it does not exist, is
/// not a decodable PNG or JPEG image or has a side outside [kMinImageSide, kMaxImageSide].
cv::Mat loadImageFile(const std::filesystem::path& path);

/// Decodes an image held in memory (`size` bytes at `data`; `data` may be null when size is 0).
/// Throws std::invalid_argument as loadImageFile does ("image bytes" in place of the path).
cv::Mat loadImageBytes(const std::uint8_t* data, std::size_t size);

/// True when the bytes start with the PNG signature.
bool isPngSignature(const std::uint8_t* data, std::size_t size);

}  // namespace discsim
