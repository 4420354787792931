// SPDX-License-Identifier: MIT
// `discsim render`, `discsim plot` and `discsim sheet` on small finished runs made here (the
// pan filled as a run fills it, one snapshot, a summary and a time series), the VTU snapshots
// read back exactly, and bad input refused with exit code 2 and no file.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "app_test_util.h"
#include "case_file.h"
#include "render/png_io.h"
#include "vtu_reader.h"
#include "vtu_writer.h"

namespace discsim {
namespace {

namespace fs = std::filesystem;
using testutil::TempDir;

int discsim(const std::string& args, const std::string& environment = "") {
  const std::string cmd =
      environment + " " + std::string(DISCSIM_BINARY) + " " + args + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

/// A finished run as `discsim run` leaves it, at FD 0.59 % (~500 beads), RS `rpm`: the beads
/// where the filling puts them, after 50 steps (2 ms), 0.5 ms of them "settling".
void makeRun(const fs::path& dir, double rpm) {
  CaseConfig config;
  config.set("run.fill_degree_percent", CaseValue(0.59));
  config.set("run.speed_rpm", CaseValue(rpm));
  fs::create_directories(dir / "vtu");
  std::ofstream(dir / "case.toml") << config.toToml();
  auto world = makeDiscWorld(config.toDiscCase());
  for (int k = 0; k < 50; ++k) world->step();  // world time 2 ms
  writeVtu(dir / "vtu" / "snapshot_00000.vtu", *world);
  writePvd(dir / "snapshots.pvd", {{world->time(), "vtu/snapshot_00000.vtu"}});
  nlohmann::json s;
  s["fill_degree_percent"] = 0.59;
  s["inclination_deg"] = 50.0;
  s["speed_rpm"] = rpm;
  s["settle_time_s"] = 0.0005;  // the snapshot is 1.5 ms into spinning
  s["sim_time_s"] = 1.0;
  s["window_s"] = 0.5;
  s["centrifuging"] = false;
  s["departure_angle_deg"] = 42.5;
  s["passive_layer_m"] = 0.02;
  s["active_layer_m"] = 0.01;
  s["velocity_profile"] = nlohmann::json::array();
  for (int k = 0; k < 5; ++k)
    s["velocity_profile"].push_back({{"distance_from_rim_m", 0.0075 * k},
                                     {"streamwise_velocity_mps", 0.1 - 0.05 * k},
                                     {"speed_mps", std::abs(0.1 - 0.05 * k)}});
  std::ofstream(dir / "summary.json") << s.dump(2);
  std::ofstream ts(dir / "timeseries.csv");
  ts << "time_s,phase,kinetic_energy_J,potential_energy_J,contacts_pp,contacts_pw,"
        "contacts_per_bead,max_force_pp_N,max_force_pw_N,centroid_height_m,max_overlap_ratio,"
        "beads_lost\n";
  for (int k = 0; k <= 10; ++k)
    ts << 0.1 * k << "," << (k < 3 ? "settle" : "spin") << "," << 0.01 * k << ",0,100,10,"
       << 1.0 + 0.1 * k << ",0.1,0.1," << -0.08 + 0.001 * k << ",0.01,0\n";
}

std::string chunk(const std::vector<render::TextChunk>& text, const std::string& key) {
  for (const auto& [k, v] : text)
    if (k == key) return v;
  return "<missing>";
}

TEST(RenderCli, RenderWritesTheAskedImageWithTheCaseInItsTextChunks) {
  TempDir tmp("render-cli");
  makeRun(tmp.path() / "run", 20);
  const fs::path png = tmp.path() / "side.png";
  ASSERT_EQ(discsim("render " + (tmp.path() / "run").string() +
                    " --view side --color layer --size 200 -o " + png.string()),
            0);
  std::vector<render::TextChunk> text;
  const render::Image img = render::readPng(png, &text);
  EXPECT_EQ(img.width, 200);
  EXPECT_EQ(img.height, 200);
  EXPECT_EQ(chunk(text, "discsim.time_s"), "0.001500");
  EXPECT_EQ(chunk(text, "discsim.view"), "side");
  EXPECT_EQ(chunk(text, "discsim.coloring"), "layer");
  EXPECT_EQ(chunk(text, "discsim.speed_rpm"), "20");
  EXPECT_NE(chunk(text, "discsim.case").find("fill_degree_percent = 0.59"), std::string::npos)
      << chunk(text, "discsim.case");
}

TEST(RenderCli, BadInputExitsWith2AndWritesNothing) {
  TempDir tmp("render-cli-bad");
  makeRun(tmp.path() / "run", 20);
  const std::string run = (tmp.path() / "run").string();
  const fs::path png = tmp.path() / "x.png";
  EXPECT_EQ(discsim("render " + (tmp.path() / "nothing").string() + " -o " + png.string()), 2);
  EXPECT_EQ(discsim("render " + run + " --view top -o " + png.string()), 2);
  EXPECT_EQ(discsim("render " + run + " --color rainbow -o " + png.string()), 2);
  EXPECT_EQ(discsim("render " + run + " --size 4 -o " + png.string()), 2);
  EXPECT_EQ(discsim("render " + run + " --fov 200 -o " + png.string()), 2);
  EXPECT_EQ(discsim("render " + run + " -o " + (tmp.path() / "no" / "x.png").string()), 2);
  EXPECT_EQ(discsim("plot " + (tmp.path() / "nothing").string()), 2);
  EXPECT_FALSE(fs::exists(png));
}

TEST(RenderCli, PlotWritesTheProfileAndTheTimeSeries) {
  TempDir tmp("plot-cli");
  const fs::path run = tmp.path() / "run";
  makeRun(run, 20);
  ASSERT_EQ(discsim("plot " + run.string()), 0);
  const render::Image profile = render::readPng(run / "velocity_profile.png");
  const render::Image series = render::readPng(run / "timeseries.png");
  EXPECT_EQ(profile.width, 1000);
  EXPECT_EQ(profile.height, 700);
  EXPECT_EQ(series.width, 1000);
  EXPECT_EQ(series.height, 1200);
}

TEST(RenderCli, SheetPutsSpeedsSideBySideInARowPerInclination) {
  TempDir tmp("sheet-cli");
  for (int rpm : {30, 10}) makeRun(tmp.path() / ("rs" + std::to_string(rpm)), rpm);
  const fs::path png = tmp.path() / "sheet.png";
  ASSERT_EQ(discsim("sheet " + (tmp.path() / "rs30").string() + " " +
                    (tmp.path() / "rs10").string() + " --tile 128 -o " + png.string()),
            0);
  const render::Image sheet = render::readPng(png);
  // Two tiles of 128 px and the gaps in one row; one row of tile + labels under the title.
  EXPECT_GT(sheet.width, 2 * 128);
  EXPECT_LT(sheet.width, 2 * 128 + 60);
  EXPECT_GT(sheet.height, 128 + 30);
  EXPECT_LT(sheet.height, 2 * 128);
}

// A run of 20 ms (FD 0.59 %, no snapshots) with frames every 10 ms and 64 px images.
const std::string kTinyRun =
    "run --fd 0.59 --time 0.02 --window 0.01 --no-progress --set run.settle_max_s=0.02 "
    "--set output.snapshot_interval_s=0 --image-size 64 ";

TEST(RenderCli, RunWritesImagesPlotsAndFramesOrNoneWithNoImages) {
  TempDir tmp("run-images");
  const fs::path out = tmp.path() / "run";
  ASSERT_EQ(discsim(kTinyRun + "--frames 0.01 --out " + out.string()), 0);
  for (const char* f : {"front-photo.png", "front-speed.png", "timeseries.png",
                        "frames/front-photo_00001.png", "frames/front-photo_00002.png"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_EQ(render::readPng(out / "front-photo.png").width, 64);
  EXPECT_FALSE(fs::exists(out / "frames/front-photo_00003.png"));
  const fs::path bare = tmp.path() / "bare";
  ASSERT_EQ(discsim(kTinyRun + "--no-images --out " + bare.string()), 0);
  EXPECT_FALSE(fs::exists(bare / "front-photo.png"));
  EXPECT_FALSE(fs::exists(bare / "timeseries.png"));
  EXPECT_FALSE(fs::exists(bare / "frames"));
}

TEST(RenderCli, RunCompletesWithAWarningWhenRenderingFails) {
  TempDir tmp("run-no-gl");
  const fs::path out = tmp.path() / "run";
  // A Gallium driver that does not exist: no GL context can be made.
  ASSERT_EQ(discsim(kTinyRun + "--frames 0.01 --out " + out.string(), "GALLIUM_DRIVER=nosuch"), 0);
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  EXPECT_FALSE(fs::exists(out / "front-photo.png"));
  EXPECT_FALSE(fs::exists(out / "frames/front-photo_00001.png"));
  EXPECT_TRUE(fs::exists(out / "timeseries.png"));  // plots need no GL
  const std::string log = testutil::slurp(out / "log.txt");
  EXPECT_NE(log.find("warning: images not written, rendering failed: GALLIUM_DRIVER=nosuch"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("warning: frames not written"), std::string::npos) << log;
  EXPECT_EQ(discsim("render " + out.string() + " -o " + (tmp.path() / "x.png").string(),
                    "GALLIUM_DRIVER=nosuch"),
            2);  // no snapshots in this run: refused before any rendering
}

TEST(VtuReader, ReadsBackExactlyWhatWriteVtuWrote) {
  TempDir tmp("vtu-reader");
  CaseConfig config;
  config.set("run.fill_degree_percent", CaseValue(0.59));
  auto world = makeDiscWorld(config.toDiscCase());
  world->particles().velocity[3] = {0.1, -1.0 / 3.0, 2e-17};
  world->particles().lost[5] = 1;
  writeVtu(tmp.path() / "a.vtu", *world);
  const VtuSnapshot s = readVtu(tmp.path() / "a.vtu");
  const ParticleStore& p = world->particles();
  ASSERT_EQ(s.position.size(), p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(s.position[i], p.position[i]);
    EXPECT_EQ(s.velocity[i], p.velocity[i]);
    EXPECT_EQ(s.radius[i], p.radius[i]);
    EXPECT_EQ(s.lost[i], p.lost[i]);
  }
  EXPECT_EQ(s.time, world->time());
  writePvd(tmp.path() / "s.pvd", {{0.5, "vtu/a&b.vtu"}, {1.0 / 3.0, "c.vtu"}});
  const auto entries = readPvd(tmp.path() / "s.pvd");
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_EQ(entries[0].second, "vtu/a&b.vtu");
  EXPECT_EQ(entries[1].first, 1.0 / 3.0);
  std::ofstream(tmp.path() / "bad.vtu") << "<VTKFile><Piece NumberOfPoints=\"2\">";
  EXPECT_THROW(readVtu(tmp.path() / "bad.vtu"), InputError);
}

}  // namespace
}  // namespace discsim
