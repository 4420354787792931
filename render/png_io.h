// SPDX-License-Identifier: MIT
// RGBA images and PNG files (libpng), with text chunks for the case parameters and the time.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace discsim::render {

/// 8-bit RGBA pixels, rows from the top of the image down.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;  ///< 4 bytes per pixel (width * height * 4)

  Image() = default;
  Image(int w, int h) : width(w), height(h), rgba(static_cast<std::size_t>(w) * h * 4, 0) {}
  const std::uint8_t* at(int x, int y) const {
    return &rgba[(static_cast<std::size_t>(y) * width + x) * 4];
  }
  std::uint8_t* at(int x, int y) { return &rgba[(static_cast<std::size_t>(y) * width + x) * 4]; }
};

/// A PNG tEXt/iTXt chunk: keyword (1..79 Latin-1 characters) and UTF-8 text.
using TextChunk = std::pair<std::string, std::string>;

/// Writes `image` as an 8-bit RGBA PNG with the text chunks (iTXt, UTF-8), atomically (a
/// temporary file beside `path`, renamed when complete). Throws std::invalid_argument for an
/// empty image or a bad keyword, std::runtime_error naming the path when it cannot be written.
void writePng(const std::filesystem::path& path, const Image& image,
              const std::vector<TextChunk>& text = {});

/// The largest image readPng accepts (width * height): 2^28 pixels, 1 GiB of RGBA.
inline constexpr std::uint64_t kMaxPngPixels = std::uint64_t{1} << 28;

/// Reads any PNG as 8-bit RGBA (and its text chunks into `text` if not null). Throws
/// std::runtime_error naming the path if it is not a readable PNG, or if its header declares more
/// pixels than kMaxPngPixels or than its compressed data could hold.
Image readPng(const std::filesystem::path& path, std::vector<TextChunk>* text = nullptr);
/// readPng of the `size` bytes at `data` (a PNG file's contents); `name` goes into the messages.
Image readPngBytes(const std::uint8_t* data, std::size_t size,
                   std::vector<TextChunk>* text = nullptr, const std::string& name = "PNG data");

}  // namespace discsim::render
