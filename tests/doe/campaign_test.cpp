// `discsim doe` end to end through the real binary: a tiny campaign run in parallel and run again
// (nothing repeated), a campaign killed midway (SIGKILL) that resumes without repeating its
// finished run and continues its interrupted one from the checkpoint, the Slurm scripts, fit and
// report on a campaign with known responses, and bad input exiting with code 2.
#include "doe/campaign.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "../app/app_test_util.h"
#include "doe/slurm.h"

namespace {

namespace fs = std::filesystem;
using discsim::testutil::slurp;
using discsim::testutil::TempDir;

struct Result {
  int code;
  std::string output;
};

Result discsim(const std::string& args, const fs::path& dir) {
  static int calls = 0;
  const fs::path log = dir / ("call-" + std::to_string(++calls) + ".out");
  const std::string cmd = std::string(DISCSIM_BINARY) + " " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), slurp(log)};
}

// Tiny runs: 86 to 172 beads, short settling, no snapshots, frequent checkpoints.
const std::string kTiny =
    "--set run.settle_max_s=0.1 --set output.snapshot_interval_s=0 "
    "--set output.checkpoint_interval_s=0.05";

nlohmann::json readJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

TEST(DoeCampaign, RunsInParallelAndSkipsFinishedRunsWhenRunAgain) {
  TempDir tmp("doe-run");
  const fs::path c = tmp.path() / "c";
  ASSERT_EQ(discsim("doe plan --design factorial --factor FD=run.fill_degree_percent:0.1,0.15,0.2 "
                    "--time 0.2 --window 0.1 --out " +
                        c.string() + " " + kTiny,
                    tmp.path())
                .code,
            0);
  const Result first = discsim("doe run " + c.string() + " -j 2", tmp.path());
  ASSERT_EQ(first.code, 0) << first.output;
  EXPECT_NE(first.output.find("3/3 done"), std::string::npos) << first.output;
  const auto when = fs::last_write_time(c / "runs" / "run-01" / "summary.json");
  for (const char* r : {"run-01", "run-02", "run-03"}) {
    EXPECT_TRUE(fs::exists(c / "runs" / r / "summary.json")) << r;
    EXPECT_NE(slurp(c / "runs" / (std::string(r) + ".log")).find("results in"), std::string::npos);
  }
  // The bead count follows each run's FD: N = FD (pi D^2 L / 4) phi / (pi d^3 / 6).
  EXPECT_EQ(readJson(c / "runs" / "run-01" / "summary.json")["beads"].get<long>(), 86);
  EXPECT_EQ(readJson(c / "runs" / "run-03" / "summary.json")["beads"].get<long>(), 172);
  const std::string results = slurp(c / "results.csv");
  EXPECT_EQ(std::count(results.begin(), results.end(), '\n'), 4);
  EXPECT_NE(results.find("contacts_per_bead"), std::string::npos);
  EXPECT_NE(results.find("run-02,,centre,0,0.15,done,"), std::string::npos) << results;

  const Result again = discsim("doe run " + c.string() + " -j 2", tmp.path());
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_NE(again.output.find("3 already done, 0 to run"), std::string::npos) << again.output;
  EXPECT_EQ(again.output.find("starts"), std::string::npos) << again.output;
  EXPECT_EQ(fs::last_write_time(c / "runs" / "run-01" / "summary.json"), when);
  const Result status = discsim("doe status " + c.string(), tmp.path());
  EXPECT_NE(status.output.find("total: 3 done"), std::string::npos) << status.output;
}

TEST(DoeCampaign, KilledCampaignResumesWithoutRepeatingFinishedRuns) {
  TempDir tmp("doe-kill");
  const fs::path c = tmp.path() / "c";
  // Run 2 spins ten times longer than runs 1 and 3: the campaign is killed during it.
  ASSERT_EQ(discsim("doe plan --design factorial --factor T=run.time_s:0.1,1.0,0.15 "
                    "--window 0.05 --fd 0.1 --out " +
                        c.string() + " " + kTiny,
                    tmp.path())
                .code,
            2);  // --fd is not a doe plan option: the fill degree goes through --set
  ASSERT_EQ(discsim("doe plan --design factorial --factor T=run.time_s:0.1,1.0,0.15 "
                    "--window 0.05 --set run.fill_degree_percent=0.1 --out " +
                        c.string() + " " + kTiny,
                    tmp.path())
                .code,
            0);
  const fs::path checkpoint = c / "runs" / "run-02.partial" / "checkpoint.bin";
  const Result killed =
      discsim("doe run " + c.string() + " -j 1 & pid=$!; while [ ! -f " + checkpoint.string() +
                  " ] && kill -0 $pid 2>/dev/null; do sleep 0.02; done; kill -9 $pid; wait $pid",
              tmp.path());
  ASSERT_TRUE(fs::exists(c / "runs" / "run-01" / "summary.json")) << killed.output;
  ASSERT_TRUE(fs::exists(checkpoint)) << "run-02 finished before the kill: " << killed.output;
  ASSERT_FALSE(fs::exists(c / "runs" / "run-03")) << killed.output;
  // The run died with the campaign (no orphan finishing it behind our back).
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ASSERT_FALSE(fs::exists(c / "runs" / "run-02" / "summary.json"));
  const auto when = fs::last_write_time(c / "runs" / "run-01" / "summary.json");
  const std::string status = discsim("doe status " + c.string(), tmp.path()).output;
  EXPECT_NE(status.find("run-02  checkpointed"), std::string::npos) << status;

  const Result resumed = discsim("doe run " + c.string() + " -j 2", tmp.path());
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("1 already done, 2 to run"), std::string::npos) << resumed.output;
  EXPECT_NE(resumed.output.find("run-02 resumes"), std::string::npos) << resumed.output;
  EXPECT_NE(resumed.output.find("run-03 starts"), std::string::npos) << resumed.output;
  EXPECT_EQ(resumed.output.find("run-01 st"), std::string::npos) << resumed.output;
  EXPECT_EQ(fs::last_write_time(c / "runs" / "run-01" / "summary.json"), when);
  EXPECT_NE(slurp(c / "runs" / "run-02" / "log.txt").find("resumed from"), std::string::npos);
  EXPECT_DOUBLE_EQ(readJson(c / "runs" / "run-02" / "summary.json")["sim_time_s"].get<double>(),
                   1.0);
}

