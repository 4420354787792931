// SPDX-License-Identifier: MIT
// Steady-state detection of a disc run from its response samples.
#pragma once

#include <vector>

namespace discsim {

/// One response sample of the spinning phase (every output.sample_interval_s).
struct BlockSample {
  double time;             ///< since the pan started (unit: s)
  double contactsPerBead;  ///< pp contacts / beads
  double centroidHeight;   ///< world z of the bed's centroid above the base centre (unit: m)
};

/// Blocks of total / 10 (at most 1 s) from the start of spinning; the bed is steady from the
/// earliest block after which every block's mean contacts per bead and mean centroid height stay
/// within 3 standard deviations of the block means of the averaging window (residuals about
/// a straight-line fit; floors: 1 % of the contacts, 0.2 mm) of their window means - i.e.
/// indistinguishable from the window's own block-to-block fluctuation. Returns that block's start
/// time (s); NaN when the window itself trends (fitted change over the window above the same
/// tolerance) or even the last block fails. windowStart and total are times since the start of
/// spinning (s).
double steadyStateTime(const std::vector<BlockSample>& samples, double windowStart, double total);

}  // namespace discsim
