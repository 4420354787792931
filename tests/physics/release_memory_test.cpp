// SPDX-License-Identifier: MIT
// How the list builds hold memory (physics/release_memory.h): a vector grown by doubling is cut
// back to its size and the builds' headroom, its contents kept; one within that is left alone.
#include "physics/release_memory.h"

#include <gtest/gtest.h>

#include <utility>
#include <vector>

namespace discsim {
namespace {

TEST(ReleaseMemory, TrimCutsADoubledVectorBackToItsHeadroomAndKeepsItsContents) {
  std::vector<std::pair<int, int>> v;
  v.reserve(200000);
  for (int k = 0; k < 100000; ++k) v.emplace_back(k, 3 * k);
  trimToHeadroom(v);
  EXPECT_EQ(v.size(), 100000u);
  EXPECT_GE(v.capacity(), 100000u + 100000u / 32 + 256);
  EXPECT_LT(v.capacity(), 110000u);  // not the 200 000 it was given
  for (int k = 0; k < 100000; ++k)
    ASSERT_EQ(v[static_cast<std::size_t>(k)], std::make_pair(k, 3 * k));
}

TEST(ReleaseMemory, TrimLeavesAVectorWithinHalfAgainAlone) {
  std::vector<int> v;
  reserveWithHeadroom(v, 100000);  // a build's usual headroom
  v.resize(90000, 7);
  const int* before = v.data();
  const std::size_t capacity = v.capacity();
  trimToHeadroom(v);
  EXPECT_EQ(v.data(), before);  // no copy
  EXPECT_EQ(v.capacity(), capacity);
}

TEST(ReleaseMemory, ReleaseHandsTheStorageBack) {
  std::vector<double> v(5000, 1.0);
  v.clear();
  EXPECT_GE(v.capacity(), 5000u);  // clear keeps it
  releaseMemory(v);
  EXPECT_EQ(v.capacity(), 0u);
}

}  // namespace
}  // namespace discsim
