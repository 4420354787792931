// SPDX-License-Identifier: MIT
// Cost against bead count (not a test): the study's case (FD 5 %, AI 50 deg, RS 10 rpm, measured
// parameters, dt 4e-5 s) in pans scaled so that FD stays 5 %: D = 0.35 m (N / 4306)^(1/3), with
// the study's depth-to-diameter ratio (1 m diameter at 100 000 beads). Each size runs in its own
// child process so that its peak memory (getrusage maxrss) is its own. Memory per bead: the
// resident size after the timed steps, and the peak (filling builds every lattice site of the
// pan for a moment, and loading a saved state holds the old and the new state together), each
// less the process's size before building the world, over N; the peak during the timed steps
// alone (stepPeakB/bead: the list builds' arrays on top of the running state, what a long run
// needs once it is going; the kernel's high-water mark reset before them); and the heap the
// world holds after the timed steps (malloc's bytes in use, heapB/bead), which the resident size
// overstates when freed memory of the filling stays mapped.
//
// pp/bead and pw/bead: bead-bead contacts per bead (each once, as contacts_per_bead in a run's
// results) and bead-wall contacts per bead, averaged over the timed steps; a deeper bed in a
// larger pan has more of them. ns/contact: the wall time per step over the step's contacts (both
// kinds), the cost of a unit of work: the bead count's own effect on the cost, apart from the
// physics putting more contacts on each bead.
//
// steps/bld and ms/bld: timed steps per neighbour-list build, and the wall time of a build (the
// broadphase update, the list rebuild, the force blocks, and the Verlet criterion's checks of
// the steps since the last build), over the timed steps. prox/bld: bead
// proxies put into and taken out of the sweep-and-prune tiles per build (ghosts coming and going
// across the tiles' bands; 0 with one tile).
// frame, sw, pan/lab: the frame Bullet found pairs in at the end (WorldSettings::broadphaseFrame;
// auto picks the one the beads move less in), its changes during the timed steps, and the beads'
// motion between the last two builds in the pan's frame over that in the lab's.
// step1_s: the first step, which makes the broadphase and inserts every bead (start-up cost).
// The pan speed: 10 rpm at every size (--similarity rpm), or scaled from 10 rpm at the study's
// pan so that the Froude number omega^2 R / g stays that of the study (--similarity froude, the
// pan granulator's scale-up rule: the same flow regime in a larger pan, 5.9 rpm at 1 m).
// At a fixed rpm the rim of a 1 m pan runs 2.9 times faster, the beads move further per step
// and the Verlet list is rebuilt more often: a cost of the faster flow, not of the bead count.
//
//   bench_scaling [--beads 1000,5000,20000,100000] [--threads 1,2] [--settle 0.2] [--warmup 0.1]
//                 [--measure 0.04] [--similarity froude|rpm] [--broadphase sap|dbvt]
//                 [--tiles 0] [--frame auto|lab|pan] [--skin 2e-3] [--verlet
//                 pairs|relative|half-skin]
//                 [--rounds 1] [--cpu C] [--state-dir DIR] [--core-probe] [--reference 5000]
//
// --rounds K runs the sizes K times in turn and ends with each size's median rate and its median
// share of the reference size's rate (--reference: 5 000 beads, the size the target is
// set against, when listed): the host's speed drifts by 10-40 % over minutes, and a ratio is only
// fair between runs made close together. --cpu C keeps every one-thread run on one core. With
// several thread counts, each round runs every size at each count, and each share is of the
// reference size's rate at the same count. A bed that outgrows the caches gains more from a
// second core (two L2 caches hold twice the beads) than a small one, whose step is short enough
// for the threads' meeting points to count: the shares differ between thread counts, so both are
// shown.
#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench_util.h"
#include "case_file.h"
#include "command_line.h"

