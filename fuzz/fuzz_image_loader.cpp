// SPDX-License-Identifier: MIT
// libFuzzer target: discsim::fuzz::imageLoader, the image loader of `classify` and `compare`
// (regimes/image_io.h) on bytes in memory (fuzz/image_harness.h says what it does with an input).
// Built only when regimes/image_io.h exists (see fuzz/CMakeLists.txt).
#include <cstddef>
#include <cstdint>

#include "fuzz/image_harness.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)discsim::fuzz::imageLoader(data, size);
  return 0;
}
