// SPDX-License-Identifier: MIT
#include "slurm.h"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "atomic_file.h"
#include "physics/filling.h"

namespace discsim::doe {

namespace fs = std::filesystem;

namespace {

std::string hms(double seconds) {
  const long t = std::max(60L, static_cast<long>(std::ceil(seconds / 60.0)) * 60);
  char buf[40];
  if (t >= 86400)
    std::snprintf(buf, sizeof buf, "%ld-%02ld:%02ld:00", t / 86400, (t % 86400) / 3600,
                  (t % 3600) / 60);
  else
    std::snprintf(buf, sizeof buf, "%02ld:%02ld:00", t / 3600, (t % 3600) / 60);
  return buf;
}

/// Single-quoted for bash.
std::string quote(const std::string& s) {
  std::string q = "'";
  for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

bool validTime(const std::string& t) {
  // [D-]HH:MM:SS, MM:SS or minutes, the forms sbatch --time accepts that we pass through.
  if (t.empty()) return false;
  for (char ch : t)
    if (!std::isdigit(static_cast<unsigned char>(ch)) && ch != ':' && ch != '-') return false;
  return std::count(t.begin(), t.end(), ':') <= 2 && std::count(t.begin(), t.end(), '-') <= 1;
}

void writeScript(const fs::path& p, const std::string& text) {
  writeFileAtomically(p, [&](std::ostream& o) { o << text; });
  fs::permissions(p, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                         fs::perms::others_read | fs::perms::others_exec);
}

}  // namespace

double estimateRunSeconds(const Campaign& c, double particleStepsPerSecond) {
  double longest = 0.0;
  for (const auto& r : c.design.runs) {
    CaseConfig config;
    config.loadFile(c.caseFile(r));
    const DiscCase dc = config.toDiscCase();
    const double beads = static_cast<double>(
        beadsForFillDegree(dc.fillFraction, dc.disc, dc.solidFraction, dc.beadDiameter));
    const double steps = (config.number("run.settle_max_s") + config.number("run.time_s")) /
                         config.number("run.time_step_s");
    longest = std::max(longest, beads * steps / particleStepsPerSecond);
  }
  return longest;
}

fs::path writeSlurm(const Campaign& c, const SlurmOptions& o) {
  if (!o.timePerRun.empty() && !validTime(o.timePerRun))
    throw InputError("--time-per-run " + o.timePerRun +
                     ": expected [D-]HH:MM:SS, MM:SS or minutes");
  if (o.cpusPerTask < 1) throw InputError("--cpus-per-task must be at least 1");
  if (o.maxParallel < 0) throw InputError("--max-parallel must be 0 (no limit) or more");
  if (!(o.particleStepsPerSecond > 0))
    throw InputError("--rate must be positive (particle-steps per second)");
  const fs::path dir = fs::absolute(c.dir).lexically_normal();
  const fs::path slurm = dir / "slurm";
  fs::create_directories(slurm / "logs");
  // Twice the estimate plus 10 minutes: the time limit is a guard, and a task that hits it
  // keeps its checkpoint and resumes when the array is submitted again.
  const std::string time = o.timePerRun.empty()
                               ? hms(2.0 * estimateRunSeconds(c, o.particleStepsPerSecond) + 600.0)
                               : o.timePerRun;
  const std::string name = "discsim-" + dir.filename().string();
  const std::size_t n = c.design.runs.size();

  std::ostringstream a;
  a << "#!/bin/bash\n"
    << "# discsim doe slurm: campaign " << dir.string() << " (design " << c.design.id << ", " << n
    << " runs), one array task per run.\n"
    << "# Resume-safe: a task skips a finished run and resumes an unfinished one from its\n"
    << "# checkpoint; submit again (bash submit.sh) after a timeout or a node failure.\n"
    << "#SBATCH --job-name=" << name << "\n"
    << "#SBATCH --array=1-" << n
    << (o.maxParallel > 0 ? std::string("%").append(std::to_string(o.maxParallel)) : std::string())
    << "\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --cpus-per-task=" << o.cpusPerTask << "\n"
    << "#SBATCH --mem=" << o.memPerTask << "\n"
    << "#SBATCH --time=" << time << "\n"
    << "#SBATCH --output=" << (slurm / "logs" / "run-%a.out").string() << "\n"
    << "#SBATCH --open-mode=append\n"
    << "#SBATCH --requeue\n";
  if (!o.partition.empty()) a << "#SBATCH --partition=" << o.partition << "\n";
  if (!o.niceness.empty()) a << "#SBATCH --nice=" << o.niceness << "\n";
  a << "set -euo pipefail\n"
    << "DISCSIM=" << quote(o.binary.string()) << "\n"
    << "CAMPAIGN=" << quote(dir.string()) << "\n"
    << "# the run's threads: the CPUs Slurm gave the task\n"
    << "export DISCSIM_THREADS=\"${SLURM_CPUS_PER_TASK:-1}\"\n"
    << "echo \"task ${SLURM_ARRAY_TASK_ID} of job ${SLURM_ARRAY_JOB_ID} on $(hostname) at "
       "$(date -u +%FT%TZ)\"\n"
    << "exec \"$DISCSIM\" doe run \"$CAMPAIGN\" --only \"$SLURM_ARRAY_TASK_ID\" -j 1 "
       "--status-interval 600\n";
  writeScript(slurm / "run-array.sbatch", a.str());

  std::ostringstream k;
  k << "#!/bin/bash\n"
    << "# discsim doe slurm: collect step of campaign " << dir.string()
    << " (runs after the array, whatever its outcome).\n"
    << "#SBATCH --job-name=" << name << "-collect\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --cpus-per-task=1\n"
    << "#SBATCH --mem=1G\n"
    << "#SBATCH --time=00:10:00\n"
    << "#SBATCH --output=" << (slurm / "logs" / "collect.out").string() << "\n"
    << "#SBATCH --open-mode=append\n";
  if (!o.partition.empty()) k << "#SBATCH --partition=" << o.partition << "\n";
  k << "set -euo pipefail\n"
    << "exec " << quote(o.binary.string()) << " doe collect " << quote(dir.string()) << "\n";
  writeScript(slurm / "collect.sbatch", k.str());

  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Submits the run array and the collect step (after the array) of campaign " << dir.string()
    << ".\n"
    << "set -euo pipefail\n"
    << "cd " << quote(slurm.string()) << "\n"
    << "array=$(sbatch --parsable run-array.sbatch)\n"
    << "array=${array%%;*}\n"
    << "collect=$(sbatch --parsable --dependency=afterany:${array} collect.sbatch)\n"
    << "collect=${collect%%;*}\n"
    << "echo \"${array}\" > array-job-id\n"
    << "echo \"${collect}\" > collect-job-id\n"
    << "echo \"submitted run array ${array} (" << n << " tasks, --time " << time
    << " each) and collect step ${collect}\"\n";
  writeScript(slurm / "submit.sh", s.str());
  return slurm / "submit.sh";
}

}  // namespace discsim::doe
