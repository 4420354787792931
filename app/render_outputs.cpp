// SPDX-License-Identifier: MIT
#include "render_outputs.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "render/overlay.h"
#include "render/plot.h"
#include "vtu_reader.h"

namespace discsim {

namespace fs = std::filesystem;

namespace {

std::string format(const char* fmt, auto... args) {
  char buf[512];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

render::PanPose poseOf(const DiscSpec& spec, double spinAngle, double angularSpeed) {
  render::PanPose pan;
  pan.radius = spec.radius;
  pan.depth = spec.depth;
  pan.lipRadius = spec.lipRadius;
  pan.inclination = spec.inclination;
  pan.origin = spec.origin;
  pan.spinAngle = spinAngle;
  pan.angularSpeed = angularSpeed;
  return pan;
}

/// Caption and PNG text chunks of a case at a time since spinning started.
void describe(render::Scene& scene, const CaseConfig& config, double spinTime, double worldTime) {
  const double fd = config.number("run.fill_degree_percent"),
               ai = config.number("run.inclination_deg"), rs = config.number("run.speed_rpm");
  scene.time = spinTime;
  scene.caption = format("t = %.2f s   FD %g %%   AI %g°   RS %g rpm", spinTime, fd, ai, rs);
  scene.metadata = {{"discsim.fill_degree_percent", format("%g", fd)},
                    {"discsim.inclination_deg", format("%g", ai)},
                    {"discsim.speed_rpm", format("%g", rs)},
                    {"discsim.world_time_s", format("%.6f", worldTime)},
                    {"discsim.case", config.toToml()}};
}

/// The columns of a CSV file with a header line, by name.
std::map<std::string, std::vector<double>> readCsv(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot read " + path.string());
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ',');) names.push_back(name);
  std::map<std::string, std::vector<double>> columns;
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::size_t k = 0;
    for (std::string cell; std::getline(row, cell, ',') && k < names.size(); ++k) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      columns[names[k]].push_back(end != cell.c_str() ? v : std::nan(""));
    }
  }
  return columns;
}

}  // namespace

nlohmann::json readJson(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot read " + path.string() + " (is this a finished run?)");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path.string() + ": " + e.what());
  }
}

double numberIn(const nlohmann::json& j, const char* key, const fs::path& path) {
  if (!j.contains(key) || !j[key].is_number())
    throw InputError(path.string() + ": no number '" + key + "'");
  return j[key].get<double>();
}

CaseConfig caseOfRun(const fs::path& run) {
  CaseConfig config;
  if (!fs::exists(run / "case.toml"))
    throw InputError(run.string() + " is not a discsim run directory (no case.toml)");
  config.loadFile(run / "case.toml");
  return config;
}

render::Scene sceneOf(const World& world, const CaseConfig& config, double spinStart) {
  render::Scene scene;
  const ParticleStore& p = world.particles();
  const std::vector<int> contacts = world.contactCounts();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.lost[i]) continue;
    scene.position.push_back(p.position[i]);
    scene.radius.push_back(p.radius[i]);
    scene.velocity.push_back(p.velocity[i]);
    scene.contacts.push_back(i < contacts.size() ? contacts[i] : 0);
  }
  const DiscGeometry& disc = *world.disc();
  scene.pan = poseOf(disc.spec(), disc.spinAngle(), disc.angularSpeed());
  describe(scene, config, world.time() - spinStart, world.time());
  return scene;
}