TEST(DoeCampaign, SlurmScriptsRunEachTaskResumeSafely) {
  TempDir tmp("doe-slurm");
  const fs::path c = tmp.path() / "c";
  ASSERT_EQ(
      discsim("doe plan --design operating-ccd --time 0.2 --out " + c.string(), tmp.path()).code,
      0);
  const Result r =
      discsim("doe slurm " + c.string() + " --max-parallel 4 --partition debug", tmp.path());
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string array = slurp(c / "slurm" / "run-array.sbatch");
  EXPECT_NE(array.find("#SBATCH --array=1-15%4\n"), std::string::npos) << array;
  EXPECT_NE(array.find("#SBATCH --partition=debug\n"), std::string::npos);
  EXPECT_NE(array.find("#SBATCH --requeue\n"), std::string::npos);
  EXPECT_NE(array.find("#SBATCH --time="), std::string::npos);
  EXPECT_NE(array.find("doe run \"$CAMPAIGN\" --only \"$SLURM_ARRAY_TASK_ID\" -j 1"),
            std::string::npos)
      << array;
  EXPECT_NE(array.find(fs::absolute(c).string()), std::string::npos);
  EXPECT_NE(slurp(c / "slurm" / "collect.sbatch").find("doe collect"), std::string::npos);
  EXPECT_NE(slurp(c / "slurm" / "submit.sh").find("--dependency=afterany:"), std::string::npos);
  for (const char* s : {"run-array.sbatch", "collect.sbatch", "submit.sh"})
    EXPECT_EQ(std::system(("bash -n " + (c / "slurm" / s).string()).c_str()), 0) << s;
  EXPECT_TRUE(fs::is_directory(c / "slurm" / "logs"));
  // The time limit follows the estimate: 9.41 % FD (8000 beads) x (2 s settling + 0.2 s) /
  // 4e-5 s at 2e5 particle-steps/s = 2200 s, doubled plus 10 minutes = 01:24:00 (rounded up).
  const discsim::doe::Campaign campaign = discsim::doe::loadCampaign(c);
  EXPECT_GT(discsim::doe::estimateRunSeconds(campaign, 2e5), 2000.0);
  EXPECT_LT(discsim::doe::estimateRunSeconds(campaign, 2e5), 2400.0);
  EXPECT_EQ(discsim("doe slurm " + c.string() + " --time-per-run 1h", tmp.path()).code, 2);
}

