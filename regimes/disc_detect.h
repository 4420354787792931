// SPDX-License-Identifier: MIT
// Finding the pan in a front-view image: its outline and the circle of its base (the disc the
// bed lies on), for renders and photographs.
//
// Pixel coordinates are OpenCV's: x to the right, y down, pixel (i, j) centred at (i, j).
//
// Method, exactly:
//  1. Grey image, reduced (INTER_AREA) so that its longer side is at most 512 px, Gaussian blur
//     sigma 1.5 px (of the reduced image).
//  2. cv::HoughCircles (HOUGH_GRADIENT, Canny high threshold 120, one circle: minDist = the
//     image side; radius in [0.2, 0.75] of the shorter/longer side) with accumulator thresholds
//     40, 25, 15 in turn until one circle is found: its centre c0 and radius r0. None -> error.
//  3. Radial edge profile: 360 rays from c0, the grey level sampled every pixel (bilinear) for
//     r in [0.4 r0, 1.3 r0] (cut at the image border), the edge strength |dI/dr| by central
//     differences; S(r) = the median over the rays of |dI/dr| at r (the median ignores the
//     minority of rays crossed by the bed or the caption).
//  4. The outline: the largest r at which S has a local maximum of at least 0.5 max S, refined
//     (step 5). The profile of step 3 is taken again about the refined outline's centre (r in
//     [0.4, 1.05] x its radius); the disc: the highest local maximum of S in [0.5, 0.97] x the
//     outline's radius, taken when it is at least 0.2 x S at the outline (a pan whose rim wall
//     shows as an annulus: the base's edge), otherwise the outline itself is the disc (a flat
//     disc, a drum's end wall).
//  5. Refinement of a circle: on every ray, the position of the largest |dI/dr| within +-3 % of
//     the radius; an algebraic least-squares circle fit (Kasa) of these points, then refitted
//     twice without the points farther than max(1 px, 2.5 x the median residual).
//  6. Support: the fraction of rays whose edge point lies within max(2 px, 1.5 %) of the fitted
//     disc. Below kMinSupport -> error (no circle that enough of the rim supports: not a pan's
//     front view). The bed may hide the base's edge over up to half the rim, and blur widens
//     it; 0.3 still refuses images without a circular edge.
// Errors are std::invalid_argument with a message saying what was not found and suggesting
// --disc cx,cy,r.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace discsim {

inline constexpr double kMinSupport = 0.3;

struct DiscCircle {
  double cx = 0.0, cy = 0.0;  ///< centre (unit: pixels)
  double r = 0.0;             ///< radius (unit: pixels)
};

struct DiscDetection {
  DiscCircle disc;         ///< the base's edge: the circle the bed is measured against
  DiscCircle outline;      ///< the pan's outer outline (the lip in discsim's renders)
  bool innerEdge = false;  ///< disc found inside the outline (false: disc = outline)
  double support = 0.0;    ///< step 6: fraction of rays supporting the disc (0..1)
};

/// Steps 1-6 on an 8-bit BGR image. Throws std::invalid_argument ("no disc found ...").
DiscDetection detectDisc(const cv::Mat& bgr);

/// Parses "cx,cy,r" (pixels, r > 0, finite). Throws std::invalid_argument naming `option`.
DiscCircle parseDiscCircle(const std::string& text, const std::string& option);

}  // namespace discsim
