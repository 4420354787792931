// SPDX-License-Identifier: MIT
#include "disc_run.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <ostream>
#include <stdexcept>

#include "contact_model/registry.h"

namespace discsim {

namespace {
void requireRange(double value, double lo, double hi, bool loOpen, const char* name,
                  const char* unit) {
  const bool okLo = loOpen ? value > lo : value >= lo;
  if (!(okLo && value <= hi)) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "%s = %g %s is out of range; valid: %s%g, %g] %s", name, value,
                  unit, loOpen ? "(" : "[", lo, hi, unit);
    throw std::invalid_argument(buf);
  }
}

std::string line(const World& w, double wallSeconds, long stepsDone) {
  const StepDiagnostics& d = w.diagnostics();
  const double n = static_cast<double>(w.particles().size());
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "t=%7.3f s  KE=%9.3e J  PE=%9.3e J  pp/bead=%5.2f  pw=%5d  maxOverlap=%6.3f%%d  "
                "maxF=%7.3f N  lost=%d  nan=%d  pairs/bead=%5.2f  %.2f M p-steps/s",
                d.time, d.kineticEnergy, d.potentialEnergy, d.contactsPP / n, d.contactsPW,
                100.0 * d.maxOverlapRatio, d.maxForcePP, d.beadsLost, d.nonFinite,
                d.candidatePairsPerBead,
                wallSeconds > 0 ? 1e-6 * n * stepsDone / wallSeconds : 0.0);
  return buf;
}
}  // namespace

DiscCase toDiscCase(const RunOptions& o) {
  requireRange(o.fillPercent, 0.0, 50.0, true, "fill degree (--fd)", "%");
  requireRange(o.inclinationDeg, 0.0, 90.0, true, "inclination (--ai)", "deg");
  requireRange(o.speedRpm, 0.0, 200.0, false, "speed (--rs)", "rpm");
  requireRange(o.spinTime, 0.0, 1.0e5, false, "spin time (--time)", "s");
  requireRange(o.timeStep, 0.0, 1.0e-2, true, "time step (--dt)", "s");
  requireRange(o.solidFraction, 0.0, 0.74, true, "solid fraction (--phi)", "");
  DiscCase c;
  c.fillFraction = o.fillPercent / 100.0;
  c.disc.inclination = o.inclinationDeg * std::numbers::pi / 180.0;
  c.spinSpeed = o.speedRpm * 2.0 * std::numbers::pi / 60.0;
  c.solidFraction = o.solidFraction;
  c.world.timeStep = o.timeStep;
  c.world.forceTimeStep = o.forceTimeStep;
  c.world.rollingModel = parseRollingModel(o.rollingModel);
  c.seed = o.seed;
  return c;
}

int runDisc(const RunOptions& o, std::ostream& out) {
  const DiscCase c = toDiscCase(o);
  auto world = makeDiscWorld(c);
  const TimeStepCheck check = world->timeStepCheck();
  if (!check.ok && !o.forceTimeStep)
    throw std::invalid_argument("time step (--dt) too large: " + check.message +
                                " (reduce --dt or pass --force)");
  out << "discsim disc run: FD " << o.fillPercent << " %, AI " << o.inclinationDeg << " deg, RS "
      << o.speedRpm << " rpm, " << world->particles().size() << " beads (phi " << o.solidFraction
      << "), rolling model " << o.rollingModel << "\n"
      << "time step: " << check.message << "\n";
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  double nextReport = 0.0;
  auto report = [&](const World& w) {
    if (w.time() + 1e-12 >= nextReport) {
      out << line(w, elapsed(), w.diagnostics().step) << "\n" << std::flush;
      nextReport = w.time() + o.reportEvery;
    }
  };
  out << "settling with the pan at rest...\n";
  const double settle = settleBed(*world, c, report);
  {
    const StepDiagnostics& d = world->diagnostics();
    char buf[400];
    std::snprintf(
        buf, sizeof buf,
        "settled after %.2f s. Candidate pairs in the settled bed: %.2f per bead in the "
        "Verlet list (each pair once; %.1f neighbours per bead), %.2f per bead in Bullet's "
        "pair cache (%.1f AABB neighbours per bead); max overlap %.3f %% d\n",
        settle, d.candidatePairsPerBead, 2 * d.candidatePairsPerBead, d.cachePairsPerBead,
        2 * d.cachePairsPerBead, 100.0 * d.maxOverlapRatio);
    out << buf;
  }
  world->disc()->setAngularSpeed(c.spinSpeed);
  out << "spinning at " << o.speedRpm << " rpm for " << o.spinTime << " s...\n";
  const long steps = std::lround(o.spinTime / c.world.timeStep);
  const long stepsPerReport = std::max(1L, std::lround(o.reportEvery / c.world.timeStep));
  for (long s = 1; s <= steps; ++s) {
    world->step();
    if (s % stepsPerReport == 0 || s == steps)
      out << line(*world, elapsed(), world->diagnostics().step) << "\n" << std::flush;
  }
  const StepDiagnostics& d = world->diagnostics();
  const double total = d.broadphaseSeconds + d.forceSeconds + d.integrationSeconds;
  char buf[400];
  std::snprintf(
      buf, sizeof buf,
      "done: %ld steps, wall %.1f s; time split broadphase %.0f%%, forces %.0f%%, "
      "integration %.0f%%; %ld list builds (every %.1f steps); max overlap ever %.3f %% d\n",
      d.step, elapsed(), 100 * d.broadphaseSeconds / total, 100 * d.forceSeconds / total,
      100 * d.integrationSeconds / total, d.listBuilds,
      static_cast<double>(d.step) / static_cast<double>(std::max(1L, d.listBuilds)),
      100.0 * d.maxOverlapRatioEver);
  out << buf;
  return (d.nonFinite == 0 && d.beadsLost == 0) ? 0 : 1;
}

}  // namespace discsim
