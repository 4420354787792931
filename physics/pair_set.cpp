// SPDX-License-Identifier: MIT
#include "physics/pair_set.h"

#include <stdexcept>

namespace discsim {

void PairSet::clear() {
  std::vector<std::uint64_t>(kMinCapacity, kEmpty).swap(slots_);
  size_ = 0;
  shift_ = 64 - 10;  // 2^10 = kMinCapacity slots
  static_assert(kMinCapacity == 1024);
}

std::size_t PairSet::find(std::uint64_t key) const {
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t s = home(key);; s = (s + 1) & mask) {
    if (slots_[s] == key) return s;
    if (slots_[s] == kEmpty) return slots_.size();
  }
}

bool PairSet::insert(std::uint32_t a, std::uint32_t b) {
  if (a == b) throw std::invalid_argument("PairSet: a pair needs two different ids");
  if (4 * (size_ + 1) > 3 * slots_.size()) grow();
  const std::uint64_t key = keyOf(a, b);
  const std::size_t mask = slots_.size() - 1;
  std::size_t s = home(key);
  for (; slots_[s] != kEmpty; s = (s + 1) & mask)
    if (slots_[s] == key) return false;
  slots_[s] = key;
  ++size_;
  return true;
}

bool PairSet::contains(std::uint32_t a, std::uint32_t b) const {
  return find(keyOf(a, b)) != slots_.size();
}

bool PairSet::erase(std::uint32_t a, std::uint32_t b) {
  const std::size_t s = find(keyOf(a, b));
  if (s == slots_.size()) return false;
  eraseSlot(s);
  return true;
}

void PairSet::eraseSlot(std::size_t hole) {
  // Backward shift: walk the run after the hole and move back each key whose home does not lie
  // (cyclically) between the hole and its slot, so that every key stays reachable from its home.
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t s = (hole + 1) & mask; slots_[s] != kEmpty; s = (s + 1) & mask) {
    const std::size_t h = home(slots_[s]);
    const bool stays = ((s - h) & mask) < ((s - hole) & mask);
    if (stays) continue;
    slots_[hole] = slots_[s];
    hole = s;
  }
  slots_[hole] = kEmpty;
  --size_;
}

void PairSet::eraseAllWith(std::uint32_t a) {
  eraseIf([a](std::uint32_t lo, std::uint32_t hi) { return lo == a || hi == a; });
}

void PairSet::grow() {
  std::vector<std::uint64_t> old(2 * slots_.size(), kEmpty);
  old.swap(slots_);
  --shift_;
  const std::size_t mask = slots_.size() - 1;
  for (const std::uint64_t key : old) {
    if (key == kEmpty) continue;
    std::size_t s = home(key);
    while (slots_[s] != kEmpty) s = (s + 1) & mask;
    slots_[s] = key;
  }
}

}  // namespace discsim
