// SPDX-License-Identifier: MIT
#include "steady_state.h"

#include <algorithm>
#include <cmath>

namespace discsim {

double steadyStateTime(const std::vector<BlockSample>& samples, double windowStart, double total) {
  if (samples.empty() || !(total > 0.0)) return std::nan("");
  const double block = std::min(1.0, total / 10.0);
  const int blocks = static_cast<int>(std::ceil(total / block - 1e-9));
  std::vector<double> sumC(blocks, 0.0), sumZ(blocks, 0.0);
  std::vector<long> count(blocks, 0);
  for (const auto& s : samples) {
    const int b = std::clamp(static_cast<int>((s.time - 1e-12) / block), 0, blocks - 1);
    sumC[b] += s.contactsPerBead, sumZ[b] += s.centroidHeight, ++count[b];
  }
  auto inWindow = [&](int b) { return count[b] > 0 && b * block >= windowStart - 1e-9; };
  double refC = 0.0, refZ = 0.0;
  int nWindow = 0;
  for (int b = 0; b < blocks; ++b)
    if (inWindow(b)) refC += sumC[b] / count[b], refZ += sumZ[b] / count[b], ++nWindow;
  if (nWindow == 0) return std::nan("");
  refC /= nWindow;
  refZ /= nWindow;
  // Block-to-block spread: residual standard deviation about a straight-line fit over the window
  // (a slow trend does not inflate it), and the trend itself: a window whose fitted change over
  // its length exceeds the tolerance below is not steady.
  std::vector<int> window;
  for (int b = 0; b < blocks; ++b)
    if (inWindow(b)) window.push_back(b);
  double sdC = 0.0, sdZ = 0.0, changeC = 0.0, changeZ = 0.0;
  if (window.size() >= 3) {
    double tMean = 0.0;
    for (int b : window) tMean += b;
    tMean /= static_cast<double>(window.size());
    double sxx = 0.0, sxc = 0.0, sxz = 0.0;
    for (int b : window) {
      sxx += (b - tMean) * (b - tMean);
      sxc += (b - tMean) * (sumC[b] / count[b] - refC);
      sxz += (b - tMean) * (sumZ[b] / count[b] - refZ);
    }
    const double slopeC = sxc / sxx, slopeZ = sxz / sxx;
    double rC = 0.0, rZ = 0.0;
    for (int b : window) {
      rC += std::pow(sumC[b] / count[b] - refC - slopeC * (b - tMean), 2);
      rZ += std::pow(sumZ[b] / count[b] - refZ - slopeZ * (b - tMean), 2);
    }
    const double dof = static_cast<double>(window.size() - 2);
    sdC = std::sqrt(rC / dof);
    sdZ = std::sqrt(rZ / dof);
    const double span = static_cast<double>(window.back() - window.front());
    changeC = std::abs(slopeC * span);
    changeZ = std::abs(slopeZ * span);
  }
  const double tolC = std::max(3.0 * sdC, 0.01 * std::abs(refC));
  const double tolZ = std::max(3.0 * sdZ, 2.0e-4);
  if (changeC > tolC || changeZ > tolZ) return std::nan("");
  double steady = std::nan("");
  for (int b = blocks - 1; b >= 0; --b) {
    if (count[b] == 0) continue;
    const double c = sumC[b] / count[b], z = sumZ[b] / count[b];
    if (std::abs(c - refC) > tolC || std::abs(z - refZ) > tolZ) break;
    steady = b * block;
  }
  return steady;
}

}  // namespace discsim
