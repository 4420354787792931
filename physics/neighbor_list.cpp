// SPDX-License-Identifier: MIT
#include "physics/neighbor_list.h"

#include <algorithm>

namespace discsim {

void NeighborList::rebuild(std::size_t n, const std::vector<std::pair<int, int>>& pairs) {
  // Counting sort by i into the scratch arrays.
  scratchStart_.assign(n + 1, 0);
  for (const auto& p : pairs) ++scratchStart_[p.first + 1];
  for (std::size_t i = 0; i < n; ++i) scratchStart_[i + 1] += scratchStart_[i];
  scratchPartner_.resize(pairs.size());
  {
    std::vector<int> fill(scratchStart_.begin(), scratchStart_.end() - 1);
    for (const auto& p : pairs) scratchPartner_[fill[p.first]++] = p.second;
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
  scratchHistory_.assign(write, ContactHistory{});
  scratchTouching_.assign(write, 0);
  const std::size_t oldRows = rowStart.empty() ? 0 : rowStart.size() - 1;
  for (std::size_t i = 0; i < n && i < oldRows; ++i) {
    int a = rowStart[i];
    const int aEnd = rowStart[i + 1];
    for (int b = scratchStart_[i]; b < scratchStart_[i + 1] && a < aEnd; ++b) {
      while (a < aEnd && partner[a] < scratchPartner_[b]) ++a;
      if (a < aEnd && partner[a] == scratchPartner_[b]) {
        scratchHistory_[b] = history[a];
        scratchTouching_[b] = touching[a];
      }
    }
  }
  rowStart.swap(scratchStart_);
  partner.swap(scratchPartner_);
  history.swap(scratchHistory_);
  touching.swap(scratchTouching_);
  // The old list's histories (48 bytes a pair) are not kept between rebuilds: a fresh array each
  // time costs a few page faults per rebuild and saves ~150 bytes per bead.
  std::vector<ContactHistory>().swap(scratchHistory_);
  buildColumns(n);
}

void NeighborList::buildColumns(std::size_t n) {
  columnStart.assign(n + 1, 0);
  for (const int j : partner) ++columnStart[static_cast<std::size_t>(j) + 1];
  for (std::size_t j = 0; j < n; ++j) columnStart[j + 1] += columnStart[j];
  pairIndex.resize(partner.size());
  std::vector<int>& fill = scratchStart_;  // free after the swap above
  fill.assign(columnStart.begin(), columnStart.end() - 1);
  // Rows are visited by increasing i, so each column comes out sorted by i.
  const std::size_t rows = rowStart.empty() ? 0 : rowStart.size() - 1;
  for (std::size_t i = 0; i < rows; ++i)
    for (int k = rowStart[i]; k < rowStart[i + 1]; ++k)
      pairIndex[static_cast<std::size_t>(fill[static_cast<std::size_t>(partner[k])]++)] = k;
}

}  // namespace discsim
