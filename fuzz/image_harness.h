// SPDX-License-Identifier: MIT
// What fuzz_image_loader does with one input, shared with the regression test that replays the
// inputs it found (tests/app/fuzz_regression_test.cpp); apart from fuzz/harness.h because it needs
// regimes/ (OpenCV), which the other targets do not link.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "fuzz/harness.h"
#include "regimes/image_io.h"

namespace discsim::fuzz {

/// The image loader of `classify` and `compare` (regimes/image_io.h, OpenCV imgcodecs) on bytes
/// in memory. A bad image may be refused only with std::invalid_argument (the documented refusal
/// of regimes/image_io.h) or std::runtime_error; anything else is a finding.
inline Outcome imageLoader(const std::uint8_t* data, std::size_t size) {
  try {
    (void)loadImageBytes(data, size);
    return Outcome::Accepted;
  } catch (const std::invalid_argument&) {
    return Outcome::Refused;
  } catch (const std::runtime_error&) {
    return Outcome::Refused;
  }
}

}  // namespace discsim::fuzz
