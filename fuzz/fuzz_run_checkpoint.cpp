// SPDX-License-Identifier: MIT
// libFuzzer target: discsim::fuzz::runCheckpoint, the whole checkpoint reader readCheckpoint
// (fuzz/harness.h says what it does with an input: the bytes as they are and re-sealed with a
// correct header, so that the RunState and World state behind the checksums get fuzzed too).
#include <cstddef>
#include <cstdint>

#include "fuzz/harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)discsim::fuzz::runCheckpoint(data, size);
  return 0;
}
