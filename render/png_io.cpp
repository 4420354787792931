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
#include <iterator>
#include <stdexcept>
#include <string>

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

/// A PNG in memory being read by libpng's classic interface.
struct MemoryReader {
  const std::uint8_t* data;
  std::size_t size, offset;
};
void readFromMemory(png_structp png, png_bytep out, png_size_t length) {
  auto* r = static_cast<MemoryReader*>(png_get_io_ptr(png));
  if (length > r->size - r->offset) png_error(png, "unexpected end of data");
  std::memcpy(out, r->data + r->offset, length);
  r->offset += length;
}
/// libpng's default handlers print to stderr; the caller reports the failure instead.
[[noreturn]] void failQuietly(png_structp png, png_const_charp) { png_longjmp(png, 1); }
void warnNothing(png_structp, png_const_charp) {}

/// The libpng calls of reading text chunks (no C++ object in this frame).
bool readChunks(png_structp png, png_infop info, MemoryReader* reader, png_textp* chunks, int* n) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_read_fn(png, reader, readFromMemory);
  png_read_png(png, info, PNG_TRANSFORM_IDENTITY, nullptr);
  *n = png_get_text(png, info, chunks, nullptr);
  return true;
}

/// Reads the text chunks of the PNG in `reader` into `text`; false if it is not a PNG.
bool readText(MemoryReader reader, std::vector<TextChunk>* text) {
  png_structp png =
      png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, failQuietly, warnNothing);
  if (!png) return false;
  // Compressed text (zTXt, iTXt) inflates to at most this; discsim's own chunks are tiny.
  png_set_chunk_malloc_max(png, 8u << 20);
  png_infop info = png_create_info_struct(png);
  png_textp chunks = nullptr;
  int n = 0;
  const bool ok = info && readChunks(png, info, &reader, &chunks, &n);
  for (int i = 0; ok && i < n; ++i)
    text->emplace_back(chunks[i].key, chunks[i].text ? chunks[i].text : "");
  png_destroy_read_struct(&png, &info, nullptr);
  return ok;
}

/// Whether every chunk of the PNG at `data` fits in its `size` bytes. libpng allocates a chunk's
/// declared length before reading it, so a damaged length must be refused first.
bool chunksFit(const std::uint8_t* data, std::size_t size) {
  std::size_t at = 8;  // after the signature
  while (at + 12 <= size) {
    const std::uint64_t length =
        (std::uint64_t{data[at]} << 24) | (data[at + 1] << 16) | (data[at + 2] << 8) | data[at + 3];
    if (length > size - at - 12) return false;
    if (std::memcmp(data + at + 4, "IEND", 4) == 0) return true;
    at += 12 + static_cast<std::size_t>(length);
  }
  return true;  // what is left is too short for a chunk: libpng decides
}

/// Bytes of the image data before compression (filter bytes included, not interlaced) from the
/// IHDR chunk, which libpng has checked to be first: a lower bound on what the IDAT chunks must
/// inflate to.
std::uint64_t rawBytes(const std::uint8_t* data, std::size_t size, const png_image& pi) {
  if (size < 26) return 0;
  const std::uint64_t depth = data[24];
  const std::uint8_t colorType = data[25];
  const std::uint64_t channels = colorType == PNG_COLOR_TYPE_RGB          ? 3
                                 : colorType == PNG_COLOR_TYPE_GRAY_ALPHA ? 2
                                 : colorType == PNG_COLOR_TYPE_RGB_ALPHA  ? 4
                                                                          : 1;
  return std::uint64_t{pi.height} * (1 + (std::uint64_t{pi.width} * depth * channels + 7) / 8);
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
  std::ifstream in(path, std::ios::binary);
  if (!in || fs::is_directory(path))
    throw std::runtime_error("cannot read " + path.string() + ": " +
                             (in ? std::string("it is a directory") : std::strerror(errno)));
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error("cannot read " + path.string() + ": read error");
  return readPngBytes(bytes.data(), bytes.size(), text, path.string());
}

Image readPngBytes(const std::uint8_t* data, std::size_t size, std::vector<TextChunk>* text,
                   const std::string& name) {
  png_image pi;
  std::memset(&pi, 0, sizeof pi);
  pi.version = PNG_IMAGE_VERSION;
  if (!chunksFit(data, size))
    throw std::runtime_error("cannot read " + name + ": a chunk is longer than the file");
  if (!png_image_begin_read_from_memory(&pi, data, size))
    throw std::runtime_error("cannot read " + name + ": " + pi.message);
  // Deflate inflates at most 1032:1, so data that short cannot hold the image its header declares
  // (the allocation below must not follow a size field of a damaged or hostile file).
  const std::uint64_t pixels = std::uint64_t{pi.width} * pi.height;
  if (pixels > kMaxPngPixels || rawBytes(data, size, pi) > 1032 * std::uint64_t{size} + 4096) {
    png_image_free(&pi);
    throw std::runtime_error("cannot read " + name + ": " + std::to_string(pi.width) + " x " +
                             std::to_string(pi.height) + " pixels " +
                             (pixels > kMaxPngPixels
                                  ? "is above the limit of 2^28"
                                  : "do not fit in " + std::to_string(size) + " bytes"));
  }
  pi.format = PNG_FORMAT_RGBA;
  Image image(static_cast<int>(pi.width), static_cast<int>(pi.height));
  if (!png_image_finish_read(&pi, nullptr, image.rgba.data(), 0, nullptr)) {
    png_image_free(&pi);
    throw std::runtime_error("cannot read " + name + ": " + pi.message);
  }
  if (text && !readText(MemoryReader{data, size, 0}, text))
    throw std::runtime_error("cannot read the text chunks of " + name);
  return image;
}

}  // namespace discsim::render
