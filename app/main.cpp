// SPDX-License-Identifier: MIT
// discsim: DEM simulator of rotating disc (pan) granulators.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <stdexcept>

#include "case_file.h"
#include "case_options.h"
#include "command_line.h"
#include "contact_model/registry.h"
#include "disc_run.h"
#include "doe/doe_cli.h"
#include "doe/regime_map.h"
#include "image_cli.h"
#include "liggghts_export.h"
#include "physics/calibration.h"
#include "regime_run.h"
#include "render_outputs.h"

namespace {

using discsim::CaseConfig;
using discsim::CaseOptions;
using discsim::InputError;

std::string timestamp() {
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", std::localtime(&now));
  return buf;
}

/// An output file must go into a directory that exists (checked before any work is done).
void requireOutputDir(const std::string& file, const char* option) {
  const std::filesystem::path parent = std::filesystem::path(file).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent))
    throw InputError(std::string(option) + " " + file + ": directory " + parent.string() +
                     " does not exist");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "discsim - DEM simulator of rotating disc (pan) granulators (Hertz-Mindlin with "
      "rolling friction; Bullet broadphase)"};
  app.require_subcommand(1);

  // run
  CaseOptions runCase;
  std::string out, resume;
  bool quiet = false;
  CLI::App* run = app.add_subcommand("run", "Fill, settle and spin the pan; write results to OUT");
  runCase.add(run, true);
  run->add_option("--out", out, "output directory (default runs/<timestamp>)");
  run->add_option("--resume", resume, "continue the unfinished run OUT from its checkpoint");
  run->add_flag("--no-progress", quiet, "no live progress line on stderr");
  int threads = 0;
  run->add_option("--threads", threads,
                  "worker threads (results are bit-identical for any count); default "
                  "$DISCSIM_THREADS or all cores")
      ->check(CLI::Range(1, 256));
  bool noImages = false;
  std::optional<double> frames;
  std::optional<long> imageSize;
  run->add_flag("--no-images", noImages,
                "no images and plots of the last state (output.images = false)");
  run->add_option("--frames", frames,
                  "also write a front photo-view frame every DT s of spinning into OUT/frames/ "
                  "(output.frame_interval_s)");
  run->add_option("--image-size", imageSize, "image and frame size, px (output.image_size_px)");
  run->footer(
      "\n" + discsim::caseKeyHelp() +
      "\nExamples:\n  discsim run\n  discsim run assets/cases/study-centre.toml --rs 30 --time 30 "
      "--out runs/centre-30rpm\n  discsim run --resume runs/centre-30rpm\n"
      "\nExit codes:\n"
      "  0  complete and healthy: OUT/ holds summary.json and the rest\n"
      "  1  complete, but beads were lost over the lip (or an unexpected failure)\n"
      "  2  bad input; or --resume found no good checkpoint (each refused file is named with what\n"
      "     is wrong; a bad checkpoint.bin falls back to checkpoint.prev.bin by itself)\n"
      "  4  numerical failure: NaN, a bead escaping through the base or rim, kinetic energy above\n"
      "     its physical bound or an overlap above 20 % d stopped the run at once; the diagnostic\n"
      "     (bead, position, velocity, contact, time step against its limits) is in\n"
      "     OUT.partial/log.txt and on stderr, and OUT.partial has no summary.json\n");

  // calibrate
  CaseOptions calCase;
  std::string experiment = "drop", pair = "pw";
  double height = -1.0;
  CLI::App* cal = app.add_subcommand(
      "calibrate", "Virtual versions of the study's parameter measurements on a material pair");
  cal->add_option("experiment", experiment,
                  "drop (restitution from a 50 mm drop), incline (static friction from a slowly "
                  "tilted plate), roll (rolling friction h0/D_r from a launching ramp)")
      ->check(CLI::IsMember({"drop", "incline", "roll"}))
      ->required();
  cal->add_option("--pair", pair, "pw: bead on the pan's steel; pp: bead on glass")
      ->check(CLI::IsMember({"pp", "pw"}))
      ->capture_default_str();
  cal->add_option("--height", height,
                  "drop height (default 0.05 m) or ramp release height h0 "
                  "(default 0.01 m), m");
  calCase.add(cal, false);
  cal->add_option("--case", calCase.file, "case file whose materials to use");

  // export liggghts
  CaseOptions exportCase;
  std::string exportOut = "liggghts-case";
  CLI::App* exp = app.add_subcommand("export", "Write a case for another DEM code");
  CLI::App* lig =
      exp->add_subcommand("liggghts", "LIGGGHTS 3.8 input deck + STL pan (rolling model cdt)");
  exp->require_subcommand(1);
  exportCase.add(lig, true);
  lig->add_option("--out", exportOut, "directory to write in.discsim and pan.stl into")
      ->capture_default_str();
  discsim::LiggghtsExportOptions exportOptions;
  lig->add_option("--settle", exportOptions.settleTime,
                  "settling time with the pan at rest, s (default run.settle_max_s; "
                  "bench/compare-liggghts passes discsim's own settling time)")
      ->check(CLI::Range(0.0, 100.0));
  lig->add_flag("--surface-velocity", exportOptions.surfaceVelocity,
                "spin the pan as a surface velocity instead of moving the mesh");

  // render
  std::string renderRun, renderOut, renderView = "front", renderColor = "photo";
  std::optional<double> renderTime;
  int renderSize = 1024;
  double renderFov = 20.0, renderDistance = 0.0, renderSpeedMax = 0.0;
  CLI::App* rnd = app.add_subcommand("render", "Render an image of a finished run's state");
  rnd->add_option("run", renderRun, "run directory (OUT of discsim run)")->required();
  rnd->add_option("-o,--output", renderOut, "PNG file to write")->required();
  rnd->add_option("--time", renderTime,
                  "time since spinning started, s: the nearest VTU snapshot (default: the last)");
  rnd->add_option("--view", renderView,
                  "front (the lab photo view along the pan axis), side (showing the tilt, near "
                  "half cut away) or oblique")
      ->check(CLI::IsMember({"front", "side", "oblique"}))
      ->capture_default_str();
  rnd->add_option("--color", renderColor,
                  "photo (glass beads on steel), speed (|v| with a colour bar), layer "
                  "(active/passive) or contacts (contacts per bead)")
      ->check(CLI::IsMember({"photo", "speed", "layer", "contacts"}))
      ->capture_default_str();
  rnd->add_option("--size", renderSize, "image width and height, px (16..8192)")
      ->capture_default_str();
  rnd->add_option("--fov", renderFov, "vertical field of view, degrees (1..150)")
      ->capture_default_str();
  rnd->add_option("--distance", renderDistance,
                  "camera distance to the pan, m (0 = the pan fills the frame)")
      ->capture_default_str();
  rnd->add_option("--speed-max", renderSpeedMax,
                  "top of the speed colour scale, m/s (0 = automatic: the 99th percentile, "
                  "rounded up)")
      ->capture_default_str();
  rnd->footer(
      "\nThe PNG stores the case (discsim.case, FD, AI, RS) and the time (discsim.time_s) as "
      "text chunks.\nExample:\n  discsim render runs/centre-30rpm --view oblique --color speed "
      "-o oblique.png\n");

  // plot
  std::string plotRun;
  CLI::App* plt = app.add_subcommand(
      "plot", "Write a run's plots: velocity_profile.png and timeseries.png in the run directory");
  plt->add_option("run", plotRun, "run directory (OUT of discsim run)")->required();

  // sheet
  std::vector<std::string> sheetRuns;
  std::string sheetOut, sheetColor = "photo";
  int sheetTile = 400;
  CLI::App* sht = app.add_subcommand(
      "sheet",
      "A labelled grid of front views like the study's figures: a row per inclination, speeds "
      "side by side, the departure angle (and regime, when known) under each");
  sht->add_option("runs", sheetRuns, "run directories")->required();
  sht->add_option("-o,--output", sheetOut, "PNG file to write")->required();
  sht->add_option("--color", sheetColor, "photo, speed, layer or contacts")
      ->check(CLI::IsMember({"photo", "speed", "layer", "contacts"}))
      ->capture_default_str();
  sht->add_option("--tile", sheetTile, "tile size, px (32..4096)")->capture_default_str();

  // regime-map
  discsim::RegimeMapOptions mapOptions;
  std::vector<std::string> mapRuns;
  std::string mapOut;
  CLI::App* rmap = app.add_subcommand(
      "regime-map",
      "Run (or resume, or collect) a sweep over speed (and inclination, fill) and draw the flow "
      "regime map with the departure angle and the Froude-number lines");
  rmap->add_option("out", mapOut, "directory of the sweep and its map (a doe campaign)")
      ->required();
  rmap->add_option("--rs", mapOptions.speeds_rpm, "rotational speeds, rpm (e.g. 5,10,20,40)")
      ->delimiter(',');
  rmap->add_option("--ai", mapOptions.inclinations_deg,
                   "inclinations, degrees (default: the case's)")
      ->delimiter(',');
  rmap->add_option("--fd", mapOptions.fills_percent, "filling degrees, % (default: the case's)")
      ->delimiter(',');
  rmap->add_option("--case", mapOptions.caseFile,
                   "base case file (default: the study's centre point)");
  rmap->add_option("--set", mapOptions.sets, "set any case key of the base case (repeatable)");
  rmap->add_option("--time", mapOptions.time_s, "spinning time per run, s")->capture_default_str();
  rmap->add_option("--window", mapOptions.window_s, "averaging window per run, s")
      ->capture_default_str();
  rmap->add_option("-j,--jobs", mapOptions.jobs, "runs at the same time")->capture_default_str();
  rmap->add_flag("--from-snapshots", mapOptions.fromSnapshots,
                 "classify each run from its VTU snapshots (as classify --from-snapshots)");
  rmap->add_option("--runs", mapRuns,
                   "instead of running a sweep: map these finished run directories");
  rmap->footer(
      "\nWrites OUT/regime-map.png (regime per point in the RS-AI plane, one image per FD, the "
      "departure angle under each point, the lines Fr = omega^2 R / (g sin AI) = 1e-3, 1e-2, 0.1 "
      "and 1), OUT/departure-angle.png, OUT/regime-map.csv and OUT/regime-map.json. Runs are "
      "children `discsim run` of a campaign in OUT (see discsim doe): running it again resumes.\n"
      "Example:\n  discsim regime-map maps/fd5-ai50 --rs 5,10,20,30,40,50,60 --ai 50 --fd 5 -j "
      "2\n");

  // doe: designs of experiments (doe/doe_cli.cpp)
  discsim::doe::DoeCli doeCli(app);

  // classify, compare: flow regimes from images (app/image_cli.cpp); classify RUN_DIR below
  discsim::ImageCli imageCli(app);
  bool classifySnapshots = false;
  imageCli.classifyApp()->add_flag(
      "--from-snapshots", classifySnapshots,
      "RUN_DIR only: recompute the features from the VTU snapshots in the averaging window "
      "instead of taking summary.json's (needs output.snapshot_interval_s <= the window / 2)");
  {
    const discsim::RegimeThresholds t;
    char footer[1400];
    std::snprintf(
        footer, sizeof footer,
        "\nRUN_DIR: the particle classifier. The rules, first that holds "
        "(regimes/regime_classifier.h; thresholds from runs, "
        "regimes/README.md):\n"
        "  centrifuging  rim_coverage >= %g (fraction of the rim covered by beads turning with "
        "the wall)\n"
        "  slipping      slip_ratio >= %g (1 - rim beads' speed along the wall / wall speed)\n"
        "  cataracting   free_flight_fraction >= %g (beads touching nothing, clear of the walls, "
        "ballistic)\n"
        "  cascading     surface_nonflatness >= %g (RMS of the free surface about a line / R)\n"
        "  slumping      surface_angle_std_deg >= %g (the surface angle swinging in time)\n"
        "  rolling       otherwise.\n"
        "margin = the smallest |ln(feature / threshold)| of the rules tested: how far the label "
        "is from flipping (to runner_up).\n",
        t.centrifugingCoverage, t.slippingSlip, t.cataractingFreeFlight, t.cascadingNonflatness,
        t.slumpingAngleStd);
    imageCli.classifyApp()->footer(std::string(footer) + imageCli.classifyApp()->get_footer());
  }

  if (const auto code = discsim::parseCommandLine(app, argc, argv)) return *code;
  try {
    if (doeCli.parsed()) return doeCli.run(std::cout);
    if (imageCli.classifyParsed() && std::filesystem::is_directory(imageCli.classifyTarget())) {
      if (!imageCli.classifyOut().empty())
        throw InputError("classify RUN_DIR: -o is for images; use --json FILE");
      if (!imageCli.classifyJson().empty()) requireOutputDir(imageCli.classifyJson(), "--json");
      return discsim::classifyRunDir(imageCli.classifyTarget(), std::cout, classifySnapshots,
                                     imageCli.classifyJson());
    }
    if (imageCli.classifyParsed() && classifySnapshots)
      throw InputError("--from-snapshots: only for a run directory");
    if (imageCli.classifyParsed() || imageCli.compareParsed()) return imageCli.run(std::cout);
    if (*run) {
      discsim::RunRequest request;
      request.progress = !quiet;
      request.threads = threads;
      if (!resume.empty()) {
        request.resume = true;
        request.out = resume;
      } else {
        request.config = runCase.resolve();
        if (noImages) request.config.set("output.images", discsim::CaseValue(false));
        if (frames) request.config.set("output.frame_interval_s", discsim::CaseValue(*frames));
        if (imageSize) request.config.set("output.image_size_px", discsim::CaseValue(*imageSize));
        request.out =
            out.empty() ? std::filesystem::path("runs") / timestamp() : std::filesystem::path(out);
      }
      return discsim::runCase(request, std::cout);
    }
    if (*cal) {
      const CaseConfig config = calCase.resolve();
      const discsim::DiscCase c = config.toDiscCase();
      discsim::CalibrationSettings s;
      s.particleParticle = pair == "pp";
      s.timeStep = c.world.timeStep;
      s.rollingModel = c.world.rollingModel;
      s.beadRadius = 0.5 * c.beadDiameter;
      const discsim::InteractionParams& in =
          s.particleParticle ? c.materials.particleParticle : c.materials.particleWall;
      const char* target = !s.particleParticle    ? "a stainless steel plate"
                           : experiment == "drop" ? "a fixed glass bead"
                                                  : "a glass plate";
      if (experiment == "drop") {
        const double h = height > 0 ? height : 0.05;
        const auto r = discsim::dropTest(c.materials, s, h);
        std::printf(
            "drop test, bead dropped %.3g m onto %s: V0 %.4f m/s, V1 %.4f m/s\n"
            "  recovered e = V1/V0 = %.4f   input e_%s = %.4f   (%+.2f %%)\n",
            h, target, r.impactSpeed, r.reboundSpeed, r.restitution, pair.c_str(), in.restitution,
            100 * (r.restitution / in.restitution - 1));
      } else if (experiment == "incline") {
        const auto r = discsim::inclineTest(c.materials, s);
        std::printf(
            "incline test, rotation-blocked bead on %s tilted at 0.05 rad/s: slides at %.3f deg\n"
            "  recovered mu_s = tan(phi) = %.4f   input mu_s_%s = %.4f   (%+.2f %%)\n",
            target, r.slideAngle * 180 / M_PI, r.staticFriction, pair.c_str(), in.staticFriction,
            100 * (r.staticFriction / in.staticFriction - 1));
      } else {
        const double h = height > 0 ? height : 0.01;
        const auto r = discsim::rollTest(c.materials, s, h);
        std::printf(
            "rolling test, bead released at h0 = %.4g m on a 5 deg ramp onto %s: stops after "
            "D_r = %.4f m (horizontal, from release) in %.2f s\n"
            "  recovered mu_R = h0/D_r = %.5f   input mu_R_%s = %.5f   (%+.2f %%)\n",
            r.releaseHeight, target, r.distance, r.time, r.rollingFriction, pair.c_str(),
            in.rollingFriction, 100 * (r.rollingFriction / in.rollingFriction - 1));
      }
      return 0;
    }
    if (*rnd) {
      discsim::render::RenderOptions options;
      options.camera.view = discsim::render::parseView(renderView);
      options.camera.fovDeg = renderFov;
      options.camera.distance = renderDistance;
      options.coloring = discsim::render::parseColoring(renderColor);
      options.width = options.height = renderSize;
      options.speedMax = renderSpeedMax;
      discsim::render::validate(options);
      requireOutputDir(renderOut, "-o");
      const discsim::render::Scene scene = discsim::sceneOfRun(renderRun, renderTime);
      discsim::render::makeCamera(scene.pan, options.camera, options.width, options.height);
      discsim::render::Renderer renderer;
      discsim::render::renderToPng(renderer, scene, options, renderOut);
      std::printf("wrote %s (%s view, %s, t = %.3f s, %zu beads)\n", renderOut.c_str(),
                  renderView.c_str(), renderColor.c_str(), scene.time, scene.size());
      return 0;
    }
    if (*plt) {
      for (const auto& name : discsim::writeRunPlots(plotRun))
        std::printf("wrote %s\n", (std::filesystem::path(plotRun) / name).c_str());
      return 0;
    }
    if (*sht) {
      requireOutputDir(sheetOut, "-o");
      std::vector<std::filesystem::path> runs(sheetRuns.begin(), sheetRuns.end());
      discsim::writeSheet(runs, sheetOut, discsim::render::parseColoring(sheetColor), sheetTile);
      std::printf("wrote %s (%zu runs)\n", sheetOut.c_str(), runs.size());
      return 0;
    }
    if (*rmap) {
      if (mapOptions.jobs < 1 || mapOptions.jobs > 256)
        throw InputError("--jobs " + std::to_string(mapOptions.jobs) + ": valid 1..256");
      if (!(mapOptions.time_s > 0) || !(mapOptions.window_s > 0) ||
          mapOptions.window_s > mapOptions.time_s)
        throw InputError("--time and --window: need 0 < window <= time (s)");
      for (double rs : mapOptions.speeds_rpm)
        if (!(rs >= 0 && rs <= 1000))
          throw InputError("--rs " + std::to_string(rs) + ": valid 0..1000 rpm");
      mapOptions.out = mapOut;
      mapOptions.runs.assign(mapRuns.begin(), mapRuns.end());
      if (mapOptions.runs.empty() && mapOptions.speeds_rpm.empty() &&
          !std::filesystem::exists(mapOptions.out / "campaign.json"))
        throw InputError(
            "regime-map: give --rs speeds (or --runs finished runs, or an existing "
            "map directory to resume)");
      return discsim::regimeMap(mapOptions, std::cout);
    }
    if (*lig) {
      const CaseConfig config = exportCase.resolve();
      discsim::exportLiggghts(config.toDiscCase(), config.number("run.time_s"), exportOut,
                              exportOptions);
      std::cout << "wrote " << exportOut << "/in.discsim and " << exportOut << "/pan.stl\n";
      return 0;
    }
  } catch (const InputError& e) {
    std::cerr << "discsim: error: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "discsim: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "discsim: failed: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
