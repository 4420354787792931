// SPDX-License-Identifier: MIT
// A campaign: one directory holding a planned design and its runs.
//
//   CAMPAIGN/campaign.json    the design (factors, coding, runs in coded and natural values)
//   CAMPAIGN/design.csv       the design table: run, group, kind, coded and natural values
//   CAMPAIGN/cases/NAME.toml  one complete case file per run (every key resolved)
//   CAMPAIGN/runs/NAME/       a finished run (`discsim run` output; NAME.partial while running)
//   CAMPAIGN/runs/NAME.log    what the run printed, appended over restarts
//   CAMPAIGN/runs/NAME.failed the exit status of the last attempt, when it failed
//   CAMPAIGN/results.csv      the design table with every scalar response (collect)
//   CAMPAIGN/slurm/           the sbatch job array and collect step (discsim doe slurm)
//   CAMPAIGN/fit/RESPONSE/    the fitted model and its plots (discsim doe fit)
//   CAMPAIGN/report.html      the campaign on one page (discsim doe report)
#pragma once

#include <filesystem>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "case_file.h"
#include "design.h"

namespace discsim::doe {

struct Campaign {
  std::filesystem::path dir;
  Design design;

  std::filesystem::path caseFile(const Run& r) const;
  std::filesystem::path runDir(const Run& r) const;
  std::filesystem::path logFile(const Run& r) const;
  /// The run's summary.json (throws InputError when the run is not finished).
  nlohmann::json summary(const Run& r) const;
};

/// Writes a new campaign for `design`, each run's case being `base` with the run's factor values
/// and fixed keys set; every case is validated first (InputError naming the run). The directory
/// must not exist; it is built beside its final name and renamed when complete.
Campaign planCampaign(const std::filesystem::path& dir, const Design& design,
                      const CaseConfig& base);
/// Reads CAMPAIGN/campaign.json; InputError naming the file when it is missing or malformed.
Campaign loadCampaign(const std::filesystem::path& dir);

enum class RunStatus { Pending, Started, Checkpointed, Running, Done, Failed };
const char* statusName(RunStatus s);
/// Where a run stands on disk (Running: another process holds its lock).
RunStatus runStatus(const Campaign& c, const Run& r);

/// One line per run and a count per status.
void printStatus(const Campaign& c, std::ostream& out);

struct LocalRunOptions {
  int jobs = 1;                         ///< runs at the same time
  std::vector<std::string> only;        ///< run names or 1-based indices; empty = all
  std::filesystem::path binary;         ///< the discsim executable the runs are started with
  double statusIntervalSeconds = 60.0;  ///< a summary line this often while runs go on
};

/// Runs the campaign's unfinished runs, `jobs` at a time, each as a child process
/// `discsim run CASE --out RUN` (or `discsim run --resume RUN` when a partial run exists), with
/// its output appended to runs/NAME.log. Finished runs are skipped; a run another process is
/// running (its lock is held) is left alone. Writes results.csv at the end. Returns 0 when every
/// selected run is done, 1 when some failed, 130 when interrupted (SIGINT/SIGTERM: the runs are
/// stopped and resume on the next call).
int runLocal(const Campaign& c, const LocalRunOptions& options, std::ostream& out);

/// Writes CAMPAIGN/results.csv (design columns, status, every numeric summary field of the
/// finished runs; empty cells for unfinished ones); returns the number of finished runs.
int collectResults(const Campaign& c);

/// The scalar (number or boolean) fields of a summary, in the file's order.
std::vector<std::string> scalarFields(const nlohmann::json& summary);

/// The runs selected by names or 1-based indices (InputError naming the bad one).
std::vector<const Run*> selectRuns(const Campaign& c, const std::vector<std::string>& only);

}  // namespace discsim::doe
