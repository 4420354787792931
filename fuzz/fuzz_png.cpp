// SPDX-License-Identifier: MIT
// libFuzzer target: discsim::fuzz::png (fuzz/harness.h says what it does with an input).
#include <cstddef>
#include <cstdint>

#include "fuzz/harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)discsim::fuzz::png(data, size);
  return 0;
}
