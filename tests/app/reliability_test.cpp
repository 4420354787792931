// Reliability of `discsim run`: a resume refuses a corrupt or truncated checkpoint, falls back to
// the previous one and still gives the uninterrupted run's summary; with no good checkpoint it
// exits with code 2 and says why; a numerical failure (NaN, a time step far above its limit)
// stops the run with exit code 4, a diagnostic naming the bead and the time step, and no
// summary.json anywhere.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app_test_util.h"
#include "disc_run.h"
#include "physics/world.h"

namespace discsim {
namespace {

namespace fs = std::filesystem;
using testutil::slurp;
using testutil::TempDir;

/// FD 0.59 % (~500 beads), 0.3 s of settling at most, 0.3 s spinning, a checkpoint every 0.05 s.
CaseConfig shortCase() {
  CaseConfig c;
  c.set("run.fill_degree_percent", CaseValue(0.59));
  c.set("run.time_s", CaseValue(0.3));
  c.set("run.window_s", CaseValue(0.1));
  c.set("run.settle_max_s", CaseValue(0.3));
  c.set("output.checkpoint_interval_s", CaseValue(0.05));
  c.set("output.snapshot_interval_s", CaseValue(0.0));
  c.set("output.images", CaseValue(false));
  c.validate();
  return c;
}

struct Killed {};  ///< thrown by the hook: the run stops where it is, like a SIGKILL

RunRequest request(const fs::path& out) {
  RunRequest r;
  r.config = shortCase();
  r.out = out;
  r.progress = false;
  r.threads = 1;
  return r;
}

/// Runs the short case into `out` and stops it after `killStep` spinning steps (after 0.17 s: the
/// checkpoints of 0.10 s and 0.15 s are on disk).
void runAndKill(const fs::path& out, long killStep = 4250) {
  RunRequest r = request(out);
  r.afterSpinStep = [killStep](World&, long k) {
    if (k == killStep) throw Killed{};
  };
  std::ostringstream log;
  EXPECT_THROW(runCase(r, log), Killed);
  ASSERT_TRUE(fs::exists(partialDir(out) / "checkpoint.bin"));
  ASSERT_TRUE(fs::exists(partialDir(out) / "checkpoint.prev.bin"));
}

int resume(const fs::path& out, std::string& log) {
  RunRequest r;
  r.out = out;
  r.resume = true;
  r.progress = false;
  r.threads = 1;
  std::ostringstream text;
  const int code = runCase(r, text);
  log = text.str();
  return code;
}

nlohmann::json summaryOf(const fs::path& out) {
  std::ifstream in(out / "summary.json");
  nlohmann::json j = nlohmann::json::parse(in);
  j.erase("wall_time_s");
  j.erase("particle_steps_per_s");
  return j;
}

void flipByte(const fs::path& file, std::uintmax_t at) {
  std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
  f.seekg(static_cast<std::streamoff>(at));
  char c = 0;
  f.read(&c, 1);
  c = static_cast<char>(c ^ 0x01);
  f.seekp(static_cast<std::streamoff>(at));
  f.write(&c, 1);
}

struct Result {
  int code;
  std::string output;
};

Result discsim(const std::string& args, const fs::path& dir) {
  const fs::path log = dir / "discsim.out";
  const std::string cmd = std::string(DISCSIM_BINARY) + " " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), slurp(log)};
}

