// SPDX-License-Identifier: MIT
// Hands a container's storage back to the allocator. `v = {}` and `v.clear()` keep a vector's
// capacity (the former calls operator=(initializer_list), which assigns in place), so memory
// meant to be dropped between list builds would stay held; swapping with an empty one frees it.
#pragma once

#include <utility>

namespace discsim {

template <class Container>
void releaseMemory(Container& c) {
  Container().swap(c);
}

}  // namespace discsim
