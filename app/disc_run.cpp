// SPDX-License-Identifier: MIT
#include "disc_run.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <ostream>
#include <set>
#include <sstream>
#include <system_error>

#include "atomic_file.h"
#include "checkpoint.h"
#include "contact_model/registry.h"
#include "physics/health_check.h"
#include "physics/thread_pool.h"
#include "regimes/departure_angle.h"
#include "regimes/regime_classifier.h"
#include "regimes/velocity_profile.h"
#include "render_outputs.h"
#include "steady_state.h"
#include "vtu_writer.h"

namespace discsim {

namespace fs = std::filesystem;

fs::path partialDir(const fs::path& out) {
  fs::path p = out;
  if (p.filename().empty()) p = p.parent_path();
  return p.string() + ".partial";
}

namespace {

using Clock = std::chrono::steady_clock;

/// A health check fired during settling (thrown out of settleBed's per-step hook).
struct NumericalFailure {
  HealthReport report;
};

/// Console and log.txt at once.
class Log {
 public:
  Log(std::ostream& console, const fs::path& file, bool append)
      : console_(console), file_(file, append ? std::ios::app : std::ios::trunc) {}
  void operator()(const std::string& text) {
    console_ << text << "\n" << std::flush;
    file_ << text << "\n" << std::flush;
  }

 private:
  std::ostream& console_;
  std::ofstream file_;
};

std::string format(const char* fmt, auto... args) {
  char buf[1024];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

double centroidHeight(const World& w) {
  const ParticleStore& p = w.particles();
  double sum = 0.0;
  long n = 0;
  const double z0 = w.disc()->spec().origin.z();
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.lost[i]) sum += p.position[i].z() - z0, ++n;
  return n > 0 ? sum / static_cast<double>(n) : 0.0;
}

long activeBeads(const World& w) {
  long n = 0;
  for (auto l : w.particles().lost) n += l ? 0 : 1;
  return n;
}

const char* kTimeseriesHeader =
    "time_s,phase,kinetic_energy_J,potential_energy_J,contacts_pp,contacts_pw,contacts_per_bead,"
    "max_force_pp_N,max_force_pw_N,centroid_height_m,max_overlap_ratio,beads_lost\n";

std::string timeseriesRow(const World& w, const char* phase) {
  const StepDiagnostics& d = w.diagnostics();
  const double n = static_cast<double>(std::max(1L, activeBeads(w)));
  return format("%.6f,%s,%.9e,%.9e,%d,%d,%.6f,%.9e,%.9e,%.9e,%.6e,%d\n", d.time, phase,
                d.kineticEnergy, d.potentialEnergy, d.contactsPP, d.contactsPW, d.contactsPP / n,
                d.maxForcePP, d.maxForcePW, centroidHeight(w), d.maxOverlapRatio, d.beadsLost);
}

std::string duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  if (s >= 3600) return format("%ldh%02ldm", s / 3600, (s / 60) % 60);
  if (s >= 60) return format("%ldm%02lds", s / 60, s % 60);
  return format("%lds", s);
}

/// Appends one snapshot (time, lost flags, positions, velocities) to samples.bin.
void appendSample(std::ofstream& out, const World& w) {
  const ParticleStore& p = w.particles();
  const double t = w.time();
  const std::uint64_t n = p.size();
  // In bead-id order (World may keep its arrays in another order), as analyseSamples reads them.
  const std::vector<int> at = p.indexOfId();
  std::vector<std::uint8_t> lost(n);
  std::vector<Eigen::Vector3d> position(n), velocity(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = static_cast<std::size_t>(at[k]);
    lost[k] = p.lost[i];
    position[k] = p.position[i];
    velocity[k] = p.velocity[i];
  }
  out.write(reinterpret_cast<const char*>(&t), sizeof t);
  out.write(reinterpret_cast<const char*>(&n), sizeof n);
  out.write(reinterpret_cast<const char*>(lost.data()), static_cast<std::streamsize>(n));
  out.write(reinterpret_cast<const char*>(position.data()),
            static_cast<std::streamsize>(n * sizeof(Eigen::Vector3d)));
  out.write(reinterpret_cast<const char*>(velocity.data()),
            static_cast<std::streamsize>(n * sizeof(Eigen::Vector3d)));
}

/// Feeds every stored window sample to the regime estimators.
void analyseSamples(const fs::path& file, const std::vector<double>& radius,
                    DepartureAngleEstimator& departure, VelocityProfileEstimator& profile,
                    RegimeFeatureEstimator& regime) {
  std::ifstream in(file, std::ios::binary);
  std::vector<std::uint8_t> lost;
  std::vector<Eigen::Vector3d> position, velocity;
  while (true) {
    double t = 0.0;
    std::uint64_t n = 0;
    if (!in.read(reinterpret_cast<char*>(&t), sizeof t)) break;
    if (!in.read(reinterpret_cast<char*>(&n), sizeof n)) break;
    lost.resize(n);
    position.resize(n);
    velocity.resize(n);
    in.read(reinterpret_cast<char*>(lost.data()), static_cast<std::streamsize>(n));
    in.read(reinterpret_cast<char*>(position.data()),
            static_cast<std::streamsize>(n * sizeof(Eigen::Vector3d)));
    in.read(reinterpret_cast<char*>(velocity.data()),
            static_cast<std::streamsize>(n * sizeof(Eigen::Vector3d)));
    if (!in) break;
    const BedSnapshot snap{position, velocity, radius, lost};
    departure.add(snap);
    profile.add(snap);
    regime.add(snap, t);
  }
}

nlohmann::json numberOrNull(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json();
}

}  // namespace

