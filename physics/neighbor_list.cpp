// SPDX-License-Identifier: MIT
#include "physics/neighbor_list.h"

#include <algorithm>

#include "physics/release_memory.h"

namespace discsim {

void NeighborList::rebuild(std::size_t n, const std::vector<std::pair<int, int>>& pairs) {
  const PairSpan whole(pairs);
  rebuild(n, std::span<const PairSpan>(&whole, 1));
}

void NeighborList::rebuild(std::size_t n, std::span<const PairSpan> parts) {
  // 1. The old list's live pairs, in list order (by i, then j): those in contact or with a
  // history. Every other pair carries nothing (a zero spring, no contact) and new pairs start that
  // way, so the new list can be written over the old one's storage: no second list is held.
  carriedPair_.clear();
  carriedTouching_.clear();
  carriedHistory_.withRollingTorque = history.withRollingTorque;
  carriedHistory_.shear.clear();
  carriedHistory_.rollingTorque.clear();
  const std::size_t oldRows = rowStart.empty() ? 0 : rowStart.size() - 1;
  auto live = [&](std::size_t k) {
    return touching[k] != 0 || history.shear[k] != Eigen::Vector3d::Zero() ||
           (history.withRollingTorque && history.rollingTorque[k] != Eigen::Vector3d::Zero());
  };
  std::size_t liveCount = 0;  // counted first, so that each array is allocated once, exactly
  for (std::size_t k = 0; k < partner.size(); ++k) liveCount += live(k) ? 1 : 0;
  carriedPair_.reserve(liveCount);
  carriedTouching_.reserve(liveCount);
  carriedHistory_.shear.reserve(liveCount);
  if (history.withRollingTorque) carriedHistory_.rollingTorque.reserve(liveCount);
  for (std::size_t i = 0; i < oldRows; ++i)
    for (int k = rowStart[i]; k < rowStart[i + 1]; ++k) {
      const std::size_t kk = static_cast<std::size_t>(k);
      if (!live(kk)) continue;
      carriedPair_.emplace_back(static_cast<int>(i), partner[kk]);
      carriedTouching_.push_back(touching[kk]);
      carriedHistory_.shear.push_back(history.shear[kk]);
      if (history.withRollingTorque)
        carriedHistory_.rollingTorque.push_back(history.rollingTorque[kk]);
    }

  // 2. Counting sort by i, in place: after the prefix sum rowStart[i] is the start of row i; it is
  // row i's fill cursor, which ends at the start of row i + 1 (the offsets are shifted back below).
  reserveWithHeadroom(rowStart, n + 1);
  rowStart.assign(n + 1, 0);
  std::size_t total = 0;
  for (const PairSpan& part : parts) {
    total += part.size();
    for (const auto& p : part) ++rowStart[static_cast<std::size_t>(p.first) + 1];
  }
  for (std::size_t i = 0; i < n; ++i) rowStart[i + 1] += rowStart[i];
  reserveWithHeadroom(partner, total);
  partner.resize(total);
  for (const PairSpan& part : parts)
    for (const auto& p : part) partner[static_cast<std::size_t>(rowStart[p.first]++)] = p.second;
  for (std::size_t i = n; i > 0; --i) rowStart[i] = rowStart[i - 1];
  rowStart[0] = 0;
  // Sort each (short) row and drop duplicates.
  int write = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const int begin = rowStart[i], end = rowStart[i + 1];
    std::sort(partner.begin() + begin, partner.begin() + end);
    rowStart[i] = write;
    for (int k = begin; k < end; ++k)
      if (k == begin || partner[k] != partner[k - 1]) partner[write++] = partner[k];
  }
  rowStart[n] = write;
  partner.resize(static_cast<std::size_t>(write));

  // 3. Fresh histories, then the carried ones merged in: both run by i, then j. A carried pair
  // missing from the new list (the beads moved apart) is dropped.
  const std::size_t pairs = static_cast<std::size_t>(write);
  reserveWithHeadroom(history.shear, pairs);
  if (history.withRollingTorque) reserveWithHeadroom(history.rollingTorque, pairs);
  history.assign(pairs);
  reserveWithHeadroom(touching, pairs);
  touching.assign(pairs, 0);
  int cursor = 0, cursorRow = -1;
  for (std::size_t c = 0; c < carriedPair_.size(); ++c) {
    const auto [i, j] = carriedPair_[c];
    if (static_cast<std::size_t>(i) >= n) break;
    if (i != cursorRow) cursor = rowStart[static_cast<std::size_t>(i)], cursorRow = i;
    const int rowEnd = rowStart[static_cast<std::size_t>(i) + 1];
    while (cursor < rowEnd && partner[static_cast<std::size_t>(cursor)] < j) ++cursor;
    if (cursor < rowEnd && partner[static_cast<std::size_t>(cursor)] == j) {
      history.set(static_cast<std::size_t>(cursor), carriedHistory_.get(c));
      touching[static_cast<std::size_t>(cursor)] = carriedTouching_[c];
    }
  }
  // The carried pairs (about 33 bytes a contact) are kept for the next rebuild only if asked.
  if (!keepScratch) {
    releaseMemory(carriedPair_);
    releaseMemory(carriedTouching_);
    releaseMemory(carriedHistory_.shear);
    releaseMemory(carriedHistory_.rollingTorque);
  }
}

