// SPDX-License-Identifier: MIT
// `discsim doe slurm`: a campaign as a Slurm job array, one array task per run, and a collect step
// that depends on the array. Each task runs `discsim doe run CAMPAIGN --only $SLURM_ARRAY_TASK_ID`,
// which skips a finished run and resumes an unfinished one from its checkpoint, so a task that is
// requeued, timed out and resubmitted, or submitted twice never repeats finished work (a per-run
// lock keeps two tasks off the same run).
#pragma once

#include <filesystem>
#include <string>

#include "campaign.h"

namespace discsim::doe {

struct SlurmOptions {
  std::filesystem::path binary;           ///< the discsim executable the tasks run (absolute)
  std::string timePerRun;                 ///< --time of each task, "[D-]HH:MM:SS"; empty = estimate
  double particleStepsPerSecond = 2.0e5;  ///< speed assumed by the estimate
  int cpusPerTask = 1;
  std::string memPerTask = "2G";
  std::string partition;  ///< empty = the cluster's default
  int maxParallel = 0;    ///< array throttle (%M); 0 = none
  std::string niceness;   ///< empty = none; else passed as --nice=N
};

/// Estimated wall time of the campaign's longest run, s: beads x steps (settling cap + spinning)
/// / particle-steps per second.
double estimateRunSeconds(const Campaign& c, double particleStepsPerSecond);

/// Writes CAMPAIGN/slurm/{run-array.sbatch, collect.sbatch, submit.sh} and creates
/// slurm/logs/; returns the path of submit.sh.
std::filesystem::path writeSlurm(const Campaign& c, const SlurmOptions& options);

}  // namespace discsim::doe
