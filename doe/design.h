// SPDX-License-Identifier: MIT
// Designs of experiments: factors with their coding, runs in coded and natural values, and the
// planners (central composite, fractional central composite, full factorial) with the study's
// designs (rotating-disc-study.md §5) as named presets.
//
// Coding: x = (value - centre) / step. A factor may carry a level table (coded -> natural) when
// the study tabulates rounded natural values (Design B's axial 0.59 % = 5 - 1.47 * 3, its AI
// 35.29 deg = 50 - 1.471 * 10); the table is then the truth for the natural values and the
// nominal coded level (+-1.47, +-1.78) the truth for the fit, exactly as the study reports them.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace discsim::doe {

struct Factor {
  std::string name;  ///< short name used in equations: "FD", "e_pp"
  std::string key;   ///< the case key it sets: "run.fill_degree_percent"
  std::string unit;  ///< unit of the natural values at the CLI edge: "%", "deg", "rpm", ""
  double centre = 0.0, step = 1.0;  ///< x = (value - centre) / step
  /// Optional tabulated levels (coded, natural); coded values not in it use the linear coding.
  std::vector<std::pair<double, double>> levels;

  double natural(double coded) const;
  double coded(double natural) const;
};

struct Run {
  std::string name;             ///< "run-01"
  std::string group;            ///< "" or a block of the design run at other fixed settings
  std::string kind;             ///< "factorial", "axial", "centre"
  std::vector<double> coded;    ///< one per factor
  std::vector<double> natural;  ///< one per factor, in the factor's unit
  std::vector<std::pair<std::string, double>> fixed;  ///< extra case keys of the run's group
};

struct Design {
  std::string id;           ///< "operating-ccd", "ccd", ...
  std::string description;  ///< one line
  std::string notes;        ///< generator, alpha, coding: what the design table needs beside it
  std::vector<Factor> factors;
  std::vector<Run> runs;
  bool cubicTerms = false;  ///< the fit may keep cubic terms (3-level factorials)
};

/// Full 2^k factorial points (coded +-1); the first factor varies slowest (the presets' order).
std::vector<std::vector<double>> twoLevelFactorial(int k);
/// 2^(k-1) half fraction: a full 2^(k-1) factorial in the first k-1 factors, the last factor set
/// by the generator x_k = x_1 x_2 ... x_(k-1) (defining relation I = x_1 ... x_k, resolution k).
std::vector<std::vector<double>> halfFraction(int k);

/// Central composite design: the given cube points (coded +-1), then 2k axial points at +-alpha
/// (factor by factor, minus first), then `centres` centre points.
Design centralComposite(std::vector<Factor> factors, const std::vector<std::vector<double>>& cube,
                        double alpha, int centres);
/// Full factorial over each factor's level list (natural values); the first factor varies
/// slowest. Coded values follow each factor's coding.
Design fullFactorial(std::vector<Factor> factors,
                     const std::vector<std::vector<double>>& naturalLevels);

/// The study's designs: "dem-ccd" (Design A, 45 runs per AI in `ais`), "operating-ccd" (Design
/// B, 15 runs), "force-3k" (Design C, 27 runs), "profiles" (the velocity-profile set, 12 runs).
Design studyDesign(const std::string& id, const std::vector<double>& ais = {40.0, 50.0, 60.0});
/// Names of the study designs with one line each, for --help.
std::vector<std::pair<std::string, std::string>> studyDesigns();

/// Rotatable alpha of a CCD with `cubePoints` cube points: cubePoints^(1/4).
double rotatableAlpha(int cubePoints);

}  // namespace discsim::doe
