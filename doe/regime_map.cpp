// SPDX-License-Identifier: MIT
#include "doe/regime_map.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <ostream>
#include <set>
#include <tuple>

#include "atomic_file.h"
#include "case_file.h"
#include "doe/campaign.h"
#include "physics/disc_setup.h"
#include "regime_run.h"
#include "render/plot.h"
#include "render_outputs.h"

namespace discsim {
namespace fs = std::filesystem;

namespace {

std::string fmt(const char* f, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

/// Froude number of the disc in the base plane, omega^2 R / (g sin AI).
double froude(double rpm, double aiDeg, double radius, double g) {
  const double omega = rpm * 2.0 * std::numbers::pi / 60.0;
  return omega * omega * radius / (g * std::sin(aiDeg * std::numbers::pi / 180.0));
}

}  // namespace

int regimeMap(const RegimeMapOptions& o, std::ostream& out) {
  std::vector<fs::path> runs = o.runs;
  if (runs.empty()) {
    doe::Campaign campaign;
    if (fs::exists(o.out / "campaign.json")) {
      campaign = doe::loadCampaign(o.out);
      out << "regime map: resuming the sweep in " << o.out.string() << "\n";
    } else {
      if (o.speeds_rpm.empty()) throw InputError("regime-map: --rs needs at least one speed");
      CaseConfig base;
      if (!o.caseFile.empty()) base.loadFile(o.caseFile);
      for (const std::string& s : o.sets) {
        const auto eq = s.find('=');
        if (eq == std::string::npos)
          throw InputError("--set " + s + ": expected section.key=value");
        base.setFromText(s.substr(0, eq), s.substr(eq + 1));
      }
      base.set("run.time_s", CaseValue(o.time_s));
      base.set("run.window_s", CaseValue(o.window_s));
      std::vector<doe::Factor> factors = {
          {"FD", "run.fill_degree_percent", "%", 5.0, 1.0, {}},
          {"AI", "run.inclination_deg", "deg", 50.0, 1.0, {}},
          {"RS", "run.speed_rpm", "rpm", 20.0, 1.0, {}},
      };
      auto orDefault = [&](const std::vector<double>& v, const char* key) {
        return v.empty() ? std::vector<double>{base.number(key)} : v;
      };
      doe::Design design = doe::fullFactorial(
          factors, {orDefault(o.fills_percent, "run.fill_degree_percent"),
                    orDefault(o.inclinations_deg, "run.inclination_deg"), o.speeds_rpm});
      design.id = "regime-map";
      design.description = "regime map: full factorial over FD x AI x RS";
      campaign = doe::planCampaign(o.out, design, base);
      out << "regime map: planned " << design.runs.size() << " runs in " << o.out.string() << "\n";
    }
    doe::LocalRunOptions run;
    run.jobs = o.jobs;
    run.binary = o.binary.empty() ? fs::read_symlink("/proc/self/exe") : o.binary;
    const int code = doe::runLocal(campaign, run, out);
    if (code == 130) return code;
    for (const doe::Run& r : campaign.design.runs)
      if (fs::exists(campaign.runDir(r) / "summary.json")) runs.push_back(campaign.runDir(r));
  } else {
    fs::create_directories(o.out);
  }

  // One row per run.
  struct Row {
    double fd, ai, rs, fr, departure;
    FlowRegime regime;
    nlohmann::json json;
  };
  std::vector<Row> rows;
  double radius = 0.175, g = 9.81;
  for (const fs::path& run : runs) {
    const nlohmann::json j = classifyRun(run, o.fromSnapshots);
    const DiscCase c = caseOfRun(run).toDiscCase();
    radius = c.disc.radius;
    g = c.world.gravity.norm();
    Row row;
    row.fd = j["fill_degree_percent"].get<double>();
    row.ai = j["inclination_deg"].get<double>();
    row.rs = j["speed_rpm"].get<double>();
    row.fr = froude(row.rs, row.ai, radius, g);
    row.departure = j["departure_angle_deg"].is_number() ? j["departure_angle_deg"].get<double>()
                                                         : std::nan("");
    row.regime = *regimeFromName(j["label"].get<std::string>());
    row.json = j;
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw InputError("regime-map: no finished run to map");
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
    return std::tie(a.fd, a.ai, a.rs) < std::tie(b.fd, b.ai, b.rs);
  });

