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
// output.checkpoint_interval_s; `discsim run --resume OUT` continues from it and gives the same
// summary as an uninterrupted run (bit for bit in every simulated quantity).
#pragma once

#include <filesystem>
#include <iosfwd>

#include "case_file.h"

namespace discsim {

struct RunRequest {
  CaseConfig config;
  std::filesystem::path out;  ///< final output directory
  bool resume = false;        ///< continue OUT.partial from its checkpoint
  bool progress = true;       ///< live progress line on stderr
  int threads = 0;            ///< worker threads; 0 = DISCSIM_THREADS or all cores
  double stopAfterWallSeconds =
      0.0;  ///< testing aid: stop (as if killed) after this much wall time
};

/// Runs the case; returns 0 when complete and healthy, 1 when the run finished with lost beads
/// or NaN, 3 when stopped early (stopAfterWallSeconds). Throws InputError on bad input.
int runCase(const RunRequest& request, std::ostream& console);

/// The partial (work) directory of an output directory.
std::filesystem::path partialDir(const std::filesystem::path& out);

}  // namespace discsim