namespace {

long maxRssKiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

long currentRssKiB() {
  long pages = 0, resident = 0;
  if (FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
    std::fclose(f);
  }
  return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

/// The resident high-water mark (VmHWM), KiB; -1 when /proc does not give it.
long highWaterKiB() {
  long kib = -1;
  if (FILE* f = std::fopen("/proc/self/status", "r")) {
    char line[256];
    while (std::fgets(line, sizeof line, f))
      if (std::sscanf(line, "VmHWM: %ld", &kib) == 1) break;
    std::fclose(f);
  }
  return kib;
}

/// Sets the high-water mark back to the present resident size (Linux 4.0 and later); false
/// when the kernel refuses.
bool resetHighWater() {
  FILE* f = std::fopen("/proc/self/clear_refs", "w");
  if (!f) return false;
  const bool ok = std::fputs("5", f) >= 0;
  return std::fclose(f) == 0 && ok;
}

double heapInUseBytes() {
  const struct mallinfo2 m = mallinfo2();
  return static_cast<double>(m.uordblks + m.hblkhd);
}

/// Simulated time run untimed between the warm-up and the timed steps (unit: s).
constexpr double kUntimedAfterWarmup = 0.01;

struct Result {
  double beads, diameter, rpm, firstStep, rate, usPerStep, pairsPerBead, ppPerBead, pwPerBead,
      nsPerContact, stepsPerBuild, msPerBuild, proxiesPerBuild, peakPerBead, stepPeakPerBead,
      residentPerBead, heapPerBead, forceShare, buildShare;
  // The broadphase frame at the end (BroadphaseFrameChoice): pan (1) or lab (0), the changes of
  // frame in the timed steps, and the pan frame's motion / the lab's at the last build.
  double panFrame, frameSwitches, motionRatio;
  // Candidates the pair loop's first pass read per bead and step (all of the list's at the near
  // list's builds, its near ones between: WorldSettings::nearSkinInSkins).
  double scannedPerBead;
};

Result measure(long target, int threads, double settle, double warmup, double seconds,
               discsim::BroadphaseKind broadphase, bool froude, discsim::BroadphaseFrame frame,
               int tiles, int group, std::size_t keepArraysBelow, double skin,
               discsim::VerletCriterion verlet, int reorderEvery, double nearSkin,
               const std::string& stateDir) {
  const double scale = std::cbrt(static_cast<double>(target) / 4306.0);
  const double rpm = froude ? 10.0 / std::sqrt(scale) : 10.0;
  discsim::CaseConfig config;
  config.set("run.fill_degree_percent", discsim::CaseValue(5.0));
  config.set("run.inclination_deg", discsim::CaseValue(50.0));
  config.set("run.speed_rpm", discsim::CaseValue(rpm));
  config.set("pan.diameter_m", discsim::CaseValue(0.35 * scale));
  config.set("pan.depth_m", discsim::CaseValue(0.20 * scale));
  config.set("run.settle_max_s", discsim::CaseValue(settle));
  discsim::DiscCase c = config.toDiscCase();
  c.world.threads = threads;
  c.world.broadphase = broadphase;
  c.world.broadphaseFrame = frame;
  c.world.broadphaseTiles = tiles;
  c.world.broadphaseGroup = group;
  c.world.keepBuildArraysBelow = keepArraysBelow;
  c.world.skin = skin;
  c.world.verletCriterion = verlet;
  c.world.nearSkinInSkins = nearSkin;
  if (reorderEvery >= 0) c.world.reorderInterval = reorderEvery;
  const long before = currentRssKiB();
  const double heapBefore = heapInUseBytes();
  auto world = discsim::makeDiscWorld(c);
  // The state after the warm-up, kept in --state-dir under a name that holds what it depends on
  // (the frame, tiles, threads and kept arrays do not change the trajectory; the skin and the
  // Verlet criterion change only its last bits, so runs with others start from the same state).
  char name[160];
  std::snprintf(name, sizeof name, "/scaling-%ld-%s-settle%g-warmup%g-reorder%d.state", target,
                froude ? "froude" : "rpm", settle, warmup, c.world.reorderInterval);
  const std::string statePath = stateDir.empty() ? std::string() : stateDir + name;
  std::ifstream cached;
  if (!statePath.empty()) cached.open(statePath, std::ios::binary);
  // Untimed steps after the warm-up, loaded or not: the list is built again at the first (the
  // state may come from a run with another skin), a loaded world makes its broadphase there and
  // picks its frame over the next few builds.
  long untimed = std::lround(kUntimedAfterWarmup / c.world.timeStep);
  // The first step makes the broadphase and inserts every bead: a start-up cost of each run
  // (and of each restart from a checkpoint).
  auto timedFirstStep = [&] {
    const auto s0 = std::chrono::steady_clock::now();
    world->step();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
  };
  double firstStep = 0.0;
  if (cached.is_open()) {
    // Loaded into the world just filled, before any step, as `discsim run --resume` does: the
    // peak then holds the filled beads and the loaded state, not a stepped world's lists too.
    try {
      world->loadState(cached);
    } catch (const std::exception& e) {
      throw std::runtime_error(statePath + ": " + e.what() + " (remove it to make it again)");
    }
    world->invalidateNeighbors();
    firstStep = timedFirstStep();
    --untimed;
  } else {
    firstStep = timedFirstStep();
    discsim::settleBed(*world, c);
    world->disc()->setAngularSpeed(c.spinSpeed);
    world->advance(warmup);
    if (!statePath.empty()) {
      const std::string part = statePath + ".part";  // renamed when complete
      {
        std::ofstream out(part, std::ios::binary | std::ios::trunc);
        world->saveState(out);
        if (!out) throw std::runtime_error("cannot write " + part);
      }
      std::filesystem::rename(part, statePath);
    }
    world->invalidateNeighbors();
  }
  world->advanceSteps(untimed);
  const discsim::StepDiagnostics d0 = world->diagnostics();
  const discsim::BroadphaseStats b0 = world->broadphaseStats();
  const long switches0 = world->broadphaseFrame().switches;
  const long scanned0 = world->boundTests().nearScanned;
  const long steps = std::max(1L, std::lround(seconds / c.world.timeStep));
  const long wholePeak = maxRssKiB();  // kept: the reset below also lowers getrusage's figure
  const bool highWaterReset = resetHighWater();
  const auto t0 = std::chrono::steady_clock::now();
  double pp = 0.0, pw = 0.0;  // contacts summed over the timed steps
  world->advanceSteps(steps, [&] {
    const discsim::StepDiagnostics& now = world->diagnostics();
    pp += now.contactsPP;
    pw += now.contactsPW;
    return true;
  });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const discsim::StepDiagnostics& d = world->diagnostics();
  const discsim::BroadphaseStats& b = world->broadphaseStats();
  const double n = static_cast<double>(world->particles().size());
  const long builds = d.listBuilds - d0.listBuilds;
  const long stepsPeak = highWaterReset ? highWaterKiB() : -1;  // the timed steps' own
  return {n,
          2.0 * c.disc.radius,
          rpm,
          firstStep,
          n * static_cast<double>(steps) / wall,
          1e6 * wall / static_cast<double>(steps),
          d.candidatePairsPerBead,
          pp / (n * static_cast<double>(steps)),
          pw / (n * static_cast<double>(steps)),
          pp + pw > 0.0 ? 1e9 * wall / (pp + pw) : 0.0,
          builds > 0 ? static_cast<double>(steps) / static_cast<double>(builds) : 0.0,
          builds > 0
              ? 1e3 * (d.broadphaseSeconds - d0.broadphaseSeconds) / static_cast<double>(builds)
              : 0.0,
          builds > 0 ? static_cast<double>(b.proxiesAdded - b0.proxiesAdded + b.proxiesRemoved -
                                           b0.proxiesRemoved) /
                           static_cast<double>(builds)
                     : 0.0,
          1024.0 * static_cast<double>(std::max({wholePeak, maxRssKiB(), stepsPeak}) - before) / n,
          stepsPeak >= 0 ? 1024.0 * static_cast<double>(stepsPeak - before) / n : std::nan(""),
          1024.0 * static_cast<double>(currentRssKiB() - before) / n,
          (heapInUseBytes() - heapBefore) / n,
          100.0 * (d.forceSeconds - d0.forceSeconds) / wall,
          100.0 * (d.broadphaseSeconds - d0.broadphaseSeconds) / wall,
          world->broadphaseFrame().pan ? 1.0 : 0.0,
          static_cast<double>(world->broadphaseFrame().switches - switches0),
          world->broadphaseFrame().labMotion > 0.0
              ? world->broadphaseFrame().panMotion / world->broadphaseFrame().labMotion
              : 0.0,
          static_cast<double>(world->boundTests().nearScanned - scanned0) /
              (n * static_cast<double>(steps))};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_scaling - particle-steps/s and memory from 1 000 to 100 000 beads"};
  std::vector<long> sizes{1000, 5000, 20000, 100000};
  std::vector<int> threadCounts{1};
  int tiles = 0;
  int group = discsim::WorldSettings{}.broadphaseGroup;
  std::string broadphase = "sap";
  std::string similarity = "froude";
  std::string frame = "auto";
  std::string verlet = "pairs";
  double settle = 0.2, warmup = 0.1, seconds = 0.04;
  double skin = discsim::WorldSettings{}.skin;
  int rounds = 1;
  int cpu = -1;
  app.add_option("--beads", sizes, "bead counts (list)")->delimiter(',')->capture_default_str();
  app.add_option("--broadphase", broadphase, "Bullet broadphase: sap (sweep and prune), dbvt")
      ->check(CLI::IsMember({"sap", "dbvt"}))
      ->capture_default_str();
  app.add_option("--similarity", similarity,
                 "pan speed at each size: froude (omega^2 R / g of the study's 10 rpm), rpm "
                 "(10 rpm at every size)")
      ->check(CLI::IsMember({"froude", "rpm"}))
      ->capture_default_str();
  app.add_option("--frame", frame,
                 "frame Bullet finds pairs in: auto (the one the beads move less in, changed when "
                 "the other has been better for 3 builds), lab, pan")
      ->check(CLI::IsMember({"auto", "lab", "pan"}))
      ->capture_default_str();
  app.add_option(
         "--verlet", verlet,
         "when the Verlet list is built again: pairs (once a pair the list left out touches: "
         "the relative bound, then the pairs where it nears the skin), relative (once beads "
         "that could meet may have closed in by the skin), half-skin (once any bead has "
         "moved half the skin)")
      ->check(CLI::IsMember({"relative", "pairs", "half-skin"}))
      ->capture_default_str();
  app.add_option("--threads", threadCounts,
                 "worker threads (list: each round runs every size at each count)")
      ->delimiter(',')
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  app.add_option("--tiles", tiles,
                 "sweep-and-prune tiles (0 = the default: the larger of the thread count and one "
                 "per 6 000 proxies)")
      ->check(CLI::Range(0, discsim::BulletBroadphase::kMaxTiles))
      ->capture_default_str();
  app.add_option("--group", group,
                 "beads per sweep-and-prune proxy (a proxy per run of this many consecutive "
                 "beads; the pairs found are the same)")
      ->check(CLI::Range(1, discsim::BulletBroadphase::kMaxGroupSize))
      ->capture_default_str();
  long keepArraysBelow = static_cast<long>(discsim::WorldSettings{}.keepBuildArraysBelow);
  app.add_option("--keep-arrays-below", keepArraysBelow,
                 "list builds reuse the last build's arrays below this many beads (0 = never: "
                 "freed after each build, less memory)")
      ->check(CLI::Range(0L, 1000000000L))
      ->capture_default_str();
  app.add_option("--rounds", rounds,
                 "run the sizes this many times, in turn, and print each size's median rate and "
                 "its median share of the --reference size's rate (the host's speed drifts: ratios "
                 "within a round are side by side)")
      ->check(CLI::Range(1, 50))
      ->capture_default_str();
  app.add_option("--cpu", cpu,
                 "pin every one-thread run to this CPU (default: not pinned; runs with more "
                 "threads may use every CPU)")
      ->check(CLI::Range(0, CPU_SETSIZE - 1));
  long referenceBeads = 0;
  app.add_option("--reference", referenceBeads,
                 "the size the medians' shares are of, one of --beads (default: 5000 when listed, "
                 "the size the issue's scaling target is set against; else the first)");
  bool probeCores = false;
  app.add_flag("--core-probe", probeCores,
               "before and after the rounds, time a memory-bound loop on each CPU and a cache "
               "line's round trip between CPUs (what a two-thread step pays at each meeting "
               "point depends on how far apart the host put the vCPUs)");
  app.add_option("--skin", skin, "Verlet skin, m")
      ->check(CLI::Range(1e-5, 1e-2))
      ->capture_default_str();
  double nearSkin = discsim::WorldSettings{}.nearSkinInSkins;
  app.add_option("--near-skin", nearSkin,
                 "the pair loop's near list: between its builds, read only the candidates closer "
                 "than r_i + r_j + this many skins at its build, in [0, 1) (0 = every candidate "
                 "at every step; the results are the same); the scan/bead column counts those "
                 "read")
      ->check(CLI::Range(0.0, 0.999))
      ->capture_default_str();
  int reorderEvery = -1;
  app.add_option("--reorder-every", reorderEvery,
                 "re-sort the bead arrays in space every this many list builds (0 = never; "
                 "default: the disc cases' WorldSettings::reorderInterval)")
      ->check(CLI::Range(0, 1000000));
  std::string stateDir;
  app.add_option("--state-dir", stateDir,
                 "keep each size's state after the warm-up in this folder and start from it when "
                 "it is there (a developed flow at 100 000 beads takes 15-20 minutes to reach); "
                 "timing starts 0.01 s after the warm-up either way")
      ->check(CLI::ExistingDirectory);
  app.add_option("--settle", settle, "settling time (cap), s")->capture_default_str();
  app.add_option("--warmup", warmup, "spinning before timing, s")->capture_default_str();
  app.add_option("--measure", seconds, "timed simulated time, s")->capture_default_str();
  if (const auto code = discsim::parseCommandLine(app, argc, argv)) return *code;

  if (referenceBeads == 0)
    referenceBeads = std::find(sizes.begin(), sizes.end(), 5000L) != sizes.end() ? 5000 : sizes[0];
  const auto referenceAt = std::find(sizes.begin(), sizes.end(), referenceBeads);
  if (referenceAt == sizes.end()) {
    std::fprintf(stderr, "bench_scaling: --reference %ld: not one of the sizes in --beads\n",
                 referenceBeads);
    return 2;
  }
  const std::size_t ref = static_cast<std::size_t>(referenceAt - sizes.begin());
  cpu_set_t allowed;  // the CPUs runs with more than one thread may use
  CPU_ZERO(&allowed);
  if (sched_getaffinity(0, sizeof allowed, &allowed) != 0) return 1;
  if (cpu >= 0 && !CPU_ISSET(cpu, &allowed)) {
    std::fprintf(stderr, "bench_scaling: --cpu %d: not one of the CPUs this process may use\n",
                 cpu);
    return 2;
  }
  if (probeCores) discsim::bench::printCoreProbe("before");
  std::printf(
      "%3s %8s %7s %6s %8s %11s %9s %10s %8s %8s %10s %10s %8s %9s %10s %10s %14s %10s %7s %7s %5s "
      "%3s %7s %9s\n",
      "thr", "beads", "D_m", "rpm", "step1_s", "Mpsteps/s", "us/step", "pairs/bead", "pp/bead",
      "pw/bead", "ns/contact", "steps/bld", "ms/bld", "prox/bld", "B/bead", "peakB/bead",
      "stepPeakB/bead", "heapB/bead", "force%", "build%", "frame", "sw", "pan/lab", "scan/bead");
  std::fflush(stdout);
  // rates[t][s][round] and perContact[t][s][round] at thread count t
  const std::size_t counts = threadCounts.size();
  std::vector<std::vector<std::vector<double>>> rates(
      counts, std::vector<std::vector<double>>(sizes.size())),
      perContact = rates;
  for (int round = 0; round < rounds; ++round) {
    for (std::size_t t = 0; t < counts; ++t) {
      const int threads = threadCounts[t];
      double reference = 0.0, referenceContact = 0.0;
      for (std::size_t s = 0; s < sizes.size(); ++s) {
        const long target = sizes[s];
        int fds[2];
        if (pipe(fds) != 0) return 1;
        const pid_t child = fork();
        if (child == 0) {
          close(fds[0]);
          // A one-thread run on --cpu: the host's cores differ in speed (and in their path to
          // memory) by 10-25 % for minutes at a time, which would otherwise enter the ratios.
          // More threads get every CPU the process may use.
          if (threads == 1 && cpu >= 0) {
            if (!discsim::bench::pinThisThread(cpu)) _exit(1);
          } else if (pthread_setaffinity_np(pthread_self(), sizeof allowed, &allowed) != 0) {
            _exit(1);
          }
          Result r{};
          try {
            r = measure(target, threads, settle, warmup, seconds,
                        broadphase == "dbvt" ? discsim::BroadphaseKind::DynamicTree
                                             : discsim::BroadphaseKind::SweepAndPrune,
                        similarity == "froude",
                        frame == "lab"   ? discsim::BroadphaseFrame::Lab
                        : frame == "pan" ? discsim::BroadphaseFrame::Pan
                                         : discsim::BroadphaseFrame::Auto,
                        tiles, group, static_cast<std::size_t>(keepArraysBelow), skin,
                        discsim::bench::verletCriterionNamed(verlet), reorderEvery, nearSkin,
                        stateDir);
          } catch (const std::exception& e) {
            // A saved state that cannot be read or written (--state-dir) is bad input.
            std::fprintf(stderr, "bench_scaling: %ld beads: %s\n", target, e.what());
            _exit(2);
          }
          if (write(fds[1], &r, sizeof r) != static_cast<ssize_t>(sizeof r)) _exit(1);
          _exit(0);
        }
        close(fds[1]);
        Result r{};
        const bool ok = read(fds[0], &r, sizeof r) == static_cast<ssize_t>(sizeof r);
        close(fds[0]);
        int status = 0;
        waitpid(child, &status, 0);
        if (!ok) {
          std::fprintf(stderr, "bench_scaling: the run with %ld beads failed\n", target);
          return WIFEXITED(status) && WEXITSTATUS(status) == 2 ? 2 : 1;
        }
        if (s == ref) reference = r.rate, referenceContact = r.nsPerContact;
        // The share on each run's line is of the --reference size's run in the same round, as in
        // the medians' table; a size listed before the reference has none yet.
        char share[96] = "";
        if (s >= ref)
          std::snprintf(share, sizeof share,
                        "  (%.0f %% of the %ld-bead run's rate; %.0f %% of its speed per contact)",
                        100.0 * r.rate / reference, referenceBeads,
                        r.nsPerContact > 0.0 ? 100.0 * referenceContact / r.nsPerContact : 0.0);
        std::printf(
            "%3d %8.0f %7.3f %6.2f %8.2f %11.2f %9.1f %10.2f %8.3f %8.3f %10.1f %10.1f %8.1f %9.1f "
            "%10.0f %10.0f %14.0f %10.0f %7.1f %7.1f %5s %3.0f %7.2f %9.2f%s\n",
            threads, r.beads, r.diameter, r.rpm, r.firstStep, 1e-6 * r.rate, r.usPerStep,
            r.pairsPerBead, r.ppPerBead, r.pwPerBead, r.nsPerContact, r.stepsPerBuild, r.msPerBuild,
            r.proxiesPerBuild, r.residentPerBead, r.peakPerBead, r.stepPeakPerBead, r.heapPerBead,
            r.forceShare, r.buildShare, r.panFrame > 0.0 ? "pan" : "lab", r.frameSwitches,
            r.motionRatio, r.scannedPerBead, share);
        std::fflush(stdout);
        rates[t][s].push_back(1e-6 * r.rate);
        perContact[t][s].push_back(r.nsPerContact);
      }
    }
  }
  if (probeCores) discsim::bench::printCoreProbe("after");
  if (rounds > 1) {
    std::printf(
        "\nmedians over %d rounds (each round runs every size once, in order, at each thread "
        "count)%s\n",
        rounds, cpu >= 0 ? (", one-thread runs on cpu " + std::to_string(cpu)).c_str() : "");
    const std::string shareHead = "% of " + std::to_string(referenceBeads);
    std::printf("%3s %8s %11s %15s %10s %12s %s\n", "thr", "beads", "Mpsteps/s", "min-max",
                "ns/contact", shareHead.c_str(),
                ("(each round's " + shareHead + " in the same round)").c_str());
    for (std::size_t t = 0; t < counts; ++t)
      for (std::size_t s = 0; s < sizes.size(); ++s) {
        const auto [lo, hi] = std::minmax_element(rates[t][s].begin(), rates[t][s].end());
        std::vector<double> share;  // % of the reference size's rate, round by round
        std::string perRound;
        for (std::size_t k = 0; k < rates[t][s].size(); ++k) {
          share.push_back(100.0 * rates[t][s][k] / rates[t][ref][k]);
          perRound += (perRound.empty() ? "" : " ") + std::to_string(std::lround(share.back()));
        }
        std::printf("%3d %8ld %11.2f %7.2f-%-7.2f %10.1f %12.0f (%s)\n", threadCounts[t], sizes[s],
                    discsim::bench::median(rates[t][s]), *lo, *hi,
                    discsim::bench::median(perContact[t][s]), discsim::bench::median(share),
                    perRound.c_str());
      }
  }
  return 0;
}
