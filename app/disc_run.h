// SPDX-License-Identifier: MIT
// `discsim run`: the study's protocol on one case, with its outputs.
//
//   fill   N = FD (pi D^2 L / 4) phi / (pi d^3 / 6) beads, placed without overlap;
//   settle the pan at rest until the bed is still (or run.settle_max_s);
//   spin   the pan at RS for run.time_s; responses are averaged over the last run.window_s.
//
// Output directory OUT (written as OUT.partial and renamed when complete, so a directory named
// OUT is always a finished run):
//   case.toml            the resolved case, every key
//   log.txt              what was printed, with diagnostics
//   timeseries.csv       time, energy, contacts, forces, bed height ... every output interval
//   summary.json         the responses under stable names (see writeSummary in disc_run.cpp)
//   velocity_profile.csv the window-averaged profile on the reference line
//   vtu/*.vtu, snapshots.pvd   ParaView snapshots every output.snapshot_interval_s
// While running, OUT.partial/checkpoint.bin is rewritten atomically every
// output.checkpoint_interval_s (the one before it kept as checkpoint.prev.bin); `discsim run
// --resume OUT` continues from it and gives the same summary as an uninterrupted run (bit for bit
// in every simulated quantity). A checkpoint is checksummed (app/checkpoint.h): a corrupt or
// truncated one is refused with a message naming the file and the fault, and the resume falls
// back to checkpoint.prev.bin (timeseries.csv and samples.bin are cut back to its sizes); with
// no good checkpoint the resume fails with exit code 2.
//
// Every step is checked (physics/health_check.h): NaN, a bead escaping through a wall, kinetic
// energy above its physical bound or an overlap far beyond sane stop the run at once with a
// diagnostic (bead, position, velocity, deepest contact, time step against its limits) in
// log.txt and on stderr; OUT.partial stays without summary.json; exit code 4.
//
// Exit codes: 0 complete and healthy; 1 complete with beads lost over the lip (or a failure
// outside the simulation); 2 bad input (or nothing to resume from); 3 stopped on request
// (stopAfterWallSeconds); 4 numerical failure (kExitNumericalFailure).
#pragma once

#include <filesystem>
#include <functional>
#include <iosfwd>

#include "case_file.h"

namespace discsim {

class World;

struct RunRequest {
  CaseConfig config;
  std::filesystem::path out;  ///< final output directory
  bool resume = false;        ///< continue OUT.partial from its checkpoint
  bool progress = true;       ///< live progress line on stderr
  int threads = 0;            ///< worker threads; 0 = DISCSIM_THREADS or all cores
  double stopAfterWallSeconds =
      0.0;  ///< testing aid: stop (as if killed) after this much wall time
  /// Testing aid: called after each spinning step k (1-based) before the health check, e.g. to
  /// inject a NaN.
  std::function<void(World&, long)> afterSpinStep;
};

/// Exit code of a run stopped by a numerical guard (NaN, escape, energy blow-up, overlap).
inline constexpr int kExitNumericalFailure = 4;

/// Runs the case; returns 0 when complete and healthy, 1 when the run finished with lost beads,
/// 3 when stopped early (stopAfterWallSeconds), kExitNumericalFailure when a numerical guard
/// stopped it. Throws InputError on bad input or when no good checkpoint is left to resume.
int runCase(const RunRequest& request, std::ostream& console);

/// The partial (work) directory of an output directory.
std::filesystem::path partialDir(const std::filesystem::path& out);

}  // namespace discsim
