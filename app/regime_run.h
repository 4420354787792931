// SPDX-License-Identifier: MIT
// The flow regime of a finished run directory (`discsim classify RUN_DIR`) (the regime map is in
// doe/regime_map.h).
//
// classify RUN_DIR: the features come from summary.json's "regime" object (computed by `discsim
// run` over the averaging window from the response samples, output.sample_interval_s apart) and
// are labelled again under the current thresholds; with fromSnapshots, or for a run written
// before summaries had a regime, they are recomputed from the VTU snapshots that fall in the
// averaging window (the last window_s of spinning), which needs output.snapshot_interval_s small
// enough to give a few snapshots there (the ballistic test of the free-flight count needs
// snapshots at most 0.1 s apart).
#pragma once

#include <filesystem>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>

#include "regimes/regime_classifier.h"

namespace discsim {

/// Features of a finished run from its VTU snapshots in the averaging window; InputError naming
/// the run when it has fewer than 2 snapshots there.
RegimeFeatures regimeFeaturesOfSnapshots(const std::filesystem::path& run);

/// The regime object of a finished run (regimeJson plus "source": "summary" or "snapshots", and
/// the run's fill_degree_percent, inclination_deg, speed_rpm, departure_angle_deg).
nlohmann::json classifyRun(const std::filesystem::path& run, bool fromSnapshots = false);

/// `discsim classify RUN_DIR`: prints the label, margin and features; writes the JSON to
/// jsonOut when not empty (atomically). Returns 0.
int classifyRunDir(const std::string& dir, std::ostream& out, bool fromSnapshots = false,
                   const std::string& jsonOut = "");

}  // namespace discsim
