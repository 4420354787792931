// SPDX-License-Identifier: MIT
// libFuzzer target: the image loader of `classify` and `compare` (regimes/image_io.h, OpenCV
// imgcodecs: PNG, JPEG, ...) on bytes in memory. Built only when regimes/image_io.h exists (see
// fuzz/CMakeLists.txt). A bad image may be refused only with std::invalid_argument (the
// documented refusal of regimes/image_io.h) or std::runtime_error; anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "regimes/image_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)discsim::loadImageBytes(data, size);
  } catch (const std::invalid_argument&) {
  } catch (const std::runtime_error&) {
  }
  return 0;
}
