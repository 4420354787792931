// `discsim run` end to end, through the real binary: a short study case with every summary field,
// a run killed with SIGKILL and resumed giving the same summary as an uninterrupted one, and each
// bad-input class exiting with code 2 and leaving nothing that looks like a finished run; the
// same for bench/compare-liggghts.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

struct Result {
  int code;
  std::string output;
};

/// Runs a shell command line, with its stdout and stderr together.
Result shell(const std::string& line) {
  // Own file per process and call: ctest runs the tests of this file in parallel.
  static int calls = 0;
  const fs::path log = fs::temp_directory_path() / ("discsim-run-test-" + std::to_string(getpid()) +
                                                    "-" + std::to_string(++calls) + ".out");
  const std::string cmd = "{ " + line + "; } > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), text.str()};
}

Result discsim(const std::string& args) { return shell(std::string(DISCSIM_BINARY) + " " + args); }

fs::path freshDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("discsim-run-test-" + name);
  fs::remove_all(p);
  fs::remove_all(p.string() + ".partial");
  return p;
}

nlohmann::json readJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The short study case of the issue: FD 0.59 % (Design B's -alpha level), 1.5 s spinning.
const std::string kShortCase =
    "--fd 0.59 --ai 50 --rs 20 --time 1.5 --window 0.5 --no-progress "
    "--set output.snapshot_interval_s=0.5 --set output.checkpoint_interval_s=0.25";

TEST(DiscRun, ShortStudyCaseWritesEveryResponseWithPhysicalValues) {
  const fs::path out = freshDir("short");
  const Result r = discsim("run " + kShortCase + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  ASSERT_FALSE(fs::exists(out.string() + ".partial"));
  for (const char* f : {"summary.json", "timeseries.csv", "velocity_profile.csv", "case.toml",
                        "log.txt", "snapshots.pvd", "vtu/snapshot_00000.vtu", "front-photo.png",
                        "front-speed.png", "timeseries.png"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_FALSE(fs::exists(out / "checkpoint.bin"));
  EXPECT_FALSE(fs::exists(out / "samples.bin"));
  const nlohmann::json s = readJson(out / "summary.json");
  for (const char* key : {"beads",
                          "fill_degree_percent",
                          "inclination_deg",
                          "speed_rpm",
                          "sim_time_s",
                          "window_s",
                          "steady_state_time_s",
                          "contacts_per_bead",
                          "coordination_number",
                          "fc_max_N",
                          "fc_max_time_s",
                          "fc_max_position_m",
                          "fc_max_wall_N",
                          "departure_angle_deg",
                          "departure_angle_from_horizontal_deg",
                          "passive_layer_m",
                          "active_layer_m",
                          "beads_lost",
                          "max_overlap_ratio",
                          "wall_time_s",
                          "particle_steps_per_s",
                          "velocity_profile"})
    EXPECT_TRUE(s.contains(key)) << key;
  // N = 0.0059 * (pi 0.35^2 0.2 / 4) * 0.6 / (pi 0.00635^3 / 6) = 508.
  EXPECT_EQ(s["beads"].get<long>(), 508);
  EXPECT_DOUBLE_EQ(s["speed_rpm"].get<double>(), 20.0);
  const double cpb = s["contacts_per_bead"].get<double>();
  EXPECT_GT(cpb, 0.5);
  EXPECT_LT(cpb, 4.0);  // a monodisperse bed has coordination number < 8
  EXPECT_DOUBLE_EQ(s["coordination_number"].get<double>(), 2 * cpb);
  EXPECT_GT(s["fc_max_N"].get<double>(), 3.2e-3);  // at least one bead weight
  EXPECT_LT(s["fc_max_N"].get<double>(), 5.0);
  EXPECT_GT(s["fc_max_wall_N"].get<double>(), 0.0);
  EXPECT_EQ(s["beads_lost"].get<int>(), 0);
  EXPECT_LT(s["max_overlap_ratio"].get<double>(), 0.1);
  EXPECT_GT(s["particle_steps_per_s"].get<double>(), 0.0);
  ASSERT_TRUE(s["departure_angle_deg"].is_number()) << s.dump(2);
  const double alpha = s["departure_angle_deg"].get<double>();
  EXPECT_GT(alpha, 0.0);  // the bed is carried up in the direction of rotation
  EXPECT_LT(alpha, 180.0);
  EXPECT_NEAR(s["departure_angle_from_horizontal_deg"].get<double>(), alpha - 90.0, 1e-9);
  // timeseries: a header and rows every 0.01 s of spinning (plus the settling rows).
  std::ifstream series(out / "timeseries.csv");
  std::string line;
  int rows = -1;
  while (std::getline(series, line)) ++rows;
  EXPECT_GE(rows, 150);
}

TEST(DiscRun, KilledAndResumedRunGivesTheUninterruptedSummary) {
  const std::string longer =
      "--fd 0.59 --ai 50 --rs 20 --time 4 --window 1 --no-progress "
      "--set output.snapshot_interval_s=0 --set output.checkpoint_interval_s=0.2";
  const fs::path reference = freshDir("reference");
  ASSERT_EQ(discsim("run " + longer + " --out " + reference.string()).code, 0);

  const fs::path killed = freshDir("killed");
  // SIGKILL once the first checkpoint exists and a little later (mid-interval): no chance to
  // clean up, as when a node dies. Polling keeps this independent of the machine's speed.
  const std::string checkpoint =
      (fs::path(killed.string() + ".partial") / "checkpoint.bin").string();
  const Result k =
      discsim("run " + longer + " --out " + killed.string() + " & pid=$!; while [ ! -f " +
              checkpoint + " ] && kill -0 $pid 2>/dev/null; do sleep 0.05; done; " +
              "sleep 0.3; kill -9 $pid; wait $pid");
  (void)k;
  ASSERT_TRUE(fs::exists(killed.string() + ".partial")) << "the run finished before it was killed";
  ASSERT_FALSE(fs::exists(killed / "summary.json"));
  // Killed between the rotation and the new checkpoint's rename, only the previous one is there.
  ASSERT_TRUE(fs::exists(fs::path(killed.string() + ".partial") / "checkpoint.bin") ||
              fs::exists(fs::path(killed.string() + ".partial") / "checkpoint.prev.bin"));
  const Result resumed = discsim("run --resume " + killed.string() + " --no-progress");
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("resumed from"), std::string::npos) << resumed.output;

  nlohmann::json a = readJson(reference / "summary.json"), b = readJson(killed / "summary.json");
  for (auto* j : {&a, &b}) {  // wall-clock figures differ by nature
    j->erase("wall_time_s");
    j->erase("particle_steps_per_s");
  }
  EXPECT_EQ(a, b) << a.dump(2) << "\n---\n" << b.dump(2);
  EXPECT_EQ(readText(reference / "timeseries.csv"), readText(killed / "timeseries.csv"));
  EXPECT_EQ(readText(reference / "velocity_profile.csv"),
            readText(killed / "velocity_profile.csv"));
  // Resuming a finished run is refused.
  EXPECT_EQ(discsim("run --resume " + killed.string()).code, 2);
}

// The progress line's rate is the spinning's: its steps over its own wall time. A short spin
// after a long settling makes the difference plain: counting the setting-up and the settling in
// the wall time but not in the steps gave a rate several times too low, and an ETA as many times
// too long (0.3 s of settling against 0.05 s of spinning here: about a seventh).
TEST(DiscRun, ProgressRateIsTheSpinningsOwn) {
  const fs::path out = freshDir("progress");
  const Result r = discsim(
      "run --fd 0.59 --ai 50 --rs 20 --time 0.05 --window 0.05 --threads 1 "
      "--set run.settle_max_s=0.3 --set run.settle_min_s=0.3 --set output.images=false "
      "--set output.snapshot_interval_s=0 --out " +
      out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  // The last progress line (written once the spinning ends, whatever the wall time).
  const std::string key = " M particle-steps/s  KE";
  const std::size_t at = r.output.rfind(key);
  ASSERT_NE(at, std::string::npos) << r.output;
  const std::size_t from = r.output.rfind(' ', at - 1);
  const double progressRate = 1e6 * std::stod(r.output.substr(from + 1, at - from - 1));
  // The summary's rate counts every step (settling and spinning) over the whole run's wall time:
  // about the simulator's speed, a little lower for the setting-up.
  const double summaryRate = readJson(out / "summary.json")["particle_steps_per_s"];
  EXPECT_GT(progressRate, 0.5 * summaryRate) << r.output;
  EXPECT_LT(progressRate, 3.0 * summaryRate) << r.output;
}

// bench/compare-liggghts checks every value before it runs anything: a bad one exits with code 2
// naming the key or option and its range, and leaves nothing in --out (a folder of the caller's,
// which is kept with what it held).
TEST(CompareLiggghts, BadInputExitsWithCode2BeforeRunningAnything) {
  const fs::path out = freshDir("compare-bad");
  fs::create_directories(out);
  std::ofstream(out / "keep.txt") << "the caller's\n";
  const std::string script = std::string(DISCSIM_SOURCE_DIR) + "/bench/compare-liggghts --build " +
                             fs::path(DISCSIM_BINARY).parent_path().string() + " --out " +
                             out.string();
  struct Case {
    std::string args, says;
  };
  for (const Case& c :
       {Case{"--fd 2,200", "run.fill_degree_percent"}, Case{"--ai 99", "run.inclination_deg"},
        Case{"--window 5 --time 3", "run.window_s"}, Case{"--settle -1", "--settle"},
        Case{"--threads 0", "--threads / --np"}, Case{"--np two", "--threads / --np"}}) {
    const Result r = shell("bash " + script + " " + c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << c.args << "\n" << r.output;
    std::vector<std::string> left;
    for (const auto& e : fs::directory_iterator(out)) left.push_back(e.path().filename().string());
    EXPECT_EQ(left, std::vector<std::string>{"keep.txt"}) << c.args;
  }
}

TEST(DiscRun, BadInputExitsWithCode2AndLeavesNoOutput) {
  const fs::path out = freshDir("bad");
  const fs::path badCase = fs::temp_directory_path() / "discsim-run-test-bad.toml";
  std::ofstream(badCase) << "[run]\nspeed_rmp = 10\n";
  struct Case {
    std::string args, message;
  };
  for (const Case& c :
       {Case{"--fd 0", "(0, 50]"}, Case{"--fd 60", "(0, 50]"}, Case{"--ai 0", "(0, 90]"},
        Case{"--ai 100", "(0, 90]"}, Case{"--set pp.restitution=0", "(0, 1]"},
        Case{"--set pw.restitution=1.5", "(0, 1]"}, Case{"--set pp.static_friction=-1", "[0, inf)"},
        Case{"--dt 1e-3", "stability limit"},
        Case{badCase.string(), "did you mean 'run.speed_rpm'"},
        Case{"/nonexistent/case.toml", "/nonexistent/case.toml"},
        Case{"--rolling spring", "valid: edem, cdt, epsd2"}, Case{"--rs fast", "fast"}}) {
    const Result r = discsim("run " + c.args + " --out " + out.string());
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(out)) << c.args;
    EXPECT_FALSE(fs::exists(out.string() + ".partial")) << c.args;
  }
  // Forced, the too-large time step is accepted at the input stage.
  EXPECT_EQ(
      discsim("run --dt 1e-4 --force --time 0.001 --fd 0.1 --no-progress --out " + out.string())
          .code,
      0);
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  // An existing output directory is never overwritten.
  EXPECT_EQ(discsim("run --fd 0.1 --time 0.001 --out " + out.string()).code, 2);
}

}  // namespace
