// SPDX-License-Identifier: MIT
// A run of bead pairs (i, j) held by somebody else, as the broadphase's tiles hand them to the
// neighbour list without a copy.
#pragma once

#include <span>
#include <utility>

namespace discsim {

using PairSpan = std::span<const std::pair<int, int>>;

}  // namespace discsim