render::Scene sceneOfRun(const fs::path& run, std::optional<double> time) {
  const CaseConfig config = caseOfRun(run);
  const nlohmann::json summary = readJson(run / "summary.json");
  const double settle = numberIn(summary, "settle_time_s", run / "summary.json");
  if (!fs::exists(run / "snapshots.pvd"))
    throw InputError(run.string() +
                     " has no snapshots (snapshots.pvd): run it with "
                     "output.snapshot_interval_s > 0");
  const auto snapshots = readPvd(run / "snapshots.pvd");
  if (snapshots.empty()) throw InputError((run / "snapshots.pvd").string() + " lists no snapshot");
  std::size_t best = snapshots.size() - 1;
  if (time) {
    for (std::size_t k = 0; k < snapshots.size(); ++k)
      if (std::abs(snapshots[k].first - settle - *time) <
          std::abs(snapshots[best].first - settle - *time))
        best = k;
  }
  const VtuSnapshot snap = readVtu(run / snapshots[best].second);
  const DiscCase c = config.toDiscCase();
  render::Scene scene;
  for (std::size_t i = 0; i < snap.position.size(); ++i) {
    if (snap.lost[i]) continue;
    scene.position.push_back(snap.position[i]);
    scene.radius.push_back(snap.radius[i]);
    scene.velocity.push_back(snap.velocity[i]);
    scene.contacts.push_back(snap.contacts[i]);
  }
  const double spinTime = snap.time - settle;
  scene.pan = poseOf(c.disc, c.spinSpeed * spinTime, c.spinSpeed);
  describe(scene, config, spinTime, snap.time);
  return scene;
}

std::vector<std::string> writeRunImages(render::Renderer& renderer, const render::Scene& scene,
                                        const fs::path& dir, int size) {
  render::RenderOptions options;
  options.width = options.height = size;
  std::vector<std::string> written;
  for (const auto coloring : {render::Coloring::Photo, render::Coloring::Speed}) {
    options.coloring = coloring;
    const std::string name = std::string("front-") + render::coloringName(coloring) + ".png";
    render::renderToPng(renderer, scene, options, dir / name);
    written.push_back(name);
  }
  return written;
}

std::vector<std::string> writeRunPlots(const fs::path& dir) {
  const nlohmann::json summary = readJson(dir / "summary.json");
  const fs::path summaryPath = dir / "summary.json";
  const std::string conditions =
      format("FD %g %%, AI %g°, RS %g rpm", numberIn(summary, "fill_degree_percent", summaryPath),
             numberIn(summary, "inclination_deg", summaryPath),
             numberIn(summary, "speed_rpm", summaryPath));
  std::vector<std::string> written;

  // Velocity profile, as the study's figures: velocity against the distance from the rim.
  if (summary.contains("velocity_profile") && !summary["velocity_profile"].empty()) {
    plot::Figure fig;
    fig.title = "Velocity profile, " + conditions;
    fig.xlabel = "distance from the rim along the reference line (mm)";
    fig.ylabel = "velocity (m/s)";
    plot::Series streamwise, speed;
    streamwise.label = "streamwise (+ = with the wall)";
    streamwise.points = true;
    speed.label = "speed";
    speed.points = true;
    for (const auto& p : summary["velocity_profile"]) {
      const double u = 1e3 * p.value("distance_from_rim_m", std::nan(""));
      streamwise.x.push_back(u);
      streamwise.y.push_back(p.value("streamwise_velocity_mps", std::nan("")));
      speed.x.push_back(u);
      speed.y.push_back(p.value("speed_mps", std::nan("")));
    }
    fig.series = {streamwise, speed};
    fig.hlines = {{0.0, ""}};
    if (summary["passive_layer_m"].is_number()) {
      const double passive = summary["passive_layer_m"].get<double>();
      fig.vlines.push_back({1e3 * passive, "passive/active interface"});
      if (summary["active_layer_m"].is_number())
        fig.vlines.push_back(
            {1e3 * (passive + summary["active_layer_m"].get<double>()), "free surface"});
    }
    plot::savePng(fig, dir / "velocity_profile.png");
    written.push_back("velocity_profile.png");
  }

  // Time series: settling and spinning, the window marked.
  auto columns = readCsv(dir / "timeseries.csv");
  for (const char* c : {"time_s", "contacts_per_bead", "kinetic_energy_J", "centroid_height_m"})
    if (columns[c].empty()) throw InputError((dir / "timeseries.csv").string() + ": no " + c);
  const double settle = numberIn(summary, "settle_time_s", summaryPath);
  const double end = settle + numberIn(summary, "sim_time_s", summaryPath);
  const double window = numberIn(summary, "window_s", summaryPath);
  auto panel = [&](const char* column, const std::string& title, const std::string& ylabel,
                   double scale) {
    plot::Figure f;
    f.title = title;
    f.xlabel = "time (s)";
    f.ylabel = ylabel;
    plot::Series s;
    s.x = columns["time_s"];
    for (double v : columns[column]) s.y.push_back(scale * v);
    f.series = {s};
    f.vlines = {{settle, "spinning"}, {end - window, "window"}};
    return f;
  };
  std::vector<plot::Figure> panels = {
      panel("contacts_per_bead", "Contacts per bead (pp), " + conditions, "contacts per bead", 1),
      panel("kinetic_energy_J", "Kinetic energy", "kinetic energy (J)", 1),
      panel("centroid_height_m", "Bed centroid height above the base centre", "height (mm)", 1e3)};
  plot::savePng(panels, dir / "timeseries.png", 1000, 1200);
  written.push_back("timeseries.png");
  return written;
}

