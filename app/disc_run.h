// SPDX-License-Identifier: MIT
// The command-line edge of a disc run: user units (%, degrees, rpm) -> SI DiscCase, and a run
// that prints its diagnostics.
#pragma once

#include <iosfwd>
#include <string>

#include "physics/disc_setup.h"

namespace discsim {

struct RunOptions {
  double fillPercent = 5.0;      ///< FD (unit: % of the pan volume)
  double inclinationDeg = 50.0;  ///< AI (unit: degrees)
  double speedRpm = 20.0;        ///< RS (unit: rpm)
  double spinTime = 2.0;         ///< simulated time with the pan spinning (unit: s)
  double timeStep = 4.0e-5;      ///< dt (unit: s)
  double solidFraction = 0.60;   ///< bulk solid fraction phi
  double reportEvery = 0.25;     ///< diagnostics interval (unit: s of simulated time)
  std::string rollingModel = "edem";
  bool forceTimeStep = false;
  unsigned seed = 1;
};

/// Checks ranges (throws std::invalid_argument naming the option and its valid range) and
/// converts to SI.
DiscCase toDiscCase(const RunOptions& options);

/// Fills, settles and spins the pan, printing diagnostics to `out`; returns 0 on a healthy run
/// (no NaN, no bead lost), 1 otherwise.
int runDisc(const RunOptions& options, std::ostream& out);

}  // namespace discsim
