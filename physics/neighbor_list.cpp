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
  // Counting sort by i into the scratch arrays.
  scratchStart_.assign(n + 1, 0);
  std::size_t total = 0;
  for (const PairSpan& part : parts) {
    total += part.size();
    for (const auto& p : part) ++scratchStart_[p.first + 1];
  }
  for (std::size_t i = 0; i < n; ++i) scratchStart_[i + 1] += scratchStart_[i];
  scratchPartner_.resize(total);
  {
    std::vector<int> fill(scratchStart_.begin(), scratchStart_.end() - 1);
    for (const PairSpan& part : parts)
      for (const auto& p : part) scratchPartner_[fill[p.first]++] = p.second;
  }
  // Sort each (short) row and drop duplicates.
  int write = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const int begin = scratchStart_[i], end = scratchStart_[i + 1];
    std::sort(scratchPartner_.begin() + begin, scratchPartner_.begin() + end);
    scratchStart_[i] = write;
    for (int k = begin; k < end; ++k)
      if (k == begin || scratchPartner_[k] != scratchPartner_[k - 1])
        scratchPartner_[write++] = scratchPartner_[k];
  }
  scratchStart_[n] = write;
  scratchPartner_.resize(write);

  // Merge old rows into the new ones to carry history.
  scratchHistory_.withRollingTorque = history.withRollingTorque;
  scratchHistory_.assign(static_cast<std::size_t>(write));
  scratchTouching_.assign(write, 0);
  const std::size_t oldRows = rowStart.empty() ? 0 : rowStart.size() - 1;
  for (std::size_t i = 0; i < n && i < oldRows; ++i) {
    int a = rowStart[i];
    const int aEnd = rowStart[i + 1];
    for (int b = scratchStart_[i]; b < scratchStart_[i + 1] && a < aEnd; ++b) {
      while (a < aEnd && partner[a] < scratchPartner_[b]) ++a;
      if (a < aEnd && partner[a] == scratchPartner_[b]) {
        scratchHistory_.set(static_cast<std::size_t>(b), history.get(static_cast<std::size_t>(a)));
        scratchTouching_[b] = touching[a];
      }
    }
  }
  rowStart.swap(scratchStart_);
  partner.swap(scratchPartner_);
  std::swap(history, scratchHistory_);
  touching.swap(scratchTouching_);
  // The old list (its histories, 24 or 48 bytes a pair, its partners, flags and offsets) is
  // kept for the next rebuild's storage only if asked (keepScratch): ~100-180 bytes per bead.
  if (!keepScratch) releaseScratch();
}

void NeighborList::releaseScratch() {
  releaseMemory(scratchStart_);
  releaseMemory(scratchPartner_);
  releaseMemory(scratchHistory_.shear);
  releaseMemory(scratchHistory_.rollingTorque);
  releaseMemory(scratchTouching_);
}

std::size_t NeighborList::scratchBytes() const {
  return (scratchStart_.capacity() + scratchPartner_.capacity()) * sizeof(int) +
         (scratchHistory_.shear.capacity() + scratchHistory_.rollingTorque.capacity()) *
             sizeof(Eigen::Vector3d) +
         scratchTouching_.capacity();
}

void NeighborList::permute(const std::vector<int>& newOfOld) {
  const std::size_t n = newOfOld.size();
  const std::size_t rows = rowStart.empty() ? 0 : rowStart.size() - 1;
  // Counting sort of the renamed pairs by their new row, then each row sorted by partner.
  scratchStart_.assign(n + 1, 0);
  for (std::size_t i = 0; i < rows; ++i)
    for (int k = rowStart[i]; k < rowStart[i + 1]; ++k) {
      const int a = newOfOld[i], b = newOfOld[static_cast<std::size_t>(partner[k])];
      ++scratchStart_[static_cast<std::size_t>(std::min(a, b)) + 1];
    }
  for (std::size_t i = 0; i < n; ++i) scratchStart_[i + 1] += scratchStart_[i];
  const std::size_t pairs = partner.size();
  scratchPartner_.resize(pairs);
  scratchHistory_.withRollingTorque = history.withRollingTorque;
  scratchHistory_.assign(pairs);
  scratchTouching_.resize(pairs);
  std::vector<int> fill(scratchStart_.begin(), scratchStart_.end() - 1);
  for (std::size_t i = 0; i < rows; ++i)
    for (int k = rowStart[i]; k < rowStart[i + 1]; ++k) {
      const int a = newOfOld[i], b = newOfOld[static_cast<std::size_t>(partner[k])];
      const int slot = fill[static_cast<std::size_t>(std::min(a, b))]++;
      scratchPartner_[slot] = std::max(a, b);
      ContactHistory h = history.get(static_cast<std::size_t>(k));
      if (a > b) {
        h.shear = -h.shear;
        h.rollingTorque = -h.rollingTorque;
      }
      scratchHistory_.set(static_cast<std::size_t>(slot), h);
      scratchTouching_[slot] = touching[k];
    }
  // Rows are short: an insertion sort by partner, moving history and flag along.
  for (std::size_t i = 0; i < n; ++i)
    for (int k = scratchStart_[i] + 1; k < scratchStart_[i + 1]; ++k)
      for (int m = k; m > scratchStart_[i] && scratchPartner_[m - 1] > scratchPartner_[m]; --m) {
        std::swap(scratchPartner_[m - 1], scratchPartner_[m]);
        const ContactHistory moved = scratchHistory_.get(static_cast<std::size_t>(m - 1));
        scratchHistory_.set(static_cast<std::size_t>(m - 1),
                            scratchHistory_.get(static_cast<std::size_t>(m)));
        scratchHistory_.set(static_cast<std::size_t>(m), moved);
        std::swap(scratchTouching_[m - 1], scratchTouching_[m]);
      }
  rowStart.swap(scratchStart_);
  partner.swap(scratchPartner_);
  std::swap(history, scratchHistory_);
  touching.swap(scratchTouching_);
  if (!keepScratch) releaseScratch();
}

}  // namespace discsim