  nlohmann::json all = nlohmann::json::array();
  for (const Row& r : rows) {
    nlohmann::json j = r.json;
    j["froude"] = r.fr;
    all.push_back(j);
  }
  writeFileAtomically(o.out / "regime-map.json",
                      [&](std::ostream& s) { s << all.dump(2) << "\n"; });
  writeFileAtomically(o.out / "regime-map.csv", [&](std::ostream& s) {
    s << "fill_degree_percent,inclination_deg,speed_rpm,froude,label,margin,runner_up,"
         "departure_angle_deg,slip_ratio,rim_coverage,free_flight_fraction,surface_angle_deg,"
         "surface_angle_std_deg,surface_curvature,surface_nonflatness,run\n";
    for (const Row& r : rows) {
      const nlohmann::json& f = r.json["features"];
      auto cell = [](const nlohmann::json& v) {
        return v.is_number() ? fmt("%.6g", v.get<double>()) : std::string();
      };
      s << fmt("%g", r.fd) << "," << fmt("%g", r.ai) << "," << fmt("%g", r.rs) << ","
        << fmt("%.5g", r.fr) << "," << regimeName(r.regime) << "," << cell(r.json["margin"]) << ","
        << r.json["runner_up"].get<std::string>() << "," << cell(r.json["departure_angle_deg"])
        << "," << cell(f["slip_ratio"]) << "," << cell(f["rim_coverage"]) << ","
        << cell(f["free_flight_fraction"]) << "," << cell(f["surface_angle_deg"]) << ","
        << cell(f["surface_angle_std_deg"]) << "," << cell(f["surface_curvature"]) << ","
        << cell(f["surface_nonflatness"]) << "," << r.json["run"].get<std::string>() << "\n";
    }
  });

  // The map: one image per fill degree (regime-map.png for the first).
  std::set<double> fills;
  for (const Row& r : rows) fills.insert(r.fd);
  std::vector<std::string> written;
  for (double fd : fills) {
    plot::CategoryMap map;
    map.title = "Flow regime, FD " + fmt("%g", fd) + " % (label under each point: departure angle)";
    map.xlabel = "rotational speed RS (rpm)";
    map.ylabel = "inclination AI (deg)";
    // The legend lists the regimes this map shows, in the order of increasing speed.
    std::set<int> shown;
    for (const Row& r : rows)
      if (r.fd == fd) shown.insert(regimeOrder(r.regime));
    std::map<int, int> index;
    for (int k : shown) {
      index[k] = static_cast<int>(map.categoryNames.size());
      map.categoryNames.emplace_back(regimeName(kAllRegimes[static_cast<std::size_t>(k)]));
    }
    double aiMin = 90, aiMax = 0, rsMax = 0;
    for (const Row& r : rows) {
      if (r.fd != fd) continue;
      map.x.push_back(r.rs);
      map.y.push_back(r.ai);
      map.category.push_back(index[regimeOrder(r.regime)]);
      map.pointLabels.push_back(std::isfinite(r.departure) ? fmt("%.0f°", r.departure) : "-");
      aiMin = std::min(aiMin, r.ai), aiMax = std::max(aiMax, r.ai), rsMax = std::max(rsMax, r.rs);
    }
    const double lo = std::max(5.0, aiMin - 40.0), hi = std::min(85.0, aiMax + 40.0);
    for (double fr : {1e-3, 1e-2, 0.1, 1.0}) {
      plot::Series s;
      s.label = "Fr = " + fmt("%g", fr);
      for (int k = 0; k <= 40; ++k) {
        const double ai = lo + (hi - lo) * k / 40.0;
        const double omega = std::sqrt(fr * g * std::sin(ai * std::numbers::pi / 180.0) / radius);
        const double rpm = omega * 60.0 / (2.0 * std::numbers::pi);
        if (rpm > 1.15 * rsMax) continue;
        s.x.push_back(rpm);
        s.y.push_back(ai);
      }
      if (s.x.size() >= 2) map.overlays.push_back(s);
    }
    const std::string name = fills.size() == 1 || fd == *fills.begin()
                                 ? std::string("regime-map.png")
                                 : "regime-map-fd" + fmt("%g", fd) + ".png";
    plot::savePng(map, o.out / name);
    written.push_back(name);
  }
  // Departure angle against speed, a curve per (FD, AI).
  plot::Figure fig;
  fig.title = "Angle of departure (from the lowest rim point, + with the rotation)";
  fig.xlabel = "rotational speed RS (rpm)";
  fig.ylabel = "departure angle (deg)";
  std::map<std::pair<double, double>, plot::Series> curves;
  for (const Row& r : rows) {
    if (!std::isfinite(r.departure)) continue;
    plot::Series& s = curves[{r.fd, r.ai}];
    s.label = "FD " + fmt("%g", r.fd) + " %, AI " + fmt("%g", r.ai) + "°";
    s.points = true;
    s.x.push_back(r.rs);
    s.y.push_back(r.departure);
  }
  for (auto& [key, s] : curves) fig.series.push_back(s);
  if (!fig.series.empty()) {
    plot::savePng(fig, o.out / "departure-angle.png");
    written.push_back("departure-angle.png");
  }

  out << "regime map of " << rows.size() << " runs:\n";
  for (const Row& r : rows) {
    char line[200];
    std::snprintf(
        line, sizeof line,
        "  FD %4g %%  AI %4g deg  RS %5g rpm  Fr %8.2e  %-12s margin %.2f  departure %s deg\n",
        r.fd, r.ai, r.rs, r.fr, std::string(regimeName(r.regime)).c_str(),
        r.json["margin"].get<double>(),
        std::isfinite(r.departure) ? fmt("%.1f", r.departure).c_str() : "-");
    out << line;
  }
  out << "wrote";
  for (const auto& n : written) out << " " << (o.out / n).string();
  out << ", " << (o.out / "regime-map.csv").string() << ", " << (o.out / "regime-map.json").string()
      << "\n";
  return 0;
}

}  // namespace discsim
