// SPDX-License-Identifier: MIT
// Benchmark of the study's disc case (not a test): settle the bed, spin the pan, then time a
// window of steps. Prints particle-steps per second, the time split between broadphase, forces
// and integration, and the candidate pairs per bead.
//
//   bench_disc [--fd 2,5] [--ai 50] [--rs 10] [--warmup 1.0] [--measure 0.5] [--skin 0.5e-3]
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <numbers>
#include <vector>

#include "case_file.h"

int main(int argc, char** argv) {
  CLI::App app{"bench_disc - time discsim on the study's disc case"};
  std::vector<double> fills{2.0, 5.0};
  double ai = 50.0, rs = 10.0, warmup = 1.0, measure = 0.5, dt = 4e-5;
  std::vector<double> skins{0.5e-3};
  app.add_option("--fd", fills, "filling degrees, % (list)")->delimiter(',')->capture_default_str();
  app.add_option("--ai", ai, "inclination, degrees")->capture_default_str();
  app.add_option("--rs", rs, "speed, rpm")->capture_default_str();
  app.add_option("--warmup", warmup, "spinning time before timing, s")->capture_default_str();
  app.add_option("--measure", measure, "timed simulated time, s")->capture_default_str();
  app.add_option("--dt", dt, "time step, s")->capture_default_str();
  app.add_option("--skin", skins, "Verlet skins, m (list)")->delimiter(',')->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  std::printf("%6s %6s %8s %10s %9s %8s %8s %8s %10s %10s %10s %9s\n", "FD%", "beads", "skin_mm",
              "Mpsteps/s", "us/step", "bp%", "force%", "integ%", "steps/bld", "ms/build",
              "pairs/bead", "cache/bd");
  for (double fd : fills) {
    for (double skin : skins) {
      discsim::CaseConfig config;
      config.set("run.fill_degree_percent", discsim::CaseValue(fd));
      config.set("run.inclination_deg", discsim::CaseValue(ai));
      config.set("run.speed_rpm", discsim::CaseValue(rs));
      config.set("run.time_step_s", discsim::CaseValue(dt));
      discsim::DiscCase c = config.toDiscCase();
      c.world.skin = skin;
      auto world = discsim::makeDiscWorld(c);
      discsim::settleBed(*world, c);
      world->disc()->setAngularSpeed(c.spinSpeed);
      world->advance(warmup);
      const discsim::StepDiagnostics before = world->diagnostics();
      const long steps = std::lround(measure / dt);
      const auto t0 = std::chrono::steady_clock::now();
      for (long s = 0; s < steps; ++s) world->step();
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const discsim::StepDiagnostics& d = world->diagnostics();
      const double bp = d.broadphaseSeconds - before.broadphaseSeconds;
      const double fo = d.forceSeconds - before.forceSeconds;
      const double in = d.integrationSeconds - before.integrationSeconds;
      const double staged = bp + fo + in;
      const long builds = d.listBuilds - before.listBuilds;
      const double n = static_cast<double>(world->particles().size());
      std::printf("%6.2f %6.0f %8.3f %10.2f %9.1f %8.1f %8.1f %8.1f %10.1f %10.3f %10.2f %9.2f\n",
                  fd, n, skin * 1e3, 1e-6 * n * steps / wall, 1e6 * wall / steps, 100 * bp / staged,
                  100 * fo / staged, 100 * in / staged,
                  builds > 0 ? static_cast<double>(steps) / builds : 0.0,
                  builds > 0 ? 1e3 * bp / builds : 0.0, d.candidatePairsPerBead,
                  d.cachePairsPerBead);
      std::fflush(stdout);
    }
  }
  return 0;
}
