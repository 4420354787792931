// SPDX-License-Identifier: MIT
// What the renderer draws: the beads and the pan as plain data (SI units), built by the caller
// from a run's state. render/ never sees the simulator.
//
// Frames as in physics/disc_geometry.h: world z up; the pan's base centre at `origin`, its axis
// e3 = (0, -sin theta, cos theta) out of the base into the pan, e2 = (0, cos theta, sin theta)
// up the slope (the lowest rim point is origin - R e2), e1 = x.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <string>
#include <vector>

#include "render/png_io.h"

namespace discsim::render {

struct PanPose {
  double radius = 0.175;      ///< inner radius R of the pan (unit: m)
  double depth = 0.20;        ///< rim length L, base to lip (unit: m)
  double lipRadius = 1.0e-3;  ///< radius a of the rounded lip, half the rim thickness (unit: m)
  double inclination = 0.8726646259971648;  ///< theta, base to horizontal (unit: rad)
  double spinAngle = 0.0;     ///< angle turned about e3 since the start of spinning (unit: rad)
  double angularSpeed = 0.0;  ///< Omega about e3, + right-handed (unit: rad/s)
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< centre of the base (unit: m)

  Eigen::Vector3d across() const { return Eigen::Vector3d::UnitX(); }
  Eigen::Vector3d upSlope() const { return {0.0, std::cos(inclination), std::sin(inclination)}; }
  Eigen::Vector3d axis() const { return {0.0, -std::sin(inclination), std::cos(inclination)}; }
  /// Pan frame (e1, e2, e3 components) -> world.
  Eigen::Vector3d toWorld(const Eigen::Vector3d& local) const {
    return origin + local.x() * across() + local.y() * upSlope() + local.z() * axis();
  }
  /// Velocity of the pan's material at world point p (unit: m/s).
  Eigen::Vector3d wallVelocity(const Eigen::Vector3d& p) const {
    return angularSpeed * axis().cross(p - origin);
  }
};

/// The beads (only those to draw: lost beads left out) and the pan at one instant.
struct Scene {
  std::vector<Eigen::Vector3d> position;  ///< bead centres, world frame (unit: m)    (n)
  std::vector<double> radius;             ///< (unit: m)                               (n)
  std::vector<Eigen::Vector3d> velocity;  ///< world frame (unit: m/s)   (n, or empty)
  std::vector<int> contacts;              ///< contacts per bead, pp + wall   (n, or empty)
  PanPose pan;
  double time = 0.0;                ///< simulated time (unit: s)
  std::string caption;              ///< one line drawn in the image's corner ("" = none)
  std::vector<TextChunk> metadata;  ///< stored as PNG text chunks with every image

  std::size_t size() const { return position.size(); }
  /// Throws std::invalid_argument unless radius (and velocity, contacts when not empty) have
  /// one entry per position and every value is finite with radius > 0.
  void validate() const;
};

}  // namespace discsim::render
