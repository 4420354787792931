// SPDX-License-Identifier: MIT
// Comparing two beds seen in images (a photograph and a simulation's render, or any two), in
// the disc-normalised frame of regimes/bed_mask.h: both masks are resampled to the unit disc
// with the lowest rim point down and the rotation counter-clockwise, so that a photo taken
// rotated, mirrored (cw) or at another scale is compared with the render point by point.
//
//   IoU = |A and B| / |A or B| over the canonical pixels inside the disc (rho <= 1), A and B
//         the bed masks (step 4 of bed_mask.h: the bed's components, flying beads excluded);
//         1 for identical beds, 0 for disjoint ones; NaN when both are empty.
//   departureDiffDeg = sim - photo departure from the lowest point (unit: deg; NaN when either
//         has none, e.g. a ring), surfaceDiffDeg = sim - photo surface angle (unit: deg),
//         wettedArcDiffDeg = sim - photo wetted arc (unit: deg);
//   regimeAgree = the two image labels are equal.
#pragma once

#include <opencv2/core.hpp>

#include "regimes/image_regime.h"

namespace discsim {

/// IoU of two canonical masks (CV_8U, non-zero = bed) within rho <= 1. Throws
/// std::invalid_argument for masks that are not canonical.
double maskIoU(const cv::Mat& a, const cv::Mat& b);

struct MaskComparison {
  double iou = 0.0;
  double departureDiffDeg = 0.0;  ///< (unit: deg)
  double surfaceDiffDeg = 0.0;    ///< (unit: deg)
  double wettedArcDiffDeg = 0.0;  ///< (unit: deg)
  bool regimeAgree = false;
};

MaskComparison compareClassifications(const ImageClassification& photo,
                                      const ImageClassification& sim);

}  // namespace discsim
