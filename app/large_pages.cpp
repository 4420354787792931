// SPDX-License-Identifier: MIT
// Large blocks on transparent huge pages (2 MiB), for the programs that step large beds (discsim,
// the bench programs). Linked into them as an object, not into the libraries: it replaces the
// process's operator new.
//
// At 100 000 beads a step walks some 40 MB of bead arrays, Verlet list and springs in scattered
// order, and every list build maps fresh arrays (read-outs, carried pairs) that are freed again
// afterwards. On 4 KiB pages that is a TLB miss on most partner loads and a page fault per 4 KiB
// touched. Blocks of 2 MiB and more are placed on a huge-page boundary and advised MADV_HUGEPAGE
// before anything touches them, so that the kernel backs them with huge pages where it runs THP
// in "madvise" mode (where it runs "always", only the alignment is new). The advice only changes
// the pages under the memory, never what is computed. It costs up to 2 MiB of resident memory per
// large block (its last, partly used huge page) and 2 MiB of address space (the alignment).
//
// Memory still comes from malloc and goes back with free (the default operator delete), so heap
// accounting (mallinfo2) is unchanged. Under AddressSanitizer this file is empty: the sanitizer
// replaces operator new itself and would report malloc'd memory freed with delete.
#include "large_pages.h"

#include <sys/mman.h>

#include <cstdint>
#include <cstdlib>
#include <new>

#ifndef DISCSIM_ASAN

namespace {
constexpr std::size_t kHugePage = std::size_t{2} << 20;  ///< x86-64 and arm64 PMD size, bytes
constexpr std::uintptr_t kSmallPage = 4096;              ///< bytes

/// A block of at least a huge page, starting on a huge-page boundary (glibc maps it on its own and
/// keeps its header in the small page before it), advised before anything touches it: the kernel
/// then backs it with huge pages from the first byte. Null if out of memory.
void* hugePageBlock(std::size_t bytes) {
  void* p = nullptr;
  if (posix_memalign(&p, kHugePage, bytes) != 0) return nullptr;
  const std::uintptr_t begin = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t end = (begin + bytes + kSmallPage - 1) & ~(kSmallPage - 1);
  // Advice, not a request: a kernel without THP refuses it (EINVAL) and the block stays on
  // small pages.
  madvise(p, end - begin, MADV_HUGEPAGE);
  return p;
}
}  // namespace

// The other forms (arrays, nothrow) call this one in libstdc++; the default operator delete
// frees either kind of block.
void* operator new(std::size_t bytes) {
  for (;;) {
    void* p = bytes >= kHugePage ? hugePageBlock(bytes) : std::malloc(bytes == 0 ? 1 : bytes);
    if (p) return p;
    std::new_handler handler = std::get_new_handler();
    if (!handler) throw std::bad_alloc();
    handler();
  }
}

#endif  // DISCSIM_ASAN
