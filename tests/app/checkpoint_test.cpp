// The checkpoint container: a round trip restores the run state and the world exactly; a flipped
// byte anywhere, a truncation, trailing bytes, a foreign file or a header announcing more than
// the file holds are each refused with a CheckpointError saying what is wrong.
#include "checkpoint.h"

#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

#include "physics/disc_setup.h"

namespace discsim {
namespace {

DiscCase tinyCase() {
  DiscCase c;
  c.fillFraction = 0.001;  // ~90 beads
  return c;
}

RunState someState() {
  RunState s;
  s.spinStep = 1234;
  s.settleTime = 0.75;
  s.spinStart = 0.75;
  s.fcMax = 0.125;
  s.fcMaxPoint = Eigen::Vector3d(0.01, -0.02, 0.03);
  s.windowSamples = 3;
  s.timeseriesBytes = 4096;
  s.samplesBytes = 777;
  s.snapshots = 2;
  s.blocks = {{0.05, 1.5, 0.02}, {0.10, 1.6, 0.021}};
  return s;
}

std::string checkpointBytes() {
  auto w = makeDiscWorld(tinyCase());
  for (int k = 0; k < 20; ++k) w->step();
  std::ostringstream out(std::ios::binary);
  writeCheckpoint(out, someState(), *w);
  return out.str();
}

/// The CheckpointError message of reading `bytes`, "" when it loads.
std::string refusal(const std::string& bytes) {
  auto w = makeDiscWorld(tinyCase());
  std::istringstream in(bytes, std::ios::binary);
  RunState s;
  try {
    readCheckpoint(in, s, *w);
  } catch (const CheckpointError& e) {
    return e.what();
  }
  return "";
}

TEST(CheckpointFile, RoundTripRestoresRunStateAndWorld) {
  auto original = makeDiscWorld(tinyCase());
  for (int k = 0; k < 20; ++k) original->step();
  std::ostringstream out(std::ios::binary);
  writeCheckpoint(out, someState(), *original);
  const std::string bytes = out.str();
  ASSERT_GT(bytes.size(), kCheckpointHeaderSize);
  EXPECT_EQ(std::memcmp(bytes.data(), "DSCKPT\r\n", 8), 0);

  auto loaded = makeDiscWorld(tinyCase());
  std::istringstream in(bytes, std::ios::binary);
  RunState s;
  readCheckpoint(in, s, *loaded);
  const RunState e = someState();
  EXPECT_EQ(s.spinStep, e.spinStep);
  EXPECT_EQ(s.timeseriesBytes, e.timeseriesBytes);
  EXPECT_EQ(s.samplesBytes, e.samplesBytes);
  EXPECT_EQ(s.fcMaxPoint, e.fcMaxPoint);
  ASSERT_EQ(s.blocks.size(), 2u);
  EXPECT_EQ(s.blocks[1].contactsPerBead, 1.6);
  EXPECT_EQ(loaded->time(), original->time());
  EXPECT_EQ(loaded->particles().position, original->particles().position);
}

TEST(CheckpointFile, EveryFlippedByteIsRefused) {
  const std::string good = checkpointBytes();
  ASSERT_EQ(refusal(good), "");
  // Header bytes one by one, then a spread of payload bytes (the CRC catches any single flip).
  std::vector<std::size_t> positions;
  for (std::size_t i = 0; i < kCheckpointHeaderSize; ++i) positions.push_back(i);
  for (std::size_t i = kCheckpointHeaderSize; i < good.size(); i += good.size() / 97 + 1)
    positions.push_back(i);
  positions.push_back(good.size() - 1);
  for (const std::size_t i : positions) {
    std::string bad = good;
    bad[i] = static_cast<char>(bad[i] ^ 0x10);
    const std::string why = refusal(bad);
    EXPECT_NE(why, "") << "byte " << i << " flipped was accepted";
    if (i >= kCheckpointHeaderSize) {
      EXPECT_NE(why.find("checksum mismatch"), std::string::npos) << why;
    }
  }
  std::string bad = good;
  bad[0] = 'X';
  EXPECT_NE(refusal(bad).find("not a discsim checkpoint"), std::string::npos);
}

TEST(CheckpointFile, TruncatedOrExtendedFilesAreRefused) {
  const std::string good = checkpointBytes();
  for (const std::size_t size : {std::size_t{0}, std::size_t{5}, std::size_t{31}, std::size_t{32},
                                 good.size() / 2, good.size() - 1}) {
    const std::string why = refusal(good.substr(0, size));
    EXPECT_NE(why.find("truncated"), std::string::npos) << size << ": " << why;
  }
  EXPECT_NE(refusal(good + "x").find("after the"), std::string::npos);
}

TEST(CheckpointFile, HugeAnnouncedLengthIsRefusedWithoutAllocatingIt) {
  std::string bad = checkpointBytes();
  const std::uint64_t huge = 1ULL << 60;
  std::memcpy(bad.data() + 16, &huge, 8);
  const std::uint32_t crc = crc32Of(bad.data(), 28);  // a consistent header
  std::memcpy(bad.data() + 28, &crc, 4);
  const std::string why = refusal(bad);
  EXPECT_NE(why.find("truncated"), std::string::npos) << why;
}

TEST(CheckpointFile, FileErrorsNameTheFile) {
  auto w = makeDiscWorld(tinyCase());
  RunState s;
  try {
    readCheckpointFile("/nonexistent/checkpoint.bin", s, *w);
    FAIL() << "no error";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/checkpoint.bin"), std::string::npos);
  }
}

TEST(CheckpointFile, Crc32IsZlibs) {
  EXPECT_EQ(crc32Of("123456789", 9), 0xCBF43926u);  // the standard check value
}

}  // namespace
}  // namespace discsim
