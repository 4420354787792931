// PairSet (the broadphase's overlap record) holds exactly the pairs a std::set holds under the
// same random inserts, removals and removals of every pair of an id, through growth and
// wrap-around of its table.
#include "physics/pair_set.h"

#include <gtest/gtest.h>

#include <random>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

namespace discsim {
namespace {

using Reference = std::set<std::pair<std::uint32_t, std::uint32_t>>;

std::pair<std::uint32_t, std::uint32_t> ordered(std::uint32_t a, std::uint32_t b) {
  return a < b ? std::make_pair(a, b) : std::make_pair(b, a);
}

void expectSame(const PairSet& set, const Reference& reference) {
  ASSERT_EQ(set.size(), reference.size());
  Reference listed;
  set.forEach([&](std::uint32_t lo, std::uint32_t hi) {
    EXPECT_LT(lo, hi);
    EXPECT_TRUE(listed.emplace(lo, hi).second) << "listed twice: " << lo << " " << hi;
  });
  EXPECT_EQ(listed, reference);
}

TEST(PairSet, AgreesWithAStdSetUnderRandomInsertsAndRemovals) {
  std::mt19937 rng(7);
  // Few ids, so that pairs come back, are removed twice and share ids; ids near 2^32 too.
  std::uniform_int_distribution<std::uint32_t> id(0, 300);
  PairSet set;
  Reference reference;
  for (int op = 0; op < 200000; ++op) {
    std::uint32_t a = id(rng), b = id(rng);
    if (a == b) continue;
    if (op % 7 == 0) a = 0xFFFFFFF0u + (a % 15);
    const auto key = ordered(a, b);
    const int what = static_cast<int>(rng() % 10);
    if (what < 6) {
      ASSERT_EQ(set.insert(a, b), reference.insert(key).second);
    } else if (what < 9) {
      ASSERT_EQ(set.erase(b, a), reference.erase(key) == 1);
    } else if (op % 50 == 9) {
      set.eraseAllWith(a);
      for (auto it = reference.begin(); it != reference.end();)
        it = (it->first == a || it->second == a) ? reference.erase(it) : std::next(it);
    }
    ASSERT_EQ(set.contains(a, b), reference.count(key) == 1);
    if (op % 20000 == 0) expectSame(set, reference);
  }
  expectSame(set, reference);
  EXPECT_GT(set.size(), 1000u);                   // the table grew past its first size
  EXPECT_GE(3 * set.capacity(), 4 * set.size());  // at most three quarters full
}

TEST(PairSet, EveryPairOfAnIdGoesAndNoOther) {
  // A bead's pairs with all its neighbours, many of them in one probe run, as in a dense bed.
  PairSet set;
  Reference reference;
  for (std::uint32_t a = 0; a < 2000; ++a)
    for (std::uint32_t d = 1; d <= 8; ++d) {
      set.insert(a, a + d);
      reference.insert(ordered(a, a + d));
    }
  for (std::uint32_t victim : {0u, 777u, 1999u, 2007u}) {
    set.eraseAllWith(victim);
    for (auto it = reference.begin(); it != reference.end();)
      it = (it->first == victim || it->second == victim) ? reference.erase(it) : std::next(it);
    expectSame(set, reference);
  }
  set.clear();
  EXPECT_EQ(set.size(), 0u);
  EXPECT_FALSE(set.contains(1, 2));
  EXPECT_THROW(set.insert(5, 5), std::invalid_argument);
}

// eraseIf removes many ids' pairs in one pass, as the sweep and prune's bulk removal does: the
// pairs of every id in a set go (a fifth of all ids, in runs and scattered, with keys wrapped
// around the table's end), every other pair stays.
TEST(PairSet, EraseIfRemovesThePairsOfManyIdsAtOnce) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<std::uint32_t> id(0, 4000);
  PairSet set;
  Reference reference;
  for (int k = 0; k < 30000; ++k) {
    const std::uint32_t a = id(rng), b = id(rng);
    if (a == b) continue;
    set.insert(a, b);
    reference.insert(ordered(a, b));
  }
  std::vector<std::uint8_t> gone(4001, 0);
  for (std::uint32_t a = 100; a < 300; ++a) gone[a] = 1;  // a run of ids
  for (int k = 0; k < 600; ++k) gone[id(rng)] = 1;        // and scattered ones
  set.eraseIf([&](std::uint32_t lo, std::uint32_t hi) { return gone[lo] || gone[hi]; });
  std::size_t removed = 0;
  for (auto it = reference.begin(); it != reference.end();) {
    if (gone[it->first] || gone[it->second]) {
      it = reference.erase(it);
      ++removed;
    } else {
      ++it;
    }
  }
  EXPECT_GT(removed, 8000u);
  expectSame(set, reference);
  for (const auto& [lo, hi] : reference) EXPECT_TRUE(set.contains(hi, lo));
}

}  // namespace
}  // namespace discsim
