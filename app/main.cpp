// SPDX-License-Identifier: MIT
// discsim: DEM simulator of rotating disc (pan) granulators.
#include <CLI/CLI.hpp>
#include <iostream>
#include <stdexcept>

#include "contact_model/registry.h"
#include "disc_run.h"

int main(int argc, char** argv) {
  CLI::App app{"discsim - DEM simulator of rotating disc (pan) granulators"};
  app.require_subcommand(1);

  discsim::RunOptions run;
  CLI::App* runCmd = app.add_subcommand(
      "run", "Fill the pan, settle the bed with the pan at rest, spin it and print diagnostics");
  runCmd
      ->add_option("--fd", run.fillPercent,
                   "filling degree: bulk bed volume / pan volume, % (0, 50]")
      ->capture_default_str();
  runCmd
      ->add_option("--ai", run.inclinationDeg,
                   "inclination of the base to the horizontal, degrees (0, 90]")
      ->capture_default_str();
  runCmd->add_option("--rs", run.speedRpm, "rotational speed of the pan, rpm [0, 200]")
      ->capture_default_str();
  runCmd->add_option("--time", run.spinTime, "simulated time with the pan spinning, s")
      ->capture_default_str();
  runCmd
      ->add_option("--dt", run.timeStep,
                   "time step, s (checked against 20 % of the Rayleigh time "
                   "and 1/20 of the Hertz contact time)")
      ->capture_default_str();
  runCmd
      ->add_option("--phi", run.solidFraction,
                   "bulk solid fraction used to turn FD into a bead count")
      ->capture_default_str();
  runCmd->add_option("--report", run.reportEvery, "diagnostics interval, s of simulated time")
      ->capture_default_str();
  std::string models;
  for (const auto& m : discsim::rollingModels())
    models += std::string("\n  ") + m.keyword + ": " + m.description;
  runCmd->add_option("--rolling", run.rollingModel, "rolling friction model:" + models)
      ->capture_default_str();
  runCmd->add_option("--seed", run.seed, "seed of the insertion jitter")->capture_default_str();
  runCmd->add_flag("--force", run.forceTimeStep,
                   "run even if the time step fails the stability check");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    if (*runCmd) return discsim::runDisc(run, std::cout);
  } catch (const std::invalid_argument& e) {
    std::cerr << "discsim: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
