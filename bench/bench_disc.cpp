// SPDX-License-Identifier: MIT
// Benchmark of the study's disc case (not a test): settle the bed, spin the pan, then time
// steps. Prints particle-steps per second, the time split between broadphase, forces and
// integration, and the candidate pairs per bead.
//
// Every combination of the listed filling degrees, skins, broadphases, Verlet criteria and thread
// counts is a variant with its own world. bp% and ms/build include the Verlet criterion's
// checks between builds (WorldSettings::verletCriterion). The variants are timed in turns (--reps
// rounds of
// --measure/--reps simulated seconds each), so that on a shared, noisy machine they all see the
// same load; the median round is reported. The last column hashes the final bead state, so
// variants that differ only in thread count must show the same hash (bit-identical runs).
// "guard-us" is the time per step of the numerical guards (physics/health_check.h), which the
// timed loop runs after every step as `discsim run` does; us/step includes it.
//
//   bench_disc [--fd 2,5] [--ai 50] [--rs 10] [--warmup 1.0] [--measure 0.5] [--skin 2e-3]
//              [--broadphase sap,dbvt,sap-lab,sap-pan,...] [--verlet pairs,relative,half-skin]
//              [--tiles 0,1,2] [--threads 1,2]
//              [--reps 5] [--core-probe] [--cpu C]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "bench_util.h"
#include "case_file.h"
#include "command_line.h"
#include "physics/health_check.h"

