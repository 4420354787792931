// SPDX-License-Identifier: MIT
// `discsim classify RUN_DIR` and `discsim regime-map --runs` through the real binary, on short
// real runs: a slow run (10 rpm) whose bed rolls and a fast one (70 rpm) in a faster regime;
// the particle label (summary.json, and again from the VTU snapshots) and the image label of the
// run's front-photo.png agree; bad input exits with 2.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "regimes/regime.h"

namespace {

namespace fs = std::filesystem;

struct Result {
  int code;
  std::string output;
};

Result discsim(const std::string& args) {
  static int calls = 0;
  const fs::path log =
      fs::temp_directory_path() / ("discsim-classify-test-" + std::to_string(getpid()) + "-" +
                                   std::to_string(++calls) + ".out");
  const std::string cmd = std::string(DISCSIM_BINARY) + " " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), text.str()};
}

nlohmann::json readJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

/// A short FD 5 % run at AI 50 deg and `rpm`, VTU snapshots every 0.05 s in the last 0.5 s, made
/// once per test process.
fs::path shortRun(int rpm) {
  const fs::path out =
      fs::temp_directory_path() /
      ("discsim-classify-test-rs" + std::to_string(rpm) + "-" + std::to_string(getpid()));
  if (fs::exists(out / "summary.json")) return out;
  fs::remove_all(out);
  fs::remove_all(out.string() + ".partial");
  const Result r = discsim("run --fd 5 --ai 50 --rs " + std::to_string(rpm) +
                           " --time 1.5 --window 0.5 --no-progress --set run.settle_max_s=0.5 "
                           "--set output.snapshot_interval_s=0.05 --image-size 512 --out " +
                           out.string());
  // Complete: exit 0, or 1 when beads were flung over the lip (at 70 rpm, Froude 0.96, a bead
  // or two may leave in 1.5 s; which ones is chaotic, so the count is not asserted).
  EXPECT_TRUE(r.code == 0 || (r.code == 1 && fs::exists(out / "summary.json") &&
                              readJson(out / "summary.json")["beads_lost"].get<long>() > 0))
      << r.output;
  return out;
}

TEST(ClassifyCli, SlowRunRollsAndFastRunIsFasterFromSummaryAndSnapshots) {
  const fs::path slow = shortRun(10), fast = shortRun(70);
  for (const auto& [run, expectRolling] : {std::pair{slow, true}, std::pair{fast, false}}) {
    const nlohmann::json s = readJson(run / "summary.json");
    ASSERT_TRUE(s.contains("regime")) << s.dump(2);
    const auto label = discsim::regimeFromName(s["regime"]["label"].get<std::string>());
    ASSERT_TRUE(label.has_value());
    if (expectRolling)
      EXPECT_EQ(*label, discsim::FlowRegime::Rolling) << s["regime"].dump(2);
    else
      EXPECT_TRUE(*label == discsim::FlowRegime::Cascading ||
                  *label == discsim::FlowRegime::Cataracting)
          << s["regime"].dump(2);
    EXPECT_GT(s["regime"]["features"]["samples"].get<long>(), 5);

    // The image classifier on the run's own front photo agrees with the particles.
    const fs::path imageJson = run.string() + "-image.json";
    const Result image =
        discsim("classify " + (run / "front-photo.png").string() + " --json " + imageJson.string());
    ASSERT_EQ(image.code, 0) << image.output;
    EXPECT_EQ(readJson(imageJson)["label"], s["regime"]["label"]) << image.output;

    const fs::path json = run.string() + "-classify.json";
    const Result fromSummary = discsim("classify " + run.string() + " --json " + json.string());
    ASSERT_EQ(fromSummary.code, 0) << fromSummary.output;
    const nlohmann::json c = readJson(json);
    EXPECT_EQ(c["label"], s["regime"]["label"]);
    EXPECT_EQ(c["source"], "summary");
    EXPECT_NE(fromSummary.output.find(c["label"].get<std::string>()), std::string::npos);

    // The VTU snapshots of the window are the same instants as the samples: same features.
    const Result fromVtu =
        discsim("classify --from-snapshots " + run.string() + " --json " + json.string());
    ASSERT_EQ(fromVtu.code, 0) << fromVtu.output;
    const nlohmann::json v = readJson(json);
    EXPECT_EQ(v["source"], "snapshots");
    EXPECT_EQ(v["label"], c["label"]);
    for (const char* f : {"slip_ratio", "rim_coverage", "surface_nonflatness"})
      EXPECT_NEAR(v["features"][f].get<double>(), c["features"][f].get<double>(),
                  1e-6 + 1e-3 * std::abs(c["features"][f].get<double>()))
          << f;
  }
  // The faster run carries the bed further round: a larger departure angle.
  EXPECT_GT(readJson(fast / "summary.json")["departure_angle_deg"].get<double>(),
            readJson(slow / "summary.json")["departure_angle_deg"].get<double>() + 5.0);

  // regime-map over the two finished runs.
  const fs::path map =
      fs::temp_directory_path() / ("discsim-classify-test-map-" + std::to_string(getpid()));
  fs::remove_all(map);
  const Result m =
      discsim("regime-map " + map.string() + " --runs " + slow.string() + " " + fast.string());
  ASSERT_EQ(m.code, 0) << m.output;
  for (const char* f : {"regime-map.png", "departure-angle.png", "regime-map.csv"})
    EXPECT_TRUE(fs::exists(map / f)) << f;
  const nlohmann::json rows = readJson(map / "regime-map.json");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0]["speed_rpm"].get<double>(), 10.0);  // sorted by speed
  EXPECT_EQ(rows[0]["label"], "rolling");
  // Fr = omega^2 R / (g sin AI) at 70 rpm, R = 0.175 m, AI 50 deg.
  const double omega = 70.0 * 2.0 * M_PI / 60.0;
  EXPECT_NEAR(rows[1]["froude"].get<double>(),
              omega * omega * 0.175 / (9.81 * std::sin(50.0 * M_PI / 180.0)), 1e-9);
}

TEST(ClassifyCli, BadInputExitsWith2) {
  const fs::path empty =
      fs::temp_directory_path() / ("discsim-classify-test-empty-" + std::to_string(getpid()));
  fs::create_directories(empty);
  Result r = discsim("classify " + empty.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("summary.json"), std::string::npos) << r.output;
  r = discsim("classify /nonexistent/run");
  EXPECT_EQ(r.code, 2) << r.output;
  r = discsim("regime-map " + (empty / "map").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--rs"), std::string::npos) << r.output;
  r = discsim("regime-map " + (empty / "map").string() + " --rs 10 --time 1 --window 2");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_FALSE(fs::exists(empty / "map" / "campaign.json"));
}

}  // namespace
