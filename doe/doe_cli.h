// SPDX-License-Identifier: MIT
// `discsim doe ...`: the command line of designs of experiments (plan, run, status, slurm,
// collect, fit, report), added to the main CLI11 app.
#pragma once

#include <CLI/CLI.hpp>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace discsim::doe {

class DoeCli {
 public:
  /// Adds the `doe` subcommand and its subcommands to `app`.
  explicit DoeCli(CLI::App& app);
  /// Whether `doe` was on the command line (after app.parse).
  bool parsed() const;
  /// Runs the parsed subcommand; returns the exit code. Throws InputError on bad input.
  int run(std::ostream& out) const;

 private:
  CLI::App* doe_ = nullptr;
  CLI::App *plan_ = nullptr, *run_ = nullptr, *status_ = nullptr, *slurm_ = nullptr,
           *collect_ = nullptr, *fit_ = nullptr, *report_ = nullptr;
  std::string campaign_;
  // plan
  std::string design_, out_, caseFile_;
  std::vector<std::string> factors_, sets_;
  std::optional<double> alpha_, time_, window_;
  int centres_ = 1;
  bool half_ = false;
  std::vector<double> ais_ = {40.0, 50.0, 60.0};
  // run
  int jobs_ = 1;
  std::vector<std::string> only_;
  double statusInterval_ = 60.0;
  // slurm
  std::string timePerRun_, mem_ = "2G", partition_, nice_;
  double rate_ = 2.0e5;
  int cpus_ = 1, maxParallel_ = 0;
  bool submit_ = false;
  // fit
  std::string response_ = "contacts_per_bead", model_ = "quadratic";
  bool cubic_ = false, noElimination_ = false, allowMissing_ = false, noPlots_ = false;
  double level_ = 0.05;
  std::vector<std::string> reportFits_;
};

}  // namespace discsim::doe
