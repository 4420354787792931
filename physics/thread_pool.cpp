// SPDX-License-Identifier: MIT
#include "physics/thread_pool.h"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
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
    if (n >= 1) return n;
  }
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

ThreadPool::ThreadPool(int threads) {
  if (threads < 1) throw std::invalid_argument("thread count must be >= 1");
  workers_.reserve(static_cast<std::size_t>(threads - 1));
  for (int t = 1; t < threads; ++t) workers_.emplace_back([this, t] { workerLoop(t); });
}

ThreadPool::~ThreadPool() {
  stop_ = true;
  job_ = nullptr;
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
  for (std::thread& w : workers_) w.join();
}

void ThreadPool::run(const std::function<void(int)>& job) {
  if (workers_.empty()) {
    job(0);
    return;
  }
  job_ = &job;
  pending_.store(static_cast<int>(workers_.size()), std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_release);
  generation_.notify_all();
  job(0);
  // The caller waits by spinning and yielding (a worker finishing last does not notify).
  waitUntil([this] { return pending_.load(std::memory_order_acquire) == 0; }, nullptr, 0);
  job_ = nullptr;
}

void ThreadPool::workerLoop(int thread) {
  unsigned seen = 0;
  for (;;) {
    waitUntil([&] { return generation_.load(std::memory_order_acquire) != seen; }, &generation_,
              seen);
    seen = generation_.load(std::memory_order_acquire);
    if (stop_) return;
    (*job_)(thread);
    pending_.fetch_sub(1, std::memory_order_acq_rel);
  }
}

}  // namespace discsim
