// SPDX-License-Identifier: MIT
// libFuzzer target: discsim::fuzz::cliValues (fuzz/harness.h says what it does with an input).
#include <cstddef>
#include <cstdint>

#include "fuzz/harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)discsim::fuzz::cliValues(data, size);
  return 0;
}