void writeSheet(const std::vector<fs::path>& runs, const fs::path& out, render::Coloring coloring,
                int tileSize) {
  if (runs.empty()) throw InputError("sheet: no runs given");
  struct Entry {
    double ai, rs, fd;
    render::Scene scene;
    std::vector<std::string> lines;
  };
  std::vector<Entry> entries;
  for (const fs::path& run : runs) {
    const fs::path summaryPath = run / "summary.json";
    const nlohmann::json s = readJson(summaryPath);
    Entry e{numberIn(s, "inclination_deg", summaryPath),
            numberIn(s, "speed_rpm", summaryPath),
            numberIn(s, "fill_degree_percent", summaryPath),
            sceneOfRun(run, std::nullopt),
            {}};
    e.scene.caption.clear();  // the labels go under the tile
    e.lines.push_back(format("AI %g°, RS %g rpm", e.ai, e.rs));
    if (s.value("centrifuging", false))
      e.lines.push_back("centrifuging (no departure)");
    else if (s["departure_angle_deg"].is_number())
      e.lines.push_back(format("departure angle %.1f°", s["departure_angle_deg"].get<double>()));
    else
      e.lines.push_back("departure angle: none found");
    if (s.contains("regime") && s["regime"].is_object() && s["regime"]["label"].is_string())
      e.lines.push_back("regime: " + s["regime"]["label"].get<std::string>());
    entries.push_back(std::move(e));
  }
  // Rows by inclination, speeds increasing to the right.
  std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return a.ai != b.ai ? a.ai < b.ai : a.rs < b.rs;
  });
  std::size_t columns = 0;
  for (std::size_t k = 0, run = 0; k < entries.size(); ++k) {
    run = (k > 0 && entries[k].ai == entries[k - 1].ai) ? run + 1 : 1;
    columns = std::max(columns, run);
  }
  render::Renderer renderer;
  render::RenderOptions options;
  options.coloring = coloring;
  options.width = options.height = std::max(256, tileSize);
  std::vector<render::SheetTile> tiles;
  double fd = entries.front().fd;
  bool sameFd = true;
  for (std::size_t k = 0; k < entries.size(); ++k) {
    // A new inclination starts a new row: pad the row before it.
    if (k > 0 && entries[k].ai != entries[k - 1].ai)
      while (tiles.size() % columns != 0) tiles.push_back({});
    tiles.push_back({renderer.render(entries[k].scene, options), entries[k].lines});
    sameFd = sameFd && entries[k].fd == fd;
  }
  const std::string title = std::string("Front views (") + render::coloringName(coloring) + ")" +
                            (sameFd ? format(", FD %g %%", fd) : std::string()) +
                            ", rows by inclination";
  const render::Image sheet =
      render::composeSheet(title, tiles, static_cast<int>(columns), tileSize);
  render::writePng(out, sheet, {{"Software", "discsim"}, {"Title", title}});
}

}  // namespace discsim
