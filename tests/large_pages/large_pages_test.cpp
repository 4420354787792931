// SPDX-License-Identifier: MIT
// app/large_pages.cpp: blocks of 2 MiB and more start on a huge-page boundary and are advised
// MADV_HUGEPAGE (the "hg" flag of their mapping), smaller ones are malloc's; a block that cannot
// be had throws.
#include "large_pages.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <new>
#include <sstream>
#include <string>
#include <vector>

namespace {

constexpr std::uintptr_t kHugePage = std::uintptr_t{2} << 20;

/// The VmFlags line of the mapping (/proc/self/smaps) that holds address a, "" if none does.
std::string vmFlagsOf(const void* a) {
  const std::uintptr_t x = reinterpret_cast<std::uintptr_t>(a);
  std::ifstream smaps("/proc/self/smaps");
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line)) {
    std::uintptr_t lo = 0, hi = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
      inside = lo <= x && x < hi;
      continue;
    }
    if (inside && line.rfind("VmFlags:", 0) == 0) return line;
  }
  return "";
}

bool kernelHasThp() {
  std::ifstream mode("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string text;
  return std::getline(mode, text) && text.find("[never]") == std::string::npos;
}

constexpr const char* kLeftOut = "app/large_pages.cpp is left out under AddressSanitizer";

TEST(LargePages, LargeBlocksStartOnAHugePageAndAreAdvised) {
  if (!discsim::kLargePagesInUse) GTEST_SKIP() << kLeftOut;
  std::vector<double> big(6u << 20 >> 3);  // 6 MiB, zeroed
  ASSERT_EQ(reinterpret_cast<std::uintptr_t>(big.data()) % kHugePage, 0u);
  if (!kernelHasThp()) GTEST_SKIP() << "no transparent huge pages on this kernel";
  const std::string flags = vmFlagsOf(big.data() + big.size() / 2);
  ASSERT_FALSE(flags.empty());
  EXPECT_NE(flags.find(" hg"), std::string::npos) << flags;
}

TEST(LargePages, SmallBlocksAreMallocsAndWork) {
  if (!discsim::kLargePagesInUse) GTEST_SKIP() << kLeftOut;
  // Below 2 MiB nothing is aligned or advised: 64 blocks of 1 MiB, written and read back.
  std::vector<std::vector<std::uint8_t>> blocks;
  int aligned = 0;
  for (int k = 0; k < 64; ++k) {
    blocks.emplace_back(1u << 20, static_cast<std::uint8_t>(k));
    aligned += reinterpret_cast<std::uintptr_t>(blocks.back().data()) % kHugePage == 0 ? 1 : 0;
  }
  for (int k = 0; k < 64; ++k) EXPECT_EQ(blocks[static_cast<std::size_t>(k)][12345], k);
  EXPECT_LT(aligned, 8);  // malloc's placements, a 2 MiB boundary only by chance
}

TEST(LargePages, ABlockThatCannotBeHadThrows) {
  if (!discsim::kLargePagesInUse) GTEST_SKIP() << kLeftOut;
  EXPECT_THROW(
      {
        void* p = ::operator new (std::size_t{1} << 60);
        ::operator delete(p);
      },
      std::bad_alloc);
}

}  // namespace