int runCase(const RunRequest& request, std::ostream& console) {
  const auto wallStart = Clock::now();
  auto wallNow = [&] { return std::chrono::duration<double>(Clock::now() - wallStart).count(); };
  CaseConfig config = request.config;
  const fs::path out = request.out;
  const fs::path work = partialDir(out);
  const fs::path checkpointFile = work / "checkpoint.bin";
  const fs::path previousFile = work / "checkpoint.prev.bin";

  // Where the run lives, and what it resumes.
  bool resumed = false;
  if (request.resume) {
    if (fs::exists(out / "summary.json") && !fs::exists(work))
      throw InputError("--resume " + out.string() + ": that run is already complete");
    if (!fs::exists(work / "case.toml"))
      throw InputError("--resume " + out.string() + ": no unfinished run there (" +
                       (work / "case.toml").string() + " not found)");
    config = CaseConfig();
    config.loadFile(work / "case.toml");
    resumed = fs::exists(checkpointFile) || fs::exists(previousFile);
    if (!resumed && fs::exists(work / "summary.json")) {
      // Killed after the last outputs were written and the checkpoints removed, before the
      // rename: everything is there (the checkpoints go only after the images and plots).
      fs::remove(work / "samples.bin");
      fs::rename(work, out);
      console << "the run had finished before it was stopped; results in " << out.string() << "/\n";
      std::ifstream in(out / "summary.json");
      const nlohmann::json j = nlohmann::json::parse(in);
      return j.value("beads_lost", 0) > 0 || j.value("non_finite", 0) > 0 ? 1 : 0;
    }
  } else {
    if (fs::exists(out)) throw InputError("output directory " + out.string() + " already exists");
    if (fs::exists(work))
      throw InputError(work.string() + " holds an unfinished run: continue it with --resume " +
                       out.string() + " or remove it");
  }
  DiscCase c = config.toDiscCase();  // validates
  c.world.threads = request.threads > 0 ? request.threads : defaultThreadCount();
  if (!resumed) {
    fs::remove_all(work);
    fs::create_directories(work / "vtu");
    writeFileAtomically(work / "case.toml", [&](std::ostream& o) { o << config.toToml(); });
  }
  Log log(console, work / "log.txt", resumed);
  // A numerical guard fired: the diagnostic goes to the log and to stderr, the directory stays
  // OUT.partial (no summary.json) and the exit code is kExitNumericalFailure.
  auto numericalFailure = [&](const HealthReport& r, const char* phase) {
    const std::string text = r.message + " (while " + phase + ")";
    log("error: " + text);
    if (&console != &std::cerr) std::cerr << "discsim: error: " << text << "\n";
    log(format("run stopped: %s is left unfinished, without summary.json", work.c_str()));
    return kExitNumericalFailure;
  };

  const double dt = c.world.timeStep;
  const double spinTime = config.number("run.time_s");
  const double window = config.number("run.window_s");
  const long totalSteps = std::lround(spinTime / dt);
  auto every = [&](const char* key) {
    const double interval = config.number(key);
    return interval > 0.0 ? std::max(1L, std::lround(interval / dt)) : 0L;
  };
  const long sampleSteps = every("output.sample_interval_s");
  const long seriesSteps = every("output.timeseries_interval_s");
  const long snapshotSteps = every("output.snapshot_interval_s");
  const long checkpointSteps = every("output.checkpoint_interval_s");
  const long frameSteps = every("output.frame_interval_s");
  const int imageSize = static_cast<int>(config.integer("output.image_size_px"));
  const long windowStartStep = totalSteps - std::lround(window / dt);

  auto world = makeDiscWorld(c);
  const long beads = static_cast<long>(world->particles().size());
  RunState state;
  std::vector<std::pair<double, std::string>> snapshots;
  auto snapshotName = [](long k) { return format("vtu/snapshot_%05ld.vtu", k); };

  if (resumed) {
    // The newest good checkpoint: checkpoint.bin, else the one before it. A candidate is good when
    // its container verifies (checksum), its payload loads and the outputs it continues are at
    // least as long as it recorded (they are cut back to those sizes).
    std::vector<std::string> refused;
    fs::path used;
    for (const fs::path& file : {checkpointFile, previousFile}) {
      if (!fs::exists(file)) continue;
      if (!refused.empty()) world = makeDiscWorld(c);  // a failed load may have changed it
      RunState candidate;
      try {
        readCheckpointFile(file, candidate, *world);
        if (static_cast<long>(world->particles().size()) != beads)
          throw CheckpointError(file.string() + ": holds " +
                                std::to_string(world->particles().size()) +
                                " beads, the case has " + std::to_string(beads));
        auto fits = [&](const char* name, std::uint64_t bytes) {
          const fs::path f = work / name;
          const std::uint64_t size = fs::exists(f) ? fs::file_size(f) : 0;
          if (size < bytes)
            throw CheckpointError(file.string() + ": continues " + name + " at " +
                                  std::to_string(bytes) + " bytes, but the file holds " +
                                  std::to_string(size));
        };
        fits("timeseries.csv", candidate.timeseriesBytes);
        fits("samples.bin", candidate.samplesBytes);
        state = std::move(candidate);
        used = file;
        break;
      } catch (const CheckpointError& e) {
        refused.push_back(e.what());
        log(std::string("warning: checkpoint refused: ") + e.what());
        if (&console != &std::cerr)
          std::cerr << "discsim: warning: checkpoint refused: " << e.what() << "\n";
      }
    }
    if (used.empty()) {
      std::string why;
      for (const auto& r : refused) why += "\n  " + r;
      throw InputError("cannot resume " + out.string() + ": no good checkpoint in " +
                       work.string() + why + "\nremove " + work.string() +
                       " to run the case again from the start");
    }
    if (used == previousFile) {
      // The bad newer one is kept aside; the good one becomes checkpoint.bin, so that the next
      // rotation never moves a bad file over it.
      if (fs::exists(checkpointFile)) fs::rename(checkpointFile, work / "checkpoint.bad.bin");
      fs::rename(previousFile, checkpointFile);
      log("fell back to the previous checkpoint (now " + checkpointFile.string() + ")");
    }
    fs::resize_file(work / "timeseries.csv", state.timeseriesBytes);
    if (fs::exists(work / "samples.bin")) fs::resize_file(work / "samples.bin", state.samplesBytes);
    log(format("resumed from %s at t = %.4f s (%ld of %ld spinning steps done)", used.c_str(),
               world->time(), state.spinStep, totalSteps));
  } else {
    log(format("discsim run -> %s", out.c_str()));
    log(format("case: FD %g %%, AI %g deg, RS %g rpm, %g s spinning (window %g s), rolling %s",
               config.number("run.fill_degree_percent"), config.number("run.inclination_deg"),
               config.number("run.speed_rpm"), spinTime, window,
               config.text("run.rolling_model").c_str()));
    log(format("beads: %ld (FD %g %% of the pan volume at bulk solid fraction %g, d = %g mm)",
               beads, config.number("run.fill_degree_percent"), c.solidFraction,
               1e3 * c.beadDiameter));
    log("time step: " + world->timeStepCheck().message);
    std::ofstream series(work / "timeseries.csv", std::ios::trunc);
    series << kTimeseriesHeader;
    log("settling with the pan at rest...");
    HealthCheck settleHealth(*world, c.spinSpeed);
    try {
      state.settleTime = settleBed(
          *world, c, [&](const World& w) { series << timeseriesRow(w, "settle"); },
          [&](const World& w) {
            if (HealthReport r = settleHealth.check(w)) throw NumericalFailure{std::move(r)};
          });
    } catch (const NumericalFailure& f) {
      series << timeseriesRow(*world, "settle");
      return numericalFailure(f.report, "settling");
    }
    const StepDiagnostics& d = world->diagnostics();
    log(
        format("settled in %.2f s: KE %.3e J, %.2f pp contacts per bead, candidate pairs %.2f per "
               "bead (%.1f neighbours), Bullet pair cache %.2f per bead, max overlap %.3f %% d",
               state.settleTime, d.kineticEnergy, d.contactsPP / static_cast<double>(beads),
               d.candidatePairsPerBead, 2 * d.candidatePairsPerBead, d.cachePairsPerBead,
               100 * d.maxOverlapRatio));
    series.flush();
    state.timeseriesBytes = static_cast<std::uint64_t>(fs::file_size(work / "timeseries.csv"));
    log(format("spinning at %g rpm for %g s (%ld steps)...", config.number("run.speed_rpm"),
               spinTime, totalSteps));
  }
  if (!resumed) state.spinStart = world->time();
  world->disc()->setAngularSpeed(c.spinSpeed);
  const double spinStart = state.spinStart;
  for (long k = 0; k < state.snapshots; ++k)
    snapshots.emplace_back(spinStart + (k + 1) * snapshotSteps * dt, snapshotName(k));

  std::ofstream series(work / "timeseries.csv", std::ios::app);
  std::ofstream samples(work / "samples.bin", std::ios::app | std::ios::binary);
  // Images are a by-product: when rendering fails the run goes on, with a warning in the log.
  std::unique_ptr<render::Renderer> renderer;
  std::string renderError;           // the first failure; nothing is rendered after it
  std::set<std::string> unrendered;  // what was skipped, each said once
  auto withRenderer = [&](const char* what, const auto& draw) {
    if (renderError.empty()) {
      try {
        if (!renderer) renderer = std::make_unique<render::Renderer>();
        draw(*renderer);
        return;
      } catch (const std::exception& e) {
        renderError = e.what();
      }
    }
    if (unrendered.insert(what).second)
      log(std::string("warning: ") + what + " not written, rendering failed: " + renderError);
  };
  if (frameSteps) fs::create_directories(work / "frames");
  const bool tty = isatty(2);
  // The rate and the ETA are those of the spinning in this process: its steps over its wall time
  // (setting up and settling are left out of both).
  const double spinWallStart = wallNow();
  double nextProgress = spinWallStart + 1.0;  // the first line once the rate means something
  const long stepsAtStart = state.spinStep;
  int exitCode = 0;
  HealthCheck health(*world, c.spinSpeed);

  // The next step whose beads are read below (a series row, a sample, a snapshot, a frame, a
  // checkpoint, the last step): the steps up to it are fused (World::advanceSteps), and only the
  // diagnostics are read between them (the beads are then half a step ahead). A failed health
  // check or a stop ends them early.
  auto nextReadStep = [&](long k) {
    long next = totalSteps;
    for (const long every : {seriesSteps, sampleSteps, snapshotSteps, frameSteps, checkpointSteps})
      if (every > 0) next = std::min(next, (k / every + 1) * every);
    return request.afterSpinStep ? std::min(next, k + 1) : next;
  };
  auto printProgress = [&](long k, const StepDiagnostics& d) {
    const double wall = wallNow();
    if (!request.progress || (wall < nextProgress && k != totalSteps)) return wall;
    const double rate = (k - stepsAtStart) / std::max(wall - spinWallStart, 1e-9);
    const std::string line = format(
        "  t %7.2f / %.2f s  ETA %s  %.2f M particle-steps/s  KE %.2e J  pp/bead %.2f  "
        "lost %d",
        k * dt, spinTime, duration((totalSteps - k) / rate).c_str(),
        1e-6 * rate * static_cast<double>(beads), d.kineticEnergy,
        d.contactsPP / static_cast<double>(beads), d.beadsLost);
    if (tty)
      std::fprintf(stderr, "\r%s\033[K%s", line.c_str(), k == totalSteps ? "\n" : "");
    else
      std::fprintf(stderr, "%s\n", line.c_str());
    nextProgress = wall + (tty ? 0.5 : 30.0);
    return wall;
  };

  for (long& k = state.spinStep; k < totalSteps;) {
    HealthReport failure;
    bool stopped = false;
    world->advanceSteps(nextReadStep(k) - k, [&] {
      ++k;
      if (request.afterSpinStep) request.afterSpinStep(*world, k);  // (a batch of one step)
      if ((failure = health.check(*world))) return false;
      const StepDiagnostics& d = world->diagnostics();
      if (d.maxForcePP > state.fcMax) {
        state.fcMax = d.maxForcePP;
        state.fcMaxTime = world->time() - spinStart;
        state.fcMaxPoint = d.maxForcePPPoint;
      }
      state.fcMaxWall = std::max(state.fcMaxWall, d.maxForcePW);
      const double wall = printProgress(k, d);
      stopped = request.stopAfterWallSeconds > 0.0 && wall > request.stopAfterWallSeconds &&
                k < totalSteps;
      return !stopped;
    });
    if (failure) {
      series << timeseriesRow(*world, "spin");
      return numericalFailure(failure, "spinning");
    }
    if (stopped) {
      log(format("stopped at t = %.4f s on request (resume with --resume %s)", world->time(),
                 out.c_str()));
      return 3;
    }
    const StepDiagnostics& d = world->diagnostics();
    if (seriesSteps && k % seriesSteps == 0) series << timeseriesRow(*world, "spin");
    if (sampleSteps && k % sampleSteps == 0) {
      state.blocks.push_back({world->time() - spinStart,
                              d.contactsPP / static_cast<double>(std::max(1L, activeBeads(*world))),
                              centroidHeight(*world)});
      if (k > windowStartStep) {
        appendSample(samples, *world);
        ++state.windowSamples;
      }
    }
    if (snapshotSteps && k % snapshotSteps == 0) {
      const std::string name = snapshotName(state.snapshots++);
      writeVtu(work / name, *world);
      snapshots.emplace_back(world->time(), name);
    }
    if (frameSteps && k % frameSteps == 0)
      withRenderer("frames", [&](render::Renderer& r) {
        render::RenderOptions o;
        o.width = o.height = imageSize;
        render::renderToPng(r, sceneOf(*world, config, spinStart), o,
                            work / format("frames/front-photo_%05ld.png", k / frameSteps));
      });
    if ((checkpointSteps && k % checkpointSteps == 0) || k == totalSteps) {
      series.flush();
      samples.flush();
      state.timeseriesBytes = static_cast<std::uint64_t>(fs::file_size(work / "timeseries.csv"));
      state.samplesBytes = static_cast<std::uint64_t>(fs::file_size(work / "samples.bin"));
      const double wallSoFar = state.wallSecondsBefore;
      state.wallSecondsBefore = wallSoFar + wallNow();
      // The new one is written aside; then the last one becomes checkpoint.prev.bin (through a
      // hard link, so checkpoint.bin never goes missing) and the new one replaces it. Each step is
      // a rename: a kill at any moment leaves checkpoint.bin and its predecessor complete.
      const fs::path freshFile = work / "checkpoint.new.bin";
      writeFileAtomically(freshFile, [&](std::ostream& o) { writeCheckpoint(o, state, *world); });
      if (fs::exists(checkpointFile)) {
        const fs::path link = work / "checkpoint.prev.link";
        fs::remove(link);
        std::error_code linked;
        fs::create_hard_link(checkpointFile, link, linked);
        if (linked) fs::copy_file(checkpointFile, link);  // a file system without hard links
        fs::rename(link, previousFile);
      }
      fs::rename(freshFile, checkpointFile);
      state.wallSecondsBefore = wallSoFar;
    }
  }
  series.close();
  samples.close();

  // Responses.
  const StepDiagnostics& d = world->diagnostics();
  const double windowStart = spinTime - window;
  double contactSum = 0.0;
  long contactCount = 0;
  for (const auto& s : state.blocks)
    if (s.time > windowStart + 1e-12) contactSum += s.contactsPerBead, ++contactCount;
  const double contactsPerBead = contactCount ? contactSum / contactCount : std::nan("");
  const double steady = steadyStateTime(state.blocks, windowStart, spinTime);
  std::vector<std::string> warnings;
  if (!std::isfinite(steady))
    warnings.push_back("no steady state detected: the bed height or contact count still drifts");
  else if (steady > windowStart)
    warnings.push_back(
        format("the averaging window starts at %.2f s, before the steady state "
               "(%.2f s): lengthen run.time_s",
               windowStart, steady));
  DepartureAngleEstimator departure(world->disc()->spec());
  VelocityProfileEstimator profile(world->disc()->spec());
  RegimeFeatureEstimator regime(world->disc()->spec(), c.world.gravity);
  {
    const ParticleStore& p = world->particles();
    std::vector<double> radius(p.size());  // in bead-id order, as the samples
    for (std::size_t i = 0; i < p.size(); ++i)
      radius[static_cast<std::size_t>(p.id[i])] = p.radius[i];
    analyseSamples(work / "samples.bin", radius, departure, profile, regime);
  }
  const auto angle = departure.result();
  const auto prof = profile.result();
  const RegimeFeatures regimeFeatures = regime.result();
  const RegimeLabel regimeLabel = classifyRegime(regimeFeatures);
  const double wallTotal = state.wallSecondsBefore + wallNow();

  nlohmann::json j;
  j["beads"] = beads;
  j["fill_degree_percent"] = config.number("run.fill_degree_percent");
  j["inclination_deg"] = config.number("run.inclination_deg");
  j["speed_rpm"] = config.number("run.speed_rpm");
  j["rolling_model"] = config.text("run.rolling_model");
  j["solid_fraction"] = c.solidFraction;
  j["settle_time_s"] = state.settleTime;
  j["sim_time_s"] = spinTime;
  j["window_s"] = window;
  j["steady_state_time_s"] = numberOrNull(steady);
  j["contacts_per_bead"] = numberOrNull(contactsPerBead);
  j["coordination_number"] = numberOrNull(2.0 * contactsPerBead);
  j["fc_max_N"] = state.fcMax;
  j["fc_max_time_s"] = state.fcMaxTime;
  j["fc_max_position_m"] = {state.fcMaxPoint.x(), state.fcMaxPoint.y(), state.fcMaxPoint.z()};
  const Eigen::Vector3d fcPan = world->disc()->toPan(state.fcMaxPoint);
  j["fc_max_position_pan_m"] = {fcPan.x(), fcPan.y(), fcPan.z()};
  j["fc_max_wall_N"] = state.fcMaxWall;
  j["centrifuging"] = angle.centrifuging;
  j["departure_angle_deg"] = numberOrNull(angle.departureFromLowestDeg);
  j["departure_angle_from_horizontal_deg"] = numberOrNull(angle.departureFromHorizontalDeg);
  j["regime"] = regimeJson(regimeFeatures, regimeLabel);
  j["passive_layer_m"] = prof.found ? nlohmann::json(prof.passiveLayer_m) : nlohmann::json();
  j["active_layer_m"] = prof.found ? nlohmann::json(prof.activeLayer_m) : nlohmann::json();
  nlohmann::json points = nlohmann::json::array();
  for (const auto& p : prof.profile)
    points.push_back({{"distance_from_rim_m", p.distanceFromRim_m},
                      {"streamwise_velocity_mps", p.streamwiseVelocity_mps},
                      {"speed_mps", p.speed_mps}});
  j["velocity_profile"] = points;
  j["window_samples"] = state.windowSamples;
  j["beads_lost"] = d.beadsLost;
  j["non_finite"] = d.nonFinite;
  j["max_overlap_ratio"] = d.maxOverlapRatioEver;
  j["wall_time_s"] = wallTotal;
  j["threads"] = c.world.threads;
  j["particle_steps_per_s"] =
      static_cast<double>(beads) * static_cast<double>(d.step) / std::max(wallTotal, 1e-9);
  j["warnings"] = warnings;

  writeFileAtomically(work / "summary.json", [&](std::ostream& o) { o << j.dump(2) << "\n"; });
  writeFileAtomically(work / "velocity_profile.csv", [&](std::ostream& o) { prof.toCsv(o); });
  if (!snapshots.empty()) writePvd(work / "snapshots.pvd", snapshots);
  std::vector<std::string> pictures;
  if (config.flag("output.images")) {
    const auto imagesStart = Clock::now();
    withRenderer("images", [&](render::Renderer& r) {
      for (const auto& name :
           writeRunImages(r, sceneOf(*world, config, spinStart), work, imageSize))
        pictures.push_back(name);
    });
    try {
      for (const auto& name : writeRunPlots(work)) pictures.push_back(name);
    } catch (const std::exception& e) {
      log(std::string("warning: plots not written: ") + e.what());
    }
    std::string names;
    for (const auto& name : pictures) names += (names.empty() ? "" : ", ") + name;
    log(format("images and plots: %s (%.2f s)", names.empty() ? "none" : names.c_str(),
               std::chrono::duration<double>(Clock::now() - imagesStart).count()));
  }
  // Checkpoints first: a run killed from here on is complete (see the resume above); samples.bin
  // must outlive them, a resume from the last checkpoint reads it.
  fs::remove(checkpointFile);
  fs::remove(previousFile);
  fs::remove(work / "checkpoint.bad.bin");
  fs::remove(work / "checkpoint.new.bin");    // only after a kill between its renames
  fs::remove(work / "checkpoint.prev.link");  // (ditto)
  fs::remove(work / "samples.bin");

  log(format("contacts per bead %.3f (coordination number %.3f), steady state at %s s",
             contactsPerBead, 2 * contactsPerBead,
             std::isfinite(steady) ? format("%.2f", steady).c_str() : "-"));
  log(format("largest pp contact force %.4f N at t = %.3f s, largest wall force %.4f N",
             state.fcMax, state.fcMaxTime, state.fcMaxWall));
  if (angle.centrifuging)
    log("departure angle: none, the bed does not leave the rim (centrifuging)");
  else
    log(
        format("departure angle %.1f deg from the lowest point of the rim (%.1f deg from the "
               "horizontal)",
               angle.departureFromLowestDeg, angle.departureFromHorizontalDeg));
  log(format(
      "flow regime: %s (margin %.2f, runner-up %s): slip %.3f, rim coverage %.3f, free "
      "flight %.4f, surface angle %.1f +- %.1f deg, nonflatness %.4f",
      std::string(regimeName(regimeLabel.regime)).c_str(), regimeLabel.margin,
      std::string(regimeName(regimeLabel.runnerUp)).c_str(), regimeFeatures.slipRatio,
      regimeFeatures.rimCoverage, regimeFeatures.freeFlightFraction, regimeFeatures.surfaceAngleDeg,
      regimeFeatures.surfaceAngleStdDeg, regimeFeatures.surfaceNonflatness));
  if (prof.found)
    log(format("passive layer %.1f mm, active layer %.1f mm", 1e3 * prof.passiveLayer_m,
               1e3 * prof.activeLayer_m));
  log(format("beads lost %d, max overlap %.3f %% d, wall time %s, %.2f M particle-steps/s",
             d.beadsLost, 100 * d.maxOverlapRatioEver, duration(wallTotal).c_str(),
             1e-6 * j["particle_steps_per_s"].get<double>()));
  for (const auto& w : warnings) log("warning: " + w);
  if (d.beadsLost > 0 || d.nonFinite > 0) exitCode = 1;

  // Complete: the directory takes its final name.
  fs::rename(work, out);
  console << "results in " << out.string()
          << "/ (summary.json, timeseries.csv, velocity_profile.csv, "
          << "vtu/, case.toml, log.txt" << (pictures.empty() ? "" : ", images and plots")
          << (frameSteps ? ", frames/" : "") << ")\n";
  return exitCode;
}

}  // namespace discsim