namespace {

using discsim::bench::median;
using discsim::bench::pinThisThread;
using discsim::bench::printCoreProbe;

struct Variant {
  double fd = 0.0, skin = 0.0;
  double near = 0.0;       ///< WorldSettings::nearSkinInSkins (unit: skins)
  std::string broadphase;  ///< sap, dbvt (frame auto), with -lab or -pan: that frame
  std::string verlet;      ///< pairs, relative, half-skin (WorldSettings::verletCriterion)
  int threads = 1;
  discsim::DiscCase c;
  std::unique_ptr<discsim::World> world;
  std::vector<double> rate, wall, cpu, bp, fo, in, guard;  // per round
  std::unique_ptr<discsim::HealthCheck> health;
  long steps = 0, builds = 0;
  long scanned = 0;  ///< candidates the pair loop's first pass read in the timed steps
};

/// CPU time of the whole process, all threads (unit: s). On a loaded machine it leaves out the
/// time the benchmark waited for a core, which the wall clock counts.
double processCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// The timed steps of one round, each followed by the numerical guards as `discsim run` calls
/// them; their time is added to `guard` (unit: s). False if a guard fired. Never inlined, so that
/// bench/profile-instructions can count the instructions of exactly these steps (callgrind's
/// --toggle-collect=*timedSteps*), without the filling, settling and warm-up.
[[gnu::noinline]] bool timedSteps(Variant& v, long steps, double& guard) {
  bool healthy = true;
  v.world->advanceSteps(steps, [&] {
    const auto g0 = std::chrono::steady_clock::now();
    if (const discsim::HealthReport r = v.health->check(*v.world)) {
      std::fprintf(stderr, "health check fired: %s\n", r.message.c_str());
      healthy = false;
    }
    guard += std::chrono::duration<double>(std::chrono::steady_clock::now() - g0).count();
    return healthy;
  });
  return healthy;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_disc - time discsim on the study's disc case"};
  std::vector<double> fills{2.0, 5.0};
  double ai = 50.0, rs = 10.0, warmup = 1.0, measure = 0.5, dt = 4e-5;
  std::vector<double> skins{discsim::WorldSettings{}.skin};
  std::vector<std::string> broadphases{"sap"};
  std::vector<int> threadCounts{1};
  std::vector<int> tileCounts{0};
  std::vector<int> groupSizes{discsim::WorldSettings{}.broadphaseGroup};
  std::vector<std::string> verlets{"pairs"};
  std::string rolling = "edem";
  int reps = 5;
  bool probeCores = false;
  int cpu = -1;
  app.add_option("--cpu", cpu,
                 "time the one-thread variants pinned to this CPU (the host's vCPUs differ in "
                 "speed, and drift, for minutes at a time); -1 = wherever the system puts them. "
                 "Variants with more threads use every CPU the process may")
      ->check(CLI::Range(-1, CPU_SETSIZE - 1))
      ->capture_default_str();
  app.add_option("--fd", fills, "filling degrees, % (list)")->delimiter(',')->capture_default_str();
  app.add_flag(
      "--core-probe", probeCores,
      "before and after the rounds, time a memory-bound loop on each CPU and a cache line's "
      "round trip between CPUs: on a shared VM the cores differ in speed (a 2-thread step "
      "waits for the slower one) and can sit far apart (every value the threads share "
      "pays the trip)");
  app.add_option("--ai", ai, "inclination, degrees")->capture_default_str();
  app.add_option("--rs", rs, "speed, rpm")->capture_default_str();
  app.add_option("--warmup", warmup, "spinning time before timing, s")->capture_default_str();
  app.add_option("--measure", measure, "timed simulated time per variant, s")
      ->capture_default_str();
  app.add_option("--dt", dt, "time step, s")->capture_default_str();
  app.add_option("--skin", skins, "Verlet skins, m (list)")->delimiter(',')->capture_default_str();
  app.add_option("--broadphase", broadphases,
                 "Bullet broadphases: sap, dbvt (pairs found in the frame WorldSettings picks), "
                 "sap-lab, dbvt-lab, sap-pan, dbvt-pan (in that frame) (list)")
      ->delimiter(',')
      ->check(CLI::IsMember({"sap", "dbvt", "sap-lab", "dbvt-lab", "sap-pan", "dbvt-pan"}))
      ->capture_default_str();
  app.add_option("--verlet", verlets,
                 "when the Verlet list is built again (list): pairs (once a pair the list left out "
                 "touches: the relative bound, then the pairs where it nears the skin), relative "
                 "(once beads that could meet may have closed in by the skin), half-skin (once any "
                 "bead has moved half the skin); the v column shows p, r or h")
      ->delimiter(',')
      ->check(CLI::IsMember({"relative", "pairs", "half-skin"}))
      ->capture_default_str();
  app.add_option("--threads", threadCounts, "thread counts (list)")
      ->delimiter(',')
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  app.add_option("--tiles", tileCounts,
                 "sweep-and-prune tiles (list; 0 = WorldSettings' default); the bp column shows "
                 "the broadphase, the tiles in use, the frame at the end and the changes of frame "
                 "so far, as sap:2@pan/1")
      ->delimiter(',')
      ->check(CLI::Range(0, discsim::BulletBroadphase::kMaxTiles))
      ->capture_default_str();
  app.add_option("--group", groupSizes,
                 "beads per sweep-and-prune proxy (list; the pairs found are the same); the bp "
                 "column shows it after the tiles, as sap:1x32@lab/0")
      ->delimiter(',')
      ->check(CLI::Range(1, discsim::BulletBroadphase::kMaxGroupSize))
      ->capture_default_str();
  app.add_option("--rolling", rolling, "rolling friction model: edem, cdt, epsd2")
      ->check(CLI::IsMember({"edem", "cdt", "epsd2"}))
      ->capture_default_str();
  app.add_option("--reps", reps, "timed rounds per variant (median reported)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  long keepArraysBelow = static_cast<long>(discsim::WorldSettings{}.keepBuildArraysBelow);
  app.add_option("--keep-arrays-below", keepArraysBelow,
                 "list builds reuse the last build's arrays below this many beads (0 = never: "
                 "freed after each build, less memory)")
      ->check(CLI::Range(0L, 1000000000L))
      ->capture_default_str();
  int blockLevels = discsim::WorldSettings{}.forceBlockLevels;
  app.add_option("--block-levels", blockLevels,
                 "2^L force blocks, which fix each bead's summation order (the results depend on "
                 "L in their last bits, never on the thread count)")
      ->check(CLI::Range(0, 7))
      ->capture_default_str();
  std::vector<double> nearSkins{discsim::WorldSettings{}.nearSkinInSkins};
  app.add_option("--near-skin", nearSkins,
                 "the pair loop's near list: between its builds, read only the candidates closer "
                 "than r_i + r_j + this many skins at its build, in [0, 1) (list; 0 = every "
                 "candidate at every step; the results are the same); the near column shows it, "
                 "scan/bd the candidates read per bead and step")
      ->delimiter(',')
      ->check(CLI::Range(0.0, 0.999))
      ->capture_default_str();
  if (const auto code = discsim::parseCommandLine(app, argc, argv)) return *code;
  cpu_set_t allowed;  // the CPUs this process may use, restored after each pinned round
  if (pthread_getaffinity_np(pthread_self(), sizeof allowed, &allowed) != 0) return 1;
  if (cpu >= 0 && !CPU_ISSET(cpu, &allowed)) {
    std::fprintf(stderr, "bench_disc: --cpu %d: not one of the CPUs this process may use\n", cpu);
    return 2;
  }

  std::vector<Variant> variants;
  for (double fd : fills)
    for (double skin : skins)
      for (const std::string& b : broadphases)
        for (const std::string& verlet : verlets)
          for (int tiles : tileCounts)
            for (int group : groupSizes)
              for (int t : threadCounts)
                for (double near : nearSkins) {
                  Variant v;
                  v.near = near;
                  v.fd = fd;
                  v.skin = skin;
                  v.broadphase = b;
                  v.verlet = verlet;
                  v.threads = t;
                  discsim::CaseConfig config;
                  config.set("run.fill_degree_percent", discsim::CaseValue(fd));
                  config.set("run.inclination_deg", discsim::CaseValue(ai));
                  config.set("run.speed_rpm", discsim::CaseValue(rs));
                  config.set("run.time_step_s", discsim::CaseValue(dt));
                  config.set("run.rolling_model", discsim::CaseValue(rolling));
                  v.c = config.toDiscCase();
                  v.c.world.skin = skin;
                  v.c.world.broadphase = b.rfind("sap", 0) == 0
                                             ? discsim::BroadphaseKind::SweepAndPrune
                                             : discsim::BroadphaseKind::DynamicTree;
                  v.c.world.broadphaseFrame =
                      b.find("-lab") != std::string::npos   ? discsim::BroadphaseFrame::Lab
                      : b.find("-pan") != std::string::npos ? discsim::BroadphaseFrame::Pan
                                                            : discsim::BroadphaseFrame::Auto;
                  v.c.world.threads = t;
                  v.c.world.verletCriterion = discsim::bench::verletCriterionNamed(verlet);
                  v.c.world.broadphaseTiles = tiles;
                  v.c.world.broadphaseGroup = group;
                  v.c.world.keepBuildArraysBelow = static_cast<std::size_t>(keepArraysBelow);
                  v.c.world.forceBlockLevels = blockLevels;
                  v.c.world.nearSkinInSkins = v.near;
                  std::fprintf(
                      stderr,
                      "preparing FD %.2f %% skin %.2f mm %s tiles %d, %d thread(s), near %.2f "
                      "skins...\n",
                      fd, skin * 1e3, b.c_str(), tiles, t, near);
                  v.world = discsim::makeDiscWorld(v.c);
                  discsim::settleBed(*v.world, v.c);
                  v.world->disc()->setAngularSpeed(v.c.spinSpeed);
                  v.world->advance(warmup);
                  v.health = std::make_unique<discsim::HealthCheck>(*v.world, v.c.spinSpeed);
                  variants.push_back(std::move(v));
                }

  if (probeCores) printCoreProbe("before");
  const long stepsPerRound = std::max(1L, std::lround(measure / dt / reps));
  for (int r = 0; r < reps; ++r)
    for (Variant& v : variants) {
      const bool pinned = v.threads == 1 && cpu >= 0;
      if (pinned && !pinThisThread(cpu)) return 1;
      const discsim::StepDiagnostics before = v.world->diagnostics();
      const long scannedBefore = v.world->boundTests().nearScanned;
      const auto t0 = std::chrono::steady_clock::now();
      const double cpu0 = processCpuSeconds();
      double guard = 0.0;
      if (!timedSteps(v, stepsPerRound, guard)) return 4;
      v.cpu.push_back(processCpuSeconds() - cpu0);
      if (pinned && pthread_setaffinity_np(pthread_self(), sizeof allowed, &allowed) != 0) return 1;
      v.guard.push_back(guard);
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const discsim::StepDiagnostics& d = v.world->diagnostics();
      const double n = static_cast<double>(v.world->particles().size());
      v.rate.push_back(n * static_cast<double>(stepsPerRound) / wall);
      v.wall.push_back(wall);
      v.bp.push_back(d.broadphaseSeconds - before.broadphaseSeconds);
      v.fo.push_back(d.forceSeconds - before.forceSeconds);
      v.in.push_back(d.integrationSeconds - before.integrationSeconds);
      v.steps += stepsPerRound;
      v.builds += d.listBuilds - before.listBuilds;
      v.scanned += v.world->boundTests().nearScanned - scannedBefore;
    }

  if (probeCores) printCoreProbe("after");
  std::printf(
      "%6s %6s %7s %14s %1s %3s %4s %10s %8s %9s %9s %8s %6s %6s %6s %9s %9s %10s %8s %7s %18s\n",
      "FD%", "beads", "skin_mm", "bp", "v", "thr", "near", "Mpsteps/s", "min-max", "us/step",
      "cpu-us/st", "guard-us", "bp%", "force%", "integ%", "steps/bld", "ms/build", "pairs/bead",
      "cache/bd", "scan/bd", "state hash");
  for (const Variant& v : variants) {
    const discsim::StepDiagnostics& d = v.world->diagnostics();
    const double n = static_cast<double>(v.world->particles().size());
    const double rate = median(v.rate);
    const double bp = median(v.bp), fo = median(v.fo), in = median(v.in);
    const double staged = bp + fo + in;
    const double buildsPerRound = static_cast<double>(v.builds) / reps;
    std::printf(
        "%6.2f %6.0f %7.3f %14s %1s %3d %4.2f %10.2f %4.1f-%-4.1f %8.1f %9.1f %8.2f %6.1f %6.1f "
        "%6.1f "
        "%9.1f "
        "%9.3f "
        "%10.2f "
        "%8.2f %7.2f %18llx\n",
        v.fd, n, v.skin * 1e3,
        (v.broadphase + ":" + std::to_string(v.world->broadphaseTiles()) + "x" +
         std::to_string(v.c.world.broadphaseGroup) + "@" +
         (v.world->broadphaseFrame().pan ? "pan" : "lab") + "/" +
         std::to_string(v.world->broadphaseFrame().switches))
            .c_str(),
        v.verlet == "half-skin" ? "h"
        : v.verlet == "pairs"   ? "p"
                                : "r",
        v.threads, v.near, 1e-6 * rate, 1e-6 * *std::min_element(v.rate.begin(), v.rate.end()),
        1e-6 * *std::max_element(v.rate.begin(), v.rate.end()), 1e6 * n / rate,
        1e6 * median(v.cpu) / static_cast<double>(stepsPerRound),
        1e6 * median(v.guard) / static_cast<double>(stepsPerRound), 100 * bp / staged,
        100 * fo / staged, 100 * in / staged,
        v.builds > 0 ? static_cast<double>(v.steps) / static_cast<double>(v.builds) : 0.0,
        buildsPerRound > 0 ? 1e3 * bp / buildsPerRound : 0.0, d.candidatePairsPerBead,
        d.cachePairsPerBead,
        static_cast<double>(v.scanned) / (n * static_cast<double>(std::max(v.steps, 1L))),
        static_cast<unsigned long long>(stateHash(v.world->particles())));
    const discsim::World::BoundTests& b = v.world->boundTests();
    const double evaluations = static_cast<double>(b.evaluations);
    std::printf(
        "       Verlet criterion since the start: %ld bound evaluations, %ld measures of the "
        "watched pairs alone, %ld tests known without (%.1f evaluations a build); %ld bead "
        "pairs examined, %ld measured; lists ended by a bead at the far limit %ld, by a pair "
        "touching %ld; near lists built %ld times in %ld steps\n",
        b.evaluations, b.pairMeasures, b.skips,
        evaluations / static_cast<double>(std::max(v.world->diagnostics().listBuilds, 1L)),
        b.pairsExamined, b.pairsMeasured, b.farBuilds, b.touchBuilds, b.nearBuilds,
        v.world->diagnostics().step);
  }
  return 0;
}
