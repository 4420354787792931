// SPDX-License-Identifier: MIT
#include "checkpoint.h"

#include <zlib.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <istream>
#include <ostream>
#include <sstream>

#include "physics/world.h"

namespace discsim {

namespace {

constexpr char kMagic[8] = {'D', 'S', 'C', 'K', 'P', 'T', '\r', '\n'};
constexpr std::uint64_t kRunStateMagic = 0x316b63705344ULL;  // "DSpck1"

template <class T>
void put(std::ostream& out, const T& v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
void get(std::istream& in, T& v) {
  in.read(reinterpret_cast<char*>(&v), sizeof(T));
  if (!in) throw CheckpointError("run state truncated");
}
template <class T>
void putAt(char* header, std::size_t offset, const T& v) {
  std::memcpy(header + offset, &v, sizeof(T));
}
template <class T>
T getAt(const char* header, std::size_t offset) {
  T v;
  std::memcpy(&v, header + offset, sizeof(T));
  return v;
}

std::string hex(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", v);
  return buf;
}

}  // namespace

std::uint32_t crc32Of(const void* data, std::size_t size) {
  uLong crc = ::crc32(0L, Z_NULL, 0);
  const auto* bytes = static_cast<const Bytef*>(data);
  while (size > 0) {  // zlib takes uInt lengths
    const uInt chunk = static_cast<uInt>(std::min<std::size_t>(size, 1u << 30));
    crc = ::crc32(crc, bytes, chunk);
    bytes += chunk;
    size -= chunk;
  }
  return static_cast<std::uint32_t>(crc);
}

void saveRunState(std::ostream& out, const RunState& s) {
  put(out, kRunStateMagic);
  put(out, s.spinStep);
  put(out, s.settleTime);
  put(out, s.spinStart);
  put(out, s.fcMax);
  put(out, s.fcMaxTime);
  put(out, s.fcMaxPoint);
  put(out, s.fcMaxWall);
  put(out, s.windowSamples);
  put(out, s.timeseriesBytes);
  put(out, s.samplesBytes);
  put(out, s.wallSecondsBefore);
  put(out, s.snapshots);
  put(out, static_cast<std::uint64_t>(s.blocks.size()));
  out.write(reinterpret_cast<const char*>(s.blocks.data()),
            static_cast<std::streamsize>(s.blocks.size() * sizeof(BlockSample)));
}

void loadRunState(std::istream& in, RunState& s) {
  std::uint64_t magic = 0, blocks = 0;
  get(in, magic);
  if (magic != kRunStateMagic) throw CheckpointError("run state: not a discsim run state");
  get(in, s.spinStep);
  get(in, s.settleTime);
  get(in, s.spinStart);
  get(in, s.fcMax);
  get(in, s.fcMaxTime);
  get(in, s.fcMaxPoint);
  get(in, s.fcMaxWall);
  get(in, s.windowSamples);
  get(in, s.timeseriesBytes);
  get(in, s.samplesBytes);
  get(in, s.wallSecondsBefore);
  get(in, s.snapshots);
  get(in, blocks);
  if (s.spinStep < 0 || s.windowSamples < 0 || s.snapshots < 0)
    throw CheckpointError("run state corrupt (negative counter)");
  if (blocks > (1u << 28)) throw CheckpointError("run state corrupt (block count)");
  // Grow with what is actually there, not with what the count claims.
  s.blocks.clear();
  for (std::uint64_t b = 0; b < blocks; ++b) {
    BlockSample sample{};
    get(in, sample);
    s.blocks.push_back(sample);
  }
}

void writeCheckpoint(std::ostream& out, const RunState& state, const World& world) {
  std::ostringstream body(std::ios::binary);
  saveRunState(body, state);
  world.saveState(body);
  writeCheckpointPayload(out, std::move(body).str());
}

void writeCheckpointPayload(std::ostream& out, std::string_view payload) {
  char header[kCheckpointHeaderSize] = {};
  std::memcpy(header, kMagic, sizeof kMagic);
  putAt(header, 8, kCheckpointVersion);
  putAt(header, 12, static_cast<std::uint32_t>(kCheckpointHeaderSize));
  putAt(header, 16, static_cast<std::uint64_t>(payload.size()));
  putAt(header, 24, crc32Of(payload.data(), payload.size()));
  putAt(header, 28, crc32Of(header, 28));
  out.write(header, sizeof header);
  out.write(payload.data(), static_cast<std::streamsize>(payload.size()));
}

std::string readCheckpointPayload(std::istream& in) {
  char header[kCheckpointHeaderSize];
  in.read(header, sizeof header);
  const auto got = static_cast<std::size_t>(in.gcount());
  if (got >= sizeof kMagic && std::memcmp(header, kMagic, sizeof kMagic) != 0)
    throw CheckpointError("not a discsim checkpoint (bad magic)");
  if (got < sizeof header)
    throw CheckpointError("truncated: " + std::to_string(got) + " bytes, shorter than the " +
                          std::to_string(sizeof header) + "-byte header");
  const auto version = getAt<std::uint32_t>(header, 8);
  const auto headerSize = getAt<std::uint32_t>(header, 12);
  const auto length = getAt<std::uint64_t>(header, 16);
  const auto payloadCrc = getAt<std::uint32_t>(header, 24);
  const auto headerCrc = getAt<std::uint32_t>(header, 28);
  if (crc32Of(header, 28) != headerCrc)
    throw CheckpointError("header checksum mismatch (stored " + hex(headerCrc) + ", computed " +
                          hex(crc32Of(header, 28)) + "): the header is corrupt");
  if (version != kCheckpointVersion)
    throw CheckpointError("format version " + std::to_string(version) + ", this discsim reads " +
                          std::to_string(kCheckpointVersion));
  if (headerSize != kCheckpointHeaderSize)
    throw CheckpointError("header size " + std::to_string(headerSize) + ", expected " +
                          std::to_string(kCheckpointHeaderSize));
  std::string payload;
  constexpr std::uint64_t kChunk = 1 << 20;
  while (payload.size() < length) {
    const std::size_t want = static_cast<std::size_t>(std::min(kChunk, length - payload.size()));
    const std::size_t at = payload.size();
    payload.resize(at + want);
    in.read(payload.data() + at, static_cast<std::streamsize>(want));
    const auto n = static_cast<std::size_t>(in.gcount());
    if (n < want)
      throw CheckpointError("truncated: the header announces " + std::to_string(length) +
                            " payload bytes, the file holds " + std::to_string(at + n));
  }
  if (in.peek() != std::char_traits<char>::eof())
    throw CheckpointError("corrupt: bytes after the " + std::to_string(length) + "-byte payload");
  const std::uint32_t crc = crc32Of(payload.data(), payload.size());
  if (crc != payloadCrc)
    throw CheckpointError("checksum mismatch (stored CRC-32 " + hex(payloadCrc) + ", computed " +
                          hex(crc) + "): the file is corrupt");
  return payload;
}

void readCheckpoint(std::istream& in, RunState& state, World& world) {
  std::istringstream body(readCheckpointPayload(in), std::ios::binary);
  loadRunState(body, state);
  try {
    world.loadState(body);
  } catch (const CheckpointError&) {
    throw;
  } catch (const std::exception& e) {
    throw CheckpointError(std::string("world state: ") + e.what());
  }
  if (body.peek() != std::char_traits<char>::eof())
    throw CheckpointError("corrupt: the payload holds bytes after the world state");
}

void readCheckpointFile(const std::filesystem::path& file, RunState& state, World& world) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw CheckpointError(file.string() + ": cannot be opened");
  try {
    readCheckpoint(in, state, world);
  } catch (const CheckpointError& e) {
    throw CheckpointError(file.string() + ": " + e.what());
  }
}

}  // namespace discsim