// A 2-factor CCD whose "runs" carry a known response y = 3 + 2 A - B^2 (+ tiny deterministic
// wobble): fit must recover it and report it; bad requests exit 2.
TEST(DoeCampaign, FitAndReportOfKnownResponses) {
  TempDir tmp("doe-fit");
  const fs::path c = tmp.path() / "c";
  ASSERT_EQ(discsim("doe plan --design ccd --factor A=run.speed_rpm:10,30 --factor "
                    "B=run.inclination_deg:40,60 --centre 3 --out " +
                        c.string(),
                    tmp.path())
                .code,
            0);
  const discsim::doe::Campaign campaign = discsim::doe::loadCampaign(c);
  ASSERT_EQ(campaign.design.runs.size(), 11u);
  EXPECT_EQ(discsim("doe fit " + c.string(), tmp.path()).code, 2);  // nothing finished yet
  int i = 0;
  for (const auto& r : campaign.design.runs) {
    fs::create_directories(campaign.runDir(r));
    const double a = r.coded[0], b = r.coded[1];
    nlohmann::json s = {{"contacts_per_bead", 3 + 2 * a - b * b + 0.01 * std::sin(7.0 * ++i)},
                        {"centrifuging", false},
                        {"wall_time_s", 1.0}};
    std::ofstream(campaign.runDir(r) / "summary.json") << s.dump();
  }
  const Result bad = discsim("doe fit " + c.string() + " --response nope", tmp.path());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.output.find("valid: centrifuging, contacts_per_bead, wall_time_s"),
            std::string::npos)
      << bad.output;
  // A first-order model: the B^2 curvature is not in it and B's linear effect is zero.
  ASSERT_EQ(discsim("doe fit " + c.string() + " --model linear", tmp.path()).code, 0);
  const nlohmann::json linear = readJson(c / "fit" / "contacts_per_bead" / "fit.json");
  ASSERT_EQ(linear["model"]["coefficients"].size(), 2u) << linear["equation"];
  EXPECT_EQ(linear["model"]["coefficients"][1]["term"], "A");
  EXPECT_EQ(linear["model"]["eliminated"][0]["term"], "B");
  const Result fit = discsim("doe fit " + c.string() + " --response contacts_per_bead", tmp.path());
  ASSERT_EQ(fit.code, 0) << fit.output;
  const nlohmann::json j = readJson(c / "fit" / "contacts_per_bead" / "fit.json");
  std::map<std::string, double> coef;
  for (const auto& k : j["model"]["coefficients"])
    coef[k["term"].get<std::string>()] = k["estimate"].get<double>();
  ASSERT_EQ(coef.size(), 3u) << j["equation"];
  EXPECT_NEAR(coef["1"], 3.0, 0.02);
  EXPECT_NEAR(coef["A"], 2.0, 0.02);
  EXPECT_NEAR(coef["B^2"], -1.0, 0.02);
  EXPECT_GT(j["model"]["r2"].get<double>(), 0.999);
  EXPECT_NE(fit.output.find("contacts_per_bead = 3"), std::string::npos) << fit.output;
  for (const char* f : {"coefficients.csv", "anova.csv", "equation.txt", "pareto.csv"})
    EXPECT_TRUE(fs::exists(c / "fit" / "contacts_per_bead" / f)) << f;
  EXPECT_TRUE(fs::exists(c / "fit" / "contacts_per_bead" / "contour-A-B.csv"));
  // The plots: a Pareto chart and the A-B response surface, as PNG files.
  ASSERT_EQ(j["images"], (nlohmann::json{"pareto.png", "contour-A-B.png"}));
  for (const char* png : {"pareto.png", "contour-A-B.png"})
    EXPECT_EQ(slurp(c / "fit" / "contacts_per_bead" / png).substr(0, 8), "\x89PNG\r\n\x1a\n")
        << png;

  const Result report = discsim("doe report " + c.string(), tmp.path());
  ASSERT_EQ(report.code, 0) << report.output;
  const std::string html = slurp(c / "report.html");
  EXPECT_NE(html.find(j["equation"].get<std::string>()), std::string::npos);
  EXPECT_NE(html.find("<table>"), std::string::npos);
  EXPECT_EQ(html.find("http://"), std::string::npos);  // nothing fetched from the network
  EXPECT_EQ(html.find("https://"), std::string::npos);
  for (const auto& name : j["images"])
    EXPECT_NE(html.find("alt=\"" + name.get<std::string>() + "\" src=\"data:image/png;base64,"),
              std::string::npos);
}

TEST(DoeCampaign, BadInputExitsWithCode2) {
  TempDir tmp("doe-bad");
  struct Case {
    std::string args, message;
  };
  for (const Case& k : {
           Case{"doe plan --design ccd --out " + (tmp.path() / "x").string(), "--factor"},
           Case{"doe plan --design ccd --factor FD=run.fill_degree_percnt:1,2 --out " +
                    (tmp.path() / "x").string(),
                "run.fill_degree_percent"},
           Case{"doe plan --design ccd --factor FD=run.fill_degree_percent:2 --out " +
                    (tmp.path() / "x").string(),
                "two distinct"},
           Case{"doe plan --design nope --out x", "nope"},
           Case{"doe run " + (tmp.path() / "missing").string(), "campaign.json"},
           Case{"doe fit " + (tmp.path() / "missing").string(), "not found"},
       }) {
    const Result r = discsim(k.args, tmp.path());
    EXPECT_EQ(r.code, 2) << k.args << "\n" << r.output;
    EXPECT_NE(r.output.find(k.message), std::string::npos) << k.args << "\n" << r.output;
  }
  EXPECT_FALSE(fs::exists(tmp.path() / "x"));
  ASSERT_EQ(
      discsim("doe plan --design profiles --out " + (tmp.path() / "p").string(), tmp.path()).code,
      0);
  const Result only = discsim("doe run " + (tmp.path() / "p").string() + " --only 13", tmp.path());
  EXPECT_EQ(only.code, 2);
  EXPECT_NE(only.output.find("valid: 1-12"), std::string::npos) << only.output;
}

}  // namespace
