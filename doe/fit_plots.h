// SPDX-License-Identifier: MIT
// The fit's plots: the Pareto chart of standardised effects (|t| of the full model's terms, with
// the critical t of the elimination's level) and response-surface contours of the reduced model
// over pairs of factors (the others at their centre), with the design points. Their data are
// always written as CSV beside the images.
#pragma once

#include <filesystem>
#include <vector>

#include "analysis.h"

namespace discsim::doe {

/// Grid of the contour over factors i and j: nx = ny = `n` points spanning the design's coded
/// range of each, in natural values; z[jy * n + ix] is the reduced model's prediction.
struct ContourGrid {
  std::vector<double> x, y, z;
};
ContourGrid contourGrid(const Campaign& c, const CampaignFit& f, int i, int j, int n = 41);

/// Writes pareto.csv and contour-A-B.csv (and the PNGs when `png`) into f.dir; returns the PNGs.
std::vector<std::filesystem::path> writeFitPlots(const Campaign& c, const CampaignFit& f, bool png);

}  // namespace discsim::doe
