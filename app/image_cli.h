// SPDX-License-Identifier: MIT
// `discsim classify IMAGE` and `discsim compare`: the flow regime, departure angle, surface
// angle and wetted arc of a bed seen in a front-view image (a discsim render or a photograph
// of a pan or drum), and the comparison of a photograph with a simulation. The image analysis
// is regimes/image_regime.h; this file reads the files, resolves the options, writes the JSON
// and the figures (atomically: nothing half-written that looks complete).
//
// classify TARGET: when TARGET is a directory (a run directory) main.cpp hands it to the
// particle classifier (classifyRunDir); otherwise it is an image.
#pragma once

#include <CLI/CLI.hpp>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "regimes/image_regime.h"

namespace discsim {

/// What classify needs to know about an image beyond its pixels.
struct ImageInput {
  std::string path;
  std::optional<std::string> disc;  ///< "cx,cy,r" (pixels) or nullopt: detect
  double downDeg = 0.0;             ///< image direction of the lowest rim point (unit: deg)
  std::string rotation = "auto";    ///< "ccw", "cw" or "auto"
};

/// The result of classifying one image, with everything the JSON reports.
struct ImageReport {
  ImageClassification c;
  std::string rotationSource;  ///< "--rotation", "png metadata (RS >= 0: ccw)", "inferred ..."
  nlohmann::json metadata;     ///< discsim PNG text chunks (case, time), or null
  int width = 0, height = 0;   ///< (unit: pixels)
};

/// Loads and classifies an image; throws InputError / std::invalid_argument naming the file or
/// the option and the valid range (exit code 2).
ImageReport classifyImageFile(const ImageInput& input, const std::string& optionPrefix = "--");

/// The JSON of a classification (label, margin, features, angles, frame, thresholds).
nlohmann::json imageReportJson(const ImageReport& report);

class ImageCli {
 public:
  /// Adds `classify` and `compare` to `app`.
  explicit ImageCli(CLI::App& app);
  bool classifyParsed() const;
  bool compareParsed() const;
  /// TARGET of classify (after parse).
  const std::string& classifyTarget() const { return classify_.path; }
  /// --json and -o of classify (after parse), and the subcommand itself (for the run-directory
  /// options main adds).
  const std::string& classifyJson() const { return classifyJson_; }
  const std::string& classifyOut() const { return classifyOut_; }
  CLI::App* classifyApp() const { return classifyApp_; }
  /// Runs classify IMAGE or compare; returns the exit code. Throws InputError or
  /// std::invalid_argument on bad input.
  int run(std::ostream& out) const;

 private:
  int runClassify(std::ostream& out) const;
  int runCompare(std::ostream& out) const;

  CLI::App *classifyApp_ = nullptr, *compareApp_ = nullptr;
  ImageInput classify_;
  std::string classifyJson_, classifyOut_;
  ImageInput photo_, sim_;
  std::string compareOut_ = ".";
};

}  // namespace discsim
