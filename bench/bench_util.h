// SPDX-License-Identifier: MIT
// Helpers shared by the bench/ programs (not part of the simulator).
#pragma once

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "physics/world.h"

namespace discsim::bench {

/// The Verlet criterion of a --verlet value: pairs, relative or half-skin (checked by the CLI).
inline VerletCriterion verletCriterionNamed(const std::string& name) {
  return name == "half-skin" ? VerletCriterion::HalfSkin
         : name == "pairs"   ? VerletCriterion::RelativePairs
                             : VerletCriterion::RelativeDisplacement;
}

/// The median of v (the mean of the two middle values for an even count); v must not be empty.
inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 == 1 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

/// Pins the calling thread to CPU `cpu` (children forked later inherit it); false if it cannot
/// be (a CPU this process may not use, or out of range).
inline bool pinThisThread(int cpu) {
  if (cpu < 0 || cpu >= CPU_SETSIZE) return false;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

/// Time per element of a streaming update of a 160 KB array (it stays in a core's L2 cache) on
/// CPU `cpu`, from a thread pinned there (unit: ns), or -1 if the thread cannot be pinned. On a
/// shared VM the cores' speeds differ and drift over minutes, most in such memory-bound loops;
/// a two-thread step waits for the slower core at each barrier, so this puts a number on it.
inline double coreProbe(int cpu) {
  double result = -1.0;
  std::thread probe([&] {
    if (!pinThisThread(cpu)) return;
    std::vector<double> a(20000, 1.0);
    constexpr int kPasses = 5000;
    const auto t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < kPasses; ++r) {
      for (double& x : a) x = x * 1.0000001 + 1e-12;
      asm volatile("" : : "r"(a.data()) : "memory");  // keep every pass
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    result = 1e9 * s / (static_cast<double>(kPasses) * static_cast<double>(a.size()));
  });
  probe.join();
  return result;
}

/// Round trip of one cache line between threads pinned to CPUs a and b (unit: ns), or -1 if they
/// cannot be pinned: what each value shared by two threads costs when it changes hands (the
/// bead data at the force blocks' boundary, the pool's job word). Measured on the 2-vCPU VM of
/// bench/results/performance-two-threads-2026-12-18.md: 440-450 ns with the host's vCPUs far
/// apart, 66-112 ns with them close together.
inline double cacheLineRoundTrip(int a, int b) {
  constexpr int kTrips = 20000;
  alignas(64) std::atomic<int> flag{0};
  std::atomic<bool> pinned{true};
  auto pinTo = [&](int cpu) {
    if (!pinThisThread(cpu)) pinned = false;
  };
  double result = -1.0;
  std::thread first([&] {
    pinTo(a);
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < kTrips && pinned; ++i) {
      flag.store(2 * i + 1, std::memory_order_release);
      while (flag.load(std::memory_order_acquire) != 2 * i + 2 && pinned) {
      }
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (pinned) result = 1e9 * s / kTrips;
  });
  std::thread second([&] {
    pinTo(b);
    for (int i = 0; i < kTrips && pinned; ++i) {
      while (flag.load(std::memory_order_acquire) != 2 * i + 1 && pinned) {
      }
      flag.store(2 * i + 2, std::memory_order_release);
    }
  });
  first.join();
  second.join();
  return result;
}

/// Prints coreProbe for each CPU the process may run on, tagged `when`.
inline void printCoreProbe(const char* when) {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (sched_getaffinity(0, sizeof allowed, &allowed) != 0) return;
  std::printf("core probe %-6s (ns per element of a 160 KB streaming loop, lower is faster):",
              when);
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu)
    if (CPU_ISSET(cpu, &allowed)) {
      const double t = coreProbe(cpu);
      if (t < 0.0)
        std::printf("  cpu%d not measured (cannot pin)", cpu);
      else
        std::printf("  cpu%d %.3f", cpu, t);
    }
  std::printf("\n");
  int firstCpu = -1;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (!CPU_ISSET(cpu, &allowed)) continue;
    if (firstCpu < 0) {
      firstCpu = cpu;
      continue;
    }
    const double trip = cacheLineRoundTrip(firstCpu, cpu);
    if (trip < 0.0)
      std::printf(
          "core probe %-6s cache-line round trip cpu%d <-> cpu%d: not measured (cannot "
          "pin threads)\n",
          when, firstCpu, cpu);
    else
      std::printf("core probe %-6s cache-line round trip cpu%d <-> cpu%d: %.0f ns\n", when,
                  firstCpu, cpu, trip);
  }
}

}  // namespace discsim::bench
