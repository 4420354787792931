// SPDX-License-Identifier: MIT
// The pan of a disc granulator as an exact analytic surface: flat base, inner cylindrical rim and
// the rounded lip on top of the rim. No facets.
//
// Pan frame: origin at the centre of the base, e3 = pan axis (out of the base, into the pan),
// e2 = up the slope of the base (so the lowest point of the rim is at -R e2), e1 = e2 x e3
// (horizontal). World frame: z up, gravity along -z; the base is tilted by the inclination theta
// about the world x axis, e3 = (0, -sin theta, cos theta), e2 = (0, cos theta, sin theta), e1 = x.
// The pan spins about e3 at angular speed Omega (rad/s, positive = right-handed about e3); the
// wall velocity at a point p is Omega e3 x (p - origin).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

namespace discsim {

struct DiscSpec {
  double radius = 0.175;      ///< inner radius R of the pan (unit: m)
  double depth = 0.20;        ///< rim length L, base to lip (unit: m)
  double lipRadius = 1.0e-3;  ///< radius of the rounded lip, half the rim thickness (unit: m)
  double inclination = 0.8726646259971648;  ///< theta, base plane to horizontal (unit: rad)
  double angularSpeed = 0.0;                ///< Omega about the pan axis (unit: rad/s)
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< centre of the base (unit: m)
};

enum class DiscFeature : int { Base = 0, Rim = 1, Lip = 2 };
inline constexpr int kDiscFeatureCount = 3;

struct WallContact {
  int feature;             ///< DiscFeature (or plane index for planes)
  Eigen::Vector3d normal;  ///< unit, from the wall to the bead centre
  double overlap;          ///< delta (unit: m), > 0
  double effectiveRadius;  ///< R* of the bead against this surface (unit: m)
  Eigen::Vector3d point;   ///< contact point, halfway through the overlap (unit: m)
};

/// Pose and surface queries of the pan at one instant.
class DiscGeometry {
 public:
  explicit DiscGeometry(const DiscSpec& spec);

  const DiscSpec& spec() const { return spec_; }
  const Eigen::Vector3d& axis() const { return e3_; }
  const Eigen::Vector3d& upSlope() const { return e2_; }
  const Eigen::Vector3d& across() const { return e1_; }
  /// Angle turned by the pan since t = 0 (unit: rad).
  double spinAngle() const { return spinAngle_; }
  double angularSpeed() const { return spec_.angularSpeed; }
  void setAngularSpeed(double omega) { spec_.angularSpeed = omega; }
  void setSpinAngle(double angle) { spinAngle_ = angle; }
  /// Advances the spin angle by Omega dt.
  void advance(double dt) { spinAngle_ += spec_.angularSpeed * dt; }

  /// Angular velocity vector of the pan (unit: rad/s).
  Eigen::Vector3d angularVelocity() const { return spec_.angularSpeed * e3_; }
  /// Velocity of the pan's material at point p (unit: m/s).
  Eigen::Vector3d wallVelocity(const Eigen::Vector3d& p) const {
    return angularVelocity().cross(p - spec_.origin);
  }
  /// World -> pan frame coordinates (e1, e2, e3 components).
  Eigen::Vector3d toPan(const Eigen::Vector3d& x) const;
  /// Pan frame -> world.
  Eigen::Vector3d toWorld(const Eigen::Vector3d& local) const;
  /// Rotation of the spinning pan body (tilt and spin), for the kinematic Bullet object.
  Eigen::Matrix3d bodyRotation() const;

  /// All contacts of a sphere (centre x, radius r) with the pan; returns how many were written.
  int contacts(const Eigen::Vector3d& x, double r,
               std::array<WallContact, kDiscFeatureCount>& out) const;
  /// True when contacts(y, r) finds nothing for every centre y within `reach` of x (unit: m):
  /// clear of the base, inside the rim and below the lip by more than reach. The surface turns
  /// into itself as the pan spins, so this holds at any spin angle.
  bool clearWithin(const Eigen::Vector3d& x, double r, double reach) const;
  /// False once a bead has left the pan for good: centre below the base (z < 0), outside the
  /// rim's outer face (rho > R + 2 a, i.e. over the lip) or a pan diameter above the lip
  /// (z > L + 2R). A bead flying above the lip inside the rim can still fall back and use the lip.
  bool contains(const Eigen::Vector3d& x) const;

 private:
  DiscSpec spec_;
  Eigen::Vector3d e1_, e2_, e3_;
  double spinAngle_ = 0.0;
};

}  // namespace discsim