std::size_t NeighborList::scratchBytes() const {
  return carriedPair_.capacity() * sizeof(std::pair<int, int>) + carriedTouching_.capacity() +
         (carriedHistory_.shear.capacity() + carriedHistory_.rollingTorque.capacity()) *
             sizeof(Eigen::Vector3d);
}

void NeighborList::permute(const std::vector<int>& newOfOld) {
  const std::size_t n = newOfOld.size();
  const std::size_t rows = rowStart.empty() ? 0 : rowStart.size() - 1;
  const std::size_t pairs = partner.size();
  // The renamed pair of old pair k of row i: (min(a, b), max(a, b)) with a, b the new names of
  // i and its partner; flipped when a > b.
  auto renamed = [&](std::size_t i, std::size_t k) {
    return std::pair<int, int>(newOfOld[i], newOfOld[static_cast<std::size_t>(partner[k])]);
  };
  // 1. The new rows' sizes, then their starts (a counting sort by the new row).
  std::vector<int> start(n + 1, 0);
  for (std::size_t i = 0; i < rows; ++i)
    for (int k = rowStart[i]; k < rowStart[i + 1]; ++k) {
      const auto [a, b] = renamed(i, static_cast<std::size_t>(k));
      ++start[static_cast<std::size_t>(std::min(a, b)) + 1];
    }
  for (std::size_t i = 0; i < n; ++i) start[i + 1] += start[i];
  // 2. Each new slot's partner and the old pair it takes its history from (the top bit: the
  // history is flipped), each row then sorted by partner (a row's partners are distinct, so the
  // order is unique). 8 bytes a pair, where a second list (partners, histories and flags) took 29.
  constexpr std::uint32_t kFlip = 0x80000000u;
  std::vector<std::pair<int, std::uint32_t>> slot(pairs);
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < rows; ++i)
      for (int k = rowStart[i]; k < rowStart[i + 1]; ++k) {
        const auto [a, b] = renamed(i, static_cast<std::size_t>(k));
        const std::uint32_t from = static_cast<std::uint32_t>(k) | (a > b ? kFlip : 0u);
        slot[static_cast<std::size_t>(fill[static_cast<std::size_t>(std::min(a, b))]++)] = {
            std::max(a, b), from};
      }
  }
  for (std::size_t i = 0; i < n; ++i)
    std::sort(slot.begin() + start[i], slot.begin() + start[i + 1],
              [](const auto& x, const auto& y) { return x.first < y.first; });
  // 3. The partners, then the histories and flags moved into their slots in place, cycle by
  // cycle of the permutation (new slot s takes old pair from(s)'s).
  for (std::size_t s = 0; s < pairs; ++s) partner[s] = slot[s].first;
  auto from = [&](std::size_t s) { return static_cast<std::size_t>(slot[s].second & ~kFlip); };
  // The history old pair from(s) brings to slot s: 0 - x, not -x, when flipped, so that a zero
  // spring stays +0, as a fresh one (rebuild's test).
  auto arriving = [&](std::size_t s, ContactHistory h) {
    if (slot[s].second & kFlip) {
      h.shear = Eigen::Vector3d::Zero() - h.shear;
      h.rollingTorque = Eigen::Vector3d::Zero() - h.rollingTorque;
    }
    return h;
  };
  std::vector<bool> placed(pairs, false);
  for (std::size_t first = 0; first < pairs; ++first) {
    if (placed[first]) continue;
    const ContactHistory firstHistory = history.get(first);
    const std::uint8_t firstTouching = touching[first];
    std::size_t s = first;
    for (;;) {
      placed[s] = true;
      const std::size_t k = from(s);
      if (k == first) {
        history.set(s, arriving(s, firstHistory));
        touching[s] = firstTouching;
        break;
      }
      history.set(s, arriving(s, history.get(k)));
      touching[s] = touching[k];
      s = k;
    }
  }
  rowStart.swap(start);
}

}  // namespace discsim
