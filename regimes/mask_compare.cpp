// SPDX-License-Identifier: MIT
#include "regimes/mask_compare.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace discsim {

double maskIoU(const cv::Mat& a, const cv::Mat& b) {
  for (const cv::Mat* m : {&a, &b})
    if (m->rows != kCanonicalSize || m->cols != kCanonicalSize || m->type() != CV_8U)
      throw std::invalid_argument("maskIoU: canonical CV_8U masks expected");
  const cv::Mat disc = discMask();
  const cv::Mat A = (a != 0) & disc, B = (b != 0) & disc;
  const int both = cv::countNonZero(A & B), either = cv::countNonZero(A | B);
  return either > 0 ? static_cast<double>(both) / either : std::numeric_limits<double>::quiet_NaN();
}

MaskComparison compareClassifications(const ImageClassification& photo,
                                      const ImageClassification& sim) {
  MaskComparison c;
  c.iou = maskIoU(photo.segmentation.bed, sim.segmentation.bed);
  const ImageAngles &p = photo.regime.angles, &s = sim.regime.angles;
  c.departureDiffDeg = s.departureFromLowestDeg - p.departureFromLowestDeg;
  c.surfaceDiffDeg = s.surfaceAngleDeg - p.surfaceAngleDeg;
  c.wettedArcDiffDeg = s.wettedArcDeg - p.wettedArcDeg;
  c.regimeAgree = photo.regime.label == sim.regime.label;
  return c;
}

}  // namespace discsim
