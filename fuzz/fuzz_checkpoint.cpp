// SPDX-License-Identifier: MIT
// libFuzzer target: discsim::fuzz::checkpoint (fuzz/harness.h says what it does with an input).
#include <cstddef>
#include <cstdint>

#include "fuzz/harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)discsim::fuzz::checkpoint(data, size);
  return 0;
}
