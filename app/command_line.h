// SPDX-License-Identifier: MIT
// The command line's exit codes, shared by discsim (app/main.cpp) and the bench programs.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>

namespace discsim {

/// Parses argv into app. On --help or --version, CLI11 prints the text and this returns 0; on a
/// bad option or value it prints CLI11's message (naming the option and what it accepts) and
/// returns 2, discsim's exit code for bad input. Returns nothing when the program should go on.
std::optional<int> parseCommandLine(CLI::App& app, int argc, const char* const* argv);

}  // namespace discsim
