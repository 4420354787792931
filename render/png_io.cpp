// SPDX-License-Identifier: MIT
// libpng's classic interface reports errors by longjmp: the setjmp and the libpng calls live in
// functions that hold no C++ object (encodeRows, readChunks), so a longjmp skips no destructor.
#include "render/png_io.h"

#include <png.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace discsim::render {
namespace {

namespace fs = std::filesystem;

void appendBytes(png_structp png, png_bytep data, png_size_t length) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + length);
}
void flushNothing(png_structp) {}

/// The libpng calls of an encode, in a frame of their own that holds no C++ object: the rows and
/// text chunks are prepared by the caller.
bool encodeRows(png_structp png, png_infop info, int width, int height, png_bytepp rows,
                png_textp chunks, int nChunks, std::vector<std::uint8_t>* out) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_write_fn(png, out, appendBytes, flushNothing);
  png_set_IHDR(png, info, width, height, 8, PNG_COLOR_TYPE_RGB_ALPHA, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 3);  // 1024^2 px in ~0.1 s; level 6 takes 4x longer for 10 % less
  if (nChunks > 0) png_set_text(png, info, chunks, nChunks);
  png_set_rows(png, info, rows);
  png_write_png(png, info, PNG_TRANSFORM_IDENTITY, nullptr);
  return true;
}

/// Encodes into `out`; false if libpng failed.
bool encode(const Image& image, const std::vector<TextChunk>& text,
            std::vector<std::uint8_t>* out) {
  std::vector<png_text> chunks(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    std::memset(&chunks[i], 0, sizeof(png_text));
    chunks[i].compression = PNG_ITXT_COMPRESSION_NONE;
    chunks[i].key = const_cast<char*>(text[i].first.c_str());
    chunks[i].text = const_cast<char*>(text[i].second.c_str());
    chunks[i].itxt_length = text[i].second.size();
  }
  std::vector<png_bytep> rows(image.height);
  for (int y = 0; y < image.height; ++y) rows[y] = const_cast<png_bytep>(image.at(0, y));
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  const bool ok = info && encodeRows(png, info, image.width, image.height, rows.data(),
                                     chunks.data(), static_cast<int>(chunks.size()), out);
  png_destroy_write_struct(&png, &info);
  return ok;
}

/// The libpng calls of reading text chunks (no C++ object in this frame).
bool readChunks(png_structp png, png_infop info, std::FILE* file, png_textp* chunks, int* n) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_init_io(png, file);
  png_read_png(png, info, PNG_TRANSFORM_IDENTITY, nullptr);
  *n = png_get_text(png, info, chunks, nullptr);
  return true;
}

/// Reads the text chunks of `file` into `text`; false if it is not a PNG.
bool readText(std::FILE* file, std::vector<TextChunk>* text) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  png_textp chunks = nullptr;
  int n = 0;
  const bool ok = info && readChunks(png, info, file, &chunks, &n);
  for (int i = 0; ok && i < n; ++i)
    text->emplace_back(chunks[i].key, chunks[i].text ? chunks[i].text : "");
  png_destroy_read_struct(&png, &info, nullptr);
  return ok;
}

}  // namespace

void writePng(const fs::path& path, const Image& image, const std::vector<TextChunk>& text) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgba.size() != static_cast<std::size_t>(image.width) * image.height * 4)
    throw std::invalid_argument("writePng: empty image or pixel count != width * height");
  for (const TextChunk& t : text)
    if (t.first.empty() || t.first.size() > 79)
      throw std::invalid_argument("writePng: PNG text keyword '" + t.first +
                                  "' must be 1..79 characters");
  std::vector<std::uint8_t> bytes;
  if (!encode(image, text, &bytes))
    throw std::runtime_error("cannot write " + path.string() + ": libpng could not encode it");
  static std::atomic<unsigned> counter{0};
  const fs::path tmp =
      path.string() + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (out)
      out.write(reinterpret_cast<const char*>(bytes.data()),
                static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) {
      std::error_code ignored;
      fs::remove(tmp, ignored);
      throw std::runtime_error("cannot write " + path.string() + ": " + std::strerror(errno));
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw std::runtime_error("cannot write " + path.string() + ": " + ec.message());
  }
}

Image readPng(const fs::path& path, std::vector<TextChunk>* text) {
  png_image pi;
  std::memset(&pi, 0, sizeof pi);
  pi.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&pi, path.c_str()))
    throw std::runtime_error("cannot read " + path.string() + ": " + pi.message);
  pi.format = PNG_FORMAT_RGBA;
  Image image(static_cast<int>(pi.width), static_cast<int>(pi.height));
  if (!png_image_finish_read(&pi, nullptr, image.rgba.data(), 0, nullptr)) {
    png_image_free(&pi);
    throw std::runtime_error("cannot read " + path.string() + ": " + pi.message);
  }
  if (text) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    const bool ok = f && readText(f, text);
    if (f) std::fclose(f);
    if (!ok) throw std::runtime_error("cannot read the text chunks of " + path.string());
  }
  return image;
}

}  // namespace discsim::render
