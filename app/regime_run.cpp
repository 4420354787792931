// SPDX-License-Identifier: MIT
#include "regime_run.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <ostream>
#include <set>
#include <tuple>

#include "atomic_file.h"
#include "case_file.h"
#include "physics/disc_setup.h"
#include "render_outputs.h"
#include "vtu_reader.h"

namespace discsim {
namespace fs = std::filesystem;

namespace {

std::string fmt(const char* f, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

std::string numberText(const nlohmann::json& j, const char* precision = "%.4g") {
  return j.is_number() ? fmt(precision, j.get<double>()) : std::string("-");
}

/// The pan of a run as it spins (the case's pan with the case's speed).
DiscSpec spinningPan(const DiscCase& c) {
  DiscSpec spec = c.disc;
  spec.angularSpeed = c.spinSpeed;
  return spec;
}

}  // namespace

RegimeFeatures regimeFeaturesOfSnapshots(const fs::path& run) {
  const CaseConfig config = caseOfRun(run);
  const DiscCase c = config.toDiscCase();
  const nlohmann::json summary = readJson(run / "summary.json");
  const double settle = numberIn(summary, "settle_time_s", run / "summary.json");
  const double spin = numberIn(summary, "sim_time_s", run / "summary.json");
  const double window = numberIn(summary, "window_s", run / "summary.json");
  if (!fs::exists(run / "snapshots.pvd"))
    throw InputError(run.string() + " has no snapshots (snapshots.pvd) to classify");
  RegimeFeatureEstimator estimator(spinningPan(c), c.world.gravity);
  long used = 0;
  for (const auto& [time, file] : readPvd(run / "snapshots.pvd")) {
    if (time - settle <= spin - window + 1e-9) continue;
    const VtuSnapshot s = readVtu(run / file);
    estimator.add(BedSnapshot{s.position, s.velocity, s.radius, s.lost}, time);
    ++used;
  }
  if (used < 2)
    throw InputError(run.string() + ": " + std::to_string(used) +
                     " VTU snapshot(s) in the averaging window, need at least 2 (run with a "
                     "smaller output.snapshot_interval_s, e.g. 0.05)");
  return estimator.result();
}

nlohmann::json classifyRun(const fs::path& run, bool fromSnapshots) {
  const nlohmann::json summary = readJson(run / "summary.json");
  RegimeFeatures features;
  std::string source;
  const auto regime = summary.find("regime");
  if (!fromSnapshots && regime != summary.end() && regime->is_object() &&
      regime->contains("features")) {
    try {
      features = regimeFeaturesFromJson((*regime)["features"]);
    } catch (const std::invalid_argument& e) {
      throw InputError((run / "summary.json").string() + ": regime.features: " + e.what());
    }
    source = "summary";
  } else {
    features = regimeFeaturesOfSnapshots(run);
    source = "snapshots";
  }
  nlohmann::json j = regimeJson(features, classifyRegime(features));
  j["source"] = source;
  j["run"] = run.string();
  for (const char* key :
       {"fill_degree_percent", "inclination_deg", "speed_rpm", "departure_angle_deg"})
    j[key] = summary.contains(key) ? summary[key] : nlohmann::json();
  return j;
}

int classifyRunDir(const std::string& dir, std::ostream& out, bool fromSnapshots,
                   const std::string& jsonOut) {
  const nlohmann::json j = classifyRun(dir, fromSnapshots);
  out << dir << ": " << j["label"].get<std::string>() << "  (margin "
      << fmt("%.2f", j["margin"].get<double>()) << ", runner-up "
      << j["runner_up"].get<std::string>() << "; features from "
      << (j["source"] == "summary" ? "summary.json" : "the VTU snapshots of the window") << ")\n";
  out << "  FD " << numberText(j["fill_degree_percent"]) << " %, AI "
      << numberText(j["inclination_deg"]) << " deg, RS " << numberText(j["speed_rpm"])
      << " rpm, departure angle " << numberText(j["departure_angle_deg"], "%.1f") << " deg\n";
  const nlohmann::json& f = j["features"];
  const nlohmann::json& t = j["thresholds"];
  const struct {
    const char* feature;
    const char* threshold;
    const char* regime;
  } rows[] = {
      {"rim_coverage", "centrifuging_rim_coverage", "centrifuging"},
      {"slip_ratio", "slipping_slip_ratio", "slipping"},
      {"free_flight_fraction", "cataracting_free_flight_fraction", "cataracting"},
      {"surface_nonflatness", "cascading_surface_nonflatness", "cascading"},
      {"surface_angle_std_deg", "slumping_surface_angle_std_deg", "slumping"},
  };
  for (const auto& r : rows) {
    char line[160];
    std::snprintf(line, sizeof line, "  %-22s %10s   (%s at >= %s)\n", r.feature,
                  numberText(f[r.feature]).c_str(), r.regime, numberText(t[r.threshold]).c_str());
    out << line;
  }
  char line[160];
  std::snprintf(line, sizeof line, "  %-22s %10s   %-22s %10s\n", "surface_angle_deg",
                numberText(f["surface_angle_deg"], "%.2f").c_str(), "surface_curvature",
                numberText(f["surface_curvature"]).c_str());
  out << line;
  out << "  " << f["samples"].get<long>() << " snapshots, " << f["surface_samples"].get<long>()
      << " with a free surface; free flight "
      << (f["ballistic_checked"].get<bool>() ? "checked ballistic over snapshot pairs"
                                             : "from single snapshots (no ballistic test)")
      << "\n";
  if (!jsonOut.empty())
    writeFileAtomically(jsonOut, [&](std::ostream& o) { o << j.dump(2) << "\n"; });
  return 0;
}

}  // namespace discsim
