// SPDX-License-Identifier: MIT
// Whether app/large_pages.cpp replaces operator new in this build: not under AddressSanitizer,
// which replaces it itself (and would report malloc'd memory freed with delete).
#pragma once

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DISCSIM_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define DISCSIM_ASAN 1
#endif

namespace discsim {
#ifdef DISCSIM_ASAN
inline constexpr bool kLargePagesInUse = false;
#else
inline constexpr bool kLargePagesInUse = true;
#endif
}  // namespace discsim
