// SPDX-License-Identifier: MIT
// The checkpoint of a `discsim run`: the driver's RunState and the World's whole state, in a
// checksummed container so that a corrupt or truncated file is refused, never half-loaded.
//
// Container (all integers little-endian, as the machines we run on):
//   offset size
//   0      8    magic "DSCKPT\r\n" (the CR LF catches text-mode mangling)
//   8      4    format version (kCheckpointVersion)
//   12     4    header size in bytes (32)
//   16     8    payload length in bytes
//   24     4    CRC-32 (zlib, ISO-HDLC polynomial) of the payload
//   28     4    CRC-32 of bytes 0..27 of the header
//   32     ...  payload: RunState (saveRunState) followed by World::saveState
// Nothing may follow the payload. A reader checks everything before it parses one payload byte.
//
// On disk a run keeps OUT.partial/checkpoint.bin and the one before it, checkpoint.prev.bin
// (rotated by rename before the new one is written atomically): a resume that finds the newer one
// bad falls back to the older (see disc_run.cpp).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "steady_state.h"

namespace discsim {

class World;

inline constexpr std::uint32_t kCheckpointVersion = 2;
inline constexpr std::size_t kCheckpointHeaderSize = 32;

/// Everything of the driver that a checkpoint must restore besides the World.
struct RunState {
  long spinStep = 0;        ///< steps done with the pan spinning
  double settleTime = 0.0;  ///< (unit: s)
  double spinStart = 0.0;   ///< world time when the pan started (unit: s)
  double fcMax = 0.0;       ///< largest pp contact force so far (unit: N)
  double fcMaxTime = 0.0;   ///< its time since the pan started (unit: s)
  Eigen::Vector3d fcMaxPoint = Eigen::Vector3d::Zero();  ///< its contact point (unit: m)
  double fcMaxWall = 0.0;                                ///< largest pw contact force (unit: N)
  long windowSamples = 0;                                ///< snapshots appended to samples.bin
  std::uint64_t timeseriesBytes = 0;                     ///< size of timeseries.csv (unit: B)
  std::uint64_t samplesBytes = 0;                        ///< size of samples.bin (unit: B)
  double wallSecondsBefore = 0.0;  ///< wall time of earlier sessions of this run (unit: s)
  long snapshots = 0;              ///< VTU snapshots written
  std::vector<BlockSample> blocks;
};

/// A checkpoint that cannot be used: what() says what is wrong (bad magic, version, truncated,
/// checksum mismatch, inconsistent payload).
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// CRC-32 of a byte range (zlib's crc32).
std::uint32_t crc32Of(const void* data, std::size_t size);

/// The RunState part of the payload (raw fields behind their own magic).
void saveRunState(std::ostream& out, const RunState& s);
/// Reads what saveRunState wrote; throws CheckpointError when truncated or implausible.
void loadRunState(std::istream& in, RunState& s);

/// Writes the container: header, then RunState + World state (writeCheckpointPayload of the two).
void writeCheckpoint(std::ostream& out, const RunState& state, const World& world);

/// Writes the container around a payload as it is: the header (magic, version, length and both
/// CRC-32s) and then the payload. writeCheckpoint's own path; readCheckpointPayload returns the
/// payload again.
void writeCheckpointPayload(std::ostream& out, std::string_view payload);

/// Reads and verifies the container (magic, version, header CRC, length, payload CRC, nothing
/// after the payload) and returns the payload. Never allocates more than the bytes actually
/// read, whatever the header claims. Throws CheckpointError.
std::string readCheckpointPayload(std::istream& in);

/// readCheckpointPayload, then RunState and World::loadState from the payload; the payload must
/// be consumed exactly. Throws CheckpointError (World's own errors are rethrown as one). On
/// failure `world` may be partly overwritten: load the next candidate into a fresh World.
void readCheckpoint(std::istream& in, RunState& state, World& world);

/// readCheckpoint from a file; the message of a CheckpointError names the file.
void readCheckpointFile(const std::filesystem::path& file, RunState& state, World& world);

}  // namespace discsim
