// SPDX-License-Identifier: MIT
// How the list builds hold memory. releaseMemory hands a container's storage back to the allocator.
// `v = {}` and `v.clear()` keep a vector's capacity (the former calls operator=(initializer_list),
// which assigns in place), so memory meant to be dropped between list builds would stay held;
// swapping with an empty one frees it.
#pragma once

#include <cstddef>
#include <utility>

namespace discsim {

template <class Container>
void releaseMemory(Container& c) {
  Container().swap(c);
}

// Grows a vector's capacity to at least n with a little headroom, so that the next list builds
// (whose sizes drift by a few per cent) reuse the storage instead of mapping a fresh array each.
template <class Vector>
void reserveWithHeadroom(Vector& v, std::size_t n) {
  if (n > v.capacity()) v.reserve(n + n / 32 + 256);
}

// Cuts a vector's capacity back to its size and that headroom when it holds more than half as
// much again (grown by doubling at a first list build, whose size nothing gave beforehand): the
// builds after reuse the trimmed storage. One copy, at such a build only.
template <class Vector>
void trimToHeadroom(Vector& v) {
  const std::size_t n = v.size();
  if (v.capacity() <= n + n / 2 + 256) return;
  Vector fit;
  reserveWithHeadroom(fit, n);
  fit.assign(v.begin(), v.end());
  v.swap(fit);
}

}  // namespace discsim
