// SPDX-License-Identifier: MIT
// A set of unordered pairs of 32-bit ids: the broadphase's record of which boxes overlap.
//
// Bullet's sweep and prune reports each overlap as it begins and ends (addOverlappingPair,
// removeOverlappingPair); its own pair cache keeps a 32-byte btBroadphasePair per overlap plus a
// hash table and a chain array, about 500 bytes per bead in a settled bed (7.7 overlaps per bead).
// This set keeps one 8-byte key per overlap in an open-addressing table (linear probing, kept at
// most three quarters full, deletion by backward shift so that no tombstones build up): 11 to 21
// bytes per overlap, and a lookup reads one or two cache lines.
#pragma once

#include <cstdint>
#include <vector>

namespace discsim {

class PairSet {
 public:
  PairSet() { clear(); }

  /// Adds {a, b} (a != b, in either order); false if it was there already.
  bool insert(std::uint32_t a, std::uint32_t b);
  /// Removes {a, b}; false if it was not there.
  bool erase(std::uint32_t a, std::uint32_t b);
  bool contains(std::uint32_t a, std::uint32_t b) const;
  /// Removes every pair that holds id a.
  void eraseAllWith(std::uint32_t a);
  /// Removes every pair {lo, hi} (lo < hi) for which gone(lo, hi) holds, in one pass over the
  /// table: the removal of many ids at once costs one scan, not one scan each.
  template <class Gone>
  void eraseIf(Gone&& gone) {
    // Keys only ever move back (cyclically) into a hole, so a key moved by a removal lands on the
    // slot just emptied or beyond it: that slot is looked at again and none is passed over. (A
    // key wrapped from the front to the back has been looked at already, and kept.)
    for (std::size_t s = 0; s < slots_.size();) {
      const std::uint64_t key = slots_[s];
      if (key != kEmpty &&
          gone(static_cast<std::uint32_t>(key >> 32), static_cast<std::uint32_t>(key)))
        eraseSlot(s);
      else
        ++s;
    }
  }
  /// Empties the set and gives back its table.
  void clear();

  std::size_t size() const { return size_; }
  std::size_t capacity() const { return slots_.size(); }

  /// Calls f(lo, hi) for every pair, lo < hi, in table order.
  template <class F>
  void forEach(F&& f) const {
    for (const std::uint64_t key : slots_)
      if (key != kEmpty) f(static_cast<std::uint32_t>(key >> 32), static_cast<std::uint32_t>(key));
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  static constexpr std::size_t kMinCapacity = 1024;

  static std::uint64_t keyOf(std::uint32_t a, std::uint32_t b) {
    return a < b ? (std::uint64_t{a} << 32) | b : (std::uint64_t{b} << 32) | a;
  }
  std::size_t home(std::uint64_t key) const {  // Fibonacci hashing: the product's top bits
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> shift_);
  }
  std::size_t find(std::uint64_t key) const;  ///< its slot, or capacity() if absent
  void eraseSlot(std::size_t slot);
  void grow();

  std::vector<std::uint64_t> slots_;
  std::size_t size_ = 0;
  int shift_ = 64;
};

}  // namespace discsim
