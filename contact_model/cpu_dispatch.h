// SPDX-License-Identifier: MIT
// DISCSIM_CLONES marks a kernel for GCC function multi-versioning: it is compiled for plain
// x86-64 and for the AVX2 (x86-64-v3) and AVX-512 (x86-64-v4) levels, and the dynamic loader binds
// the best one the CPU runs. With -ffp-contract=off (CMakeLists.txt) all versions give the same
// bits. Off for clang, other CPUs and the sanitizer builds (DISCSIM_NO_CLONES: ifunc resolvers
// run at load time, before the sanitizer runtime is set up).
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(DISCSIM_NO_CLONES)
#define DISCSIM_CLONES __attribute__((target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4")))
#else
#define DISCSIM_CLONES
#endif
