// SPDX-License-Identifier: MIT
// The command-line options that set case keys (--fd, --ai, ..., --set key=value), shared by the
// subcommands of discsim (app/main.cpp) and the CLI fuzz target (fuzz/fuzz_cli_values.cpp).
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "case_file.h"

namespace discsim {

struct CaseOptions {
  std::string file;
  std::vector<std::string> sets;
  std::optional<double> fd, ai, rs, time, window, dt;
  std::optional<long> seed;
  std::optional<std::string> rolling;
  bool force = false;

  /// Registers the options on `app` (with the positional case file if `withFile`).
  void add(CLI::App* app, bool withFile);
  /// The case file (if any) with the options over it, validated; throws InputError.
  CaseConfig resolve() const;
};

}  // namespace discsim
