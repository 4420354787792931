// SPDX-License-Identifier: MIT
// Hand-made bead arrangements for the regimes/ estimators, placed in the pan frame of a tilted pan
// (so the world <-> pan transform is exercised) and handed over as world-frame arrays.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "physics/disc_geometry.h"
#include "regimes/bed_snapshot.h"

namespace discsim::testutil {

inline constexpr double kDiameter = 6.35e-3;  // the study's glass beads
inline constexpr double kRadius = 0.5 * kDiameter;
inline constexpr double kPanRadius = 0.175;
inline constexpr double kDeg = std::numbers::pi / 180.0;

/// The study's pan at 50 deg, off the world origin, spinning at omega (rad/s).
inline DiscSpec tiltedPan(double omega) {
  DiscSpec spec;
  spec.radius = kPanRadius;
  spec.depth = 0.20;
  spec.inclination = 50.0 * kDeg;
  spec.angularSpeed = omega;
  spec.origin = Eigen::Vector3d(0.02, -0.03, 0.05);
  return spec;
}

/// Owns the arrays a BedSnapshot views.
struct Beads {
  std::vector<Eigen::Vector3d> position, velocity;
  std::vector<double> radius;
  std::vector<std::uint8_t> lost;

  void add(const Eigen::Vector3d& x, const Eigen::Vector3d& v = Eigen::Vector3d::Zero(),
           bool isLost = false, double r = kRadius) {
    position.push_back(x);
    velocity.push_back(v);
    radius.push_back(r);
    lost.push_back(isLost ? 1 : 0);
  }
  BedSnapshot snapshot() const { return BedSnapshot{position, velocity, radius, lost}; }
};

/// World point of pan-frame polar angle phi (deg, from the lowest rim point, + towards +e1),
/// distance rho from the axis and height z above the base.
inline Eigen::Vector3d atPolar(const DiscGeometry& g, double phiDeg, double rho, double z) {
  const double phi = phiDeg * kDeg;
  return g.toWorld(Eigen::Vector3d(rho * std::sin(phi), -rho * std::cos(phi), z));
}

}  // namespace discsim::testutil