TEST(Reliability, CorruptCheckpointFallsBackToThePreviousAndGivesTheSameSummary) {
  TempDir dir("rel-flip");
  const fs::path reference = dir.path() / "reference", killed = dir.path() / "killed";
  std::ostringstream ignored;
  ASSERT_EQ(runCase(request(reference), ignored), 0);
  runAndKill(killed);
  const fs::path cp = partialDir(killed) / "checkpoint.bin";
  flipByte(cp, fs::file_size(cp) / 2);
  std::string log;
  ASSERT_EQ(resume(killed, log), 0) << log;
  EXPECT_NE(log.find("checkpoint refused: " + cp.string() + ": checksum mismatch"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("fell back to the previous checkpoint"), std::string::npos) << log;
  EXPECT_NE(log.find("checkpoint.prev.bin at t = "), std::string::npos) << log;
  EXPECT_EQ(summaryOf(reference), summaryOf(killed));
  EXPECT_EQ(slurp(reference / "timeseries.csv"), slurp(killed / "timeseries.csv"));
  EXPECT_FALSE(fs::exists(killed / "checkpoint.bad.bin"));
}

TEST(Reliability, TruncatedCheckpointFallsBackToThePrevious) {
  TempDir dir("rel-trunc");
  const fs::path killed = dir.path() / "killed";
  runAndKill(killed);
  const fs::path cp = partialDir(killed) / "checkpoint.bin";
  fs::resize_file(cp, fs::file_size(cp) - 100);
  std::string log;
  ASSERT_EQ(resume(killed, log), 0) << log;
  EXPECT_NE(log.find(cp.string() + ": truncated"), std::string::npos) << log;
  EXPECT_NE(log.find("fell back to the previous checkpoint"), std::string::npos) << log;
  EXPECT_TRUE(fs::exists(killed / "summary.json"));
}

TEST(Reliability, NoGoodCheckpointExitsWith2AndSaysWhy) {
  TempDir dir("rel-both");
  const fs::path killed = dir.path() / "killed";
  runAndKill(killed);
  const fs::path cp = partialDir(killed) / "checkpoint.bin";
  const fs::path prev = partialDir(killed) / "checkpoint.prev.bin";
  flipByte(cp, 40);
  fs::resize_file(prev, 10);
  const Result r = discsim("run --resume " + killed.string() + " --no-progress", dir.path());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("no good checkpoint"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(cp.string() + ": checksum mismatch"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(prev.string() + ": truncated"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(killed));
  EXPECT_TRUE(fs::exists(cp));  // nothing deleted: the user decides
}

TEST(Reliability, CheckpointShorterThanItsOutputsIsRefused) {
  TempDir dir("rel-short");
  const fs::path killed = dir.path() / "killed";
  runAndKill(killed);
  // timeseries.csv cut below what both checkpoints continue: neither can be used.
  fs::resize_file(partialDir(killed) / "timeseries.csv", 100);
  std::string log;
  try {
    resume(killed, log);
    FAIL() << "resumed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("continues timeseries.csv at"), std::string::npos)
        << e.what();
  }
}

TEST(Reliability, InjectedNaNStopsTheRunWithExitCode4) {
  TempDir dir("rel-nan");
  const fs::path out = dir.path() / "nan";
  RunRequest r = request(out);
  int id = -1;  // of the bead poisoned; the run re-sorts its beads, messages name ids
  r.afterSpinStep = [&id](World& w, long k) {
    if (k != 100) return;
    id = w.particles().id[7];
    w.particles().velocity[7].y() = std::numeric_limits<double>::quiet_NaN();
  };
  std::ostringstream text;
  EXPECT_EQ(runCase(r, text), kExitNumericalFailure);
  const std::string log = slurp(partialDir(out) / "log.txt");
  EXPECT_NE(log.find("numerical failure"), std::string::npos) << log;
  EXPECT_NE(log.find("NaN"), std::string::npos) << log;
  ASSERT_GE(id, 0);
  EXPECT_NE(log.find("bead " + std::to_string(id) + " "), std::string::npos) << log;
  EXPECT_NE(log.find("time step"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(partialDir(out) / "summary.json"));
}

TEST(Reliability, TimeStepFarAboveTheLimitBlowsUpWithADiagnostic) {
  TempDir dir("rel-dt");
  const fs::path out = dir.path() / "dt";
  const Result r = discsim(
      "run --fd 0.59 --dt 1e-3 --force --time 0.3 --window 0.1 --no-images "
      "--no-progress --out " +
          out.string(),
      dir.path());
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_NE(r.output.find("discsim: error: numerical failure"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bead "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("above its stability limit"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(fs::exists(partialDir(out) / "log.txt"));
  EXPECT_FALSE(fs::exists(partialDir(out) / "summary.json"));
}

TEST(Reliability, HelpDocumentsTheExitCodes) {
  TempDir dir("rel-help");
  const Result r = discsim("run --help", dir.path());
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.output.find("Exit codes"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("4  numerical failure"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace discsim
