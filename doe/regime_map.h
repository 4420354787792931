// SPDX-License-Identifier: MIT
// `discsim regime-map`: the flow regime over a sweep of speeds (and inclinations, fills), run as
// a campaign (doe/campaign.h) or collected from finished runs, drawn as a map.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace discsim {

struct RegimeMapOptions {
  std::filesystem::path out;                ///< the map's directory (a doe campaign)
  std::vector<double> speeds_rpm;           ///< RS levels
  std::vector<double> inclinations_deg;     ///< AI levels
  std::vector<double> fills_percent;        ///< FD levels
  std::vector<std::filesystem::path> runs;  ///< instead of planning: collect these finished runs
  std::string caseFile;                     ///< base case ("" = the study's centre point)
  std::vector<std::string> sets;            ///< key=value overrides of the base case
  double time_s = 4.0, window_s = 1.5;      ///< spinning time and averaging window per run
  bool fromSnapshots = false;    ///< classify from the VTU snapshots (classify --from-snapshots)
  int jobs = 1;                  ///< runs at the same time
  std::filesystem::path binary;  ///< discsim executable of the child runs ("" = this one)
};

/// `discsim regime-map`: plans (or resumes) the sweep as a campaign in options.out and runs it,
/// or collects options.runs; then writes OUT/regime-map.png (regime per point in the RS-AI plane
/// per FD with the Froude lines Fr = omega^2 R / (g sin AI) = 1e-3, 1e-2, 0.1 and 1, and the
/// departure angle against RS) and OUT/regime-map.csv / .json (one row per run: FD, AI, RS, Fr,
/// label, margin, departure angle, features). Returns 0 when every run gave a label.
int regimeMap(const RegimeMapOptions& options, std::ostream& out);

}  // namespace discsim
