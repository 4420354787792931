// SPDX-License-Identifier: MIT
#include "command_line.h"

namespace discsim {

std::optional<int> parseCommandLine(CLI::App& app, int argc, const char* const* argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // app.exit prints the help or the error and gives CLI11's code: 0 for help, else an error.
    return app.exit(e) == 0 ? 0 : 2;
  }
  return std::nullopt;
}

}  // namespace discsim
