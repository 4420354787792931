// SPDX-License-Identifier: MIT
#include "physics/thread_pool.h"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string>
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace discsim {

namespace {

inline void cpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}

/// Waits until pred() holds: spin (~a few microseconds), then yield, then sleep on `word`
/// changing from `seen` (the waker notifies it).
template <class Pred>
void waitUntil(Pred pred, const std::atomic<unsigned>* word, unsigned seen) {
  for (int i = 0; i < 2000; ++i) {
    if (pred()) return;
    cpuRelax();
  }
  for (int i = 0; i < 200; ++i) {
    if (pred()) return;
    std::this_thread::yield();
  }
  while (!pred()) {
    if (word)
      word->wait(seen, std::memory_order_acquire);
    else
      std::this_thread::yield();
  }
}

}  // namespace

int defaultThreadCount() {
  if (const char* env = std::getenv("DISCSIM_THREADS")) {
    const int n = std::atoi(env);
    if (n >= 1) return std::min(n, 256);
  }
  return std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 256);
}

ThreadPool::ThreadPool(int threads) {
  if (threads < 1 || threads > (1 << kParticipantBits))
    throw std::invalid_argument("thread count must be in 1.." +
                                std::to_string(1 << kParticipantBits));
  workers_.reserve(static_cast<std::size_t>(threads - 1));
  for (int t = 1; t < threads; ++t) workers_.emplace_back([this, t] { workerLoop(t); });
}

ThreadPool::~ThreadPool() {
  stop_.store(true, std::memory_order_relaxed);  // published by the word (release)
  job_ = nullptr;
  publish(0);
  for (std::thread& w : workers_) w.join();
}

void ThreadPool::publish(unsigned participantsLess1) {
  const unsigned generation = (word_.load(std::memory_order_relaxed) >> kParticipantBits) + 1;
  word_.store((generation << kParticipantBits) | participantsLess1, std::memory_order_release);
  word_.notify_all();
}

void ThreadPool::run(const std::function<void(int)>& job, int participants) {
  if (participants < 0 || participants > size()) participants = size();
  if (participants <= 1) {
    if (participants == 1) job(0);
    return;
  }
  job_ = &job;
  pending_.store(participants - 1, std::memory_order_relaxed);
  publish(static_cast<unsigned>(participants - 1));
  job(0);
  // The caller waits by spinning and yielding (a worker finishing last does not notify).
  waitUntil([this] { return pending_.load(std::memory_order_acquire) == 0; }, nullptr, 0);
  job_ = nullptr;
}

void ThreadPool::workerLoop(int thread) {
  unsigned seen = 0;
  for (;;) {
    unsigned word = seen;
    waitUntil(
        [&] {
          word = word_.load(std::memory_order_acquire);
          return word != seen;
        },
        &word_, seen);
    seen = word;
    if (stop_.load(std::memory_order_relaxed)) return;
    const unsigned participants = (word & ((1u << kParticipantBits) - 1)) + 1;
    if (static_cast<unsigned>(thread) >= participants) continue;  // the caller does not wait
    (*job_)(thread);
    pending_.fetch_sub(1, std::memory_order_acq_rel);
  }
}

}  // namespace discsim
