// SPDX-License-Identifier: MIT
// Replays the inputs the fuzz targets found (fuzz/regressions/<target>/) and their seed corpora
// (fuzz/corpus/<target>/) through the same harness the targets run (fuzz/harness.h), in the
// normal build: a found input must be accepted or refused with the reader's documented exception
// (anything else escaping, or a crash, fails), and every seed must be accepted (but the image
// loader's, which are too small for it).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "fuzz/harness.h"
#include "fuzz/image_harness.h"

namespace discsim {
namespace {

namespace fs = std::filesystem;

struct Target {
  const char* name;
  fuzz::Outcome (*run)(const std::uint8_t*, std::size_t);
  bool seedsAccepted = true;  ///< false: the seeds are smaller than the reader accepts
};
const Target kTargets[] = {{"fuzz_case_file", fuzz::caseFile},
                           {"fuzz_cli_values", fuzz::cliValues},
                           {"fuzz_png", fuzz::png},
                           {"fuzz_checkpoint", fuzz::checkpoint},
                           {"fuzz_run_checkpoint", fuzz::runCheckpoint},
                           // Its seeds are small PNGs (3 x 2 to 8 x 8 px, fast to mutate), below
                           // the loader's 64 px minimum side.
                           {"fuzz_image_loader", fuzz::imageLoader, false}};

std::vector<fs::path> filesIn(const fs::path& dir) {
  std::vector<fs::path> files;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file() && e.path().filename() != ".gitkeep") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<std::uint8_t> bytesOf(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

const char* outcomeName(fuzz::Outcome o) {
  return o == fuzz::Outcome::Accepted ? "accepted" : "refused";
}

TEST(FuzzRegression, FoundInputsAreAcceptedOrRefusedWithTheDocumentedError) {
  std::size_t replayed = 0;
  for (const Target& t : kTargets) {
    const fs::path dir = fs::path(DISCSIM_SOURCE_DIR) / "fuzz/regressions" / t.name;
    ASSERT_TRUE(fs::is_directory(dir)) << dir;
    for (const fs::path& file : filesIn(dir)) {
      SCOPED_TRACE(file.string());
      const std::vector<std::uint8_t> bytes = bytesOf(file);
      fuzz::Outcome outcome{};
      EXPECT_NO_THROW(outcome = t.run(bytes.data(), bytes.size()));
      std::cout << "  " << t.name << "/" << file.filename().string() << ": " << outcomeName(outcome)
                << "\n";
      ++replayed;
    }
  }
  EXPECT_GT(replayed, 0u);
}

TEST(FuzzRegression, EverySeedInputIsAccepted) {
  for (const Target& t : kTargets) {
    if (!t.seedsAccepted) continue;
    const std::vector<fs::path> seeds =
        filesIn(fs::path(DISCSIM_SOURCE_DIR) / "fuzz/corpus" / t.name);
    EXPECT_GE(seeds.size(), 3u) << t.name;
    for (const fs::path& file : seeds) {
      const std::vector<std::uint8_t> bytes = bytesOf(file);
      EXPECT_EQ(t.run(bytes.data(), bytes.size()), fuzz::Outcome::Accepted) << file;
    }
  }
}

}  // namespace
}  // namespace discsim
