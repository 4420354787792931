// SPDX-License-Identifier: MIT
// A fixed team of worker threads for the step's loops (fork-join, the caller takes part).
//
// Why not OpenMP: a DEM step is three short parallel loops (~50-150 us each at 4 000 beads), so the
// team must wait for work by spinning. libgomp's default policy spins up to GOMP_SPINCOUNT
// (300 000 iterations) without yielding; on a machine shared with other jobs a spinning thread
// keeps its core while the thread it waits for is descheduled, and a 2-thread run fell to
// 0.14 M particle-steps/s against 2.2 M with one thread (bench_disc, FD 5 %, load average 9).
// OMP_WAIT_POLICY=passive avoids that but sleeps in the kernel at every barrier. Here a waiting
// thread spins briefly (pause), then yields its core, then sleeps (std::atomic::wait), so a
// quiet machine gets spin-speed handoffs and a busy one degrades to the one-thread speed.
//
// run() calls a job once on each thread of the team: World gives thread t the force blocks
// t, t + T, ... and fixes every summation order by the blocks, so results do not depend on T.
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <thread>
#include <vector>

namespace discsim {

/// The default team size: $DISCSIM_THREADS if set (>= 1), else the hardware threads (>= 1).
int defaultThreadCount();

class ThreadPool {
 public:
  /// threads in 1..256: the caller plus threads - 1 workers.
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }

  /// Calls job(thread) once on each of the threads 0 .. participants - 1 (all by default) and
  /// waits for them. Threads beyond that wake but neither run the job nor hold the caller, so
  /// threads that have no work cost no wait, even while the OS has them descheduled.
  void run(const std::function<void(int)>& job, int participants = -1);

 private:
  void workerLoop(int thread);
  /// Hands out the next job word (only the caller writes it) and wakes the workers.
  void publish(unsigned participantsLess1);

  std::vector<std::thread> workers_;
  const std::function<void(int)>* job_ = nullptr;
  // The job word: a generation count (bumped to hand out a job, or to stop) above the job's
  // participant count less one (low kParticipantBits). One word, so a worker that skipped a job
  // and wakes late never pairs one job's generation with another's participants.
  static constexpr unsigned kParticipantBits = 8;
  std::atomic<unsigned> word_{0};
  std::atomic<int> pending_{0};    ///< participating workers still running the current job
  std::atomic<bool> stop_{false};  ///< a worker that skipped a job may read it while it is set
};

}  // namespace discsim
