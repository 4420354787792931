// SPDX-License-Identifier: MIT
#include "physics/disc_geometry.h"

#include <Eigen/Geometry>
#include <cmath>

#include "contact_model/mixing.h"

namespace discsim {

DiscGeometry::DiscGeometry(const DiscSpec& spec) : spec_(spec) {
  const double s = std::sin(spec.inclination), c = std::cos(spec.inclination);
  e3_ = Eigen::Vector3d(0.0, -s, c);
  e2_ = Eigen::Vector3d(0.0, c, s);
  e1_ = e2_.cross(e3_);
}

Eigen::Vector3d DiscGeometry::toPan(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d d = x - spec_.origin;
  return {d.dot(e1_), d.dot(e2_), d.dot(e3_)};
}

Eigen::Vector3d DiscGeometry::toWorld(const Eigen::Vector3d& l) const {
  return spec_.origin + l.x() * e1_ + l.y() * e2_ + l.z() * e3_;
}

Eigen::Matrix3d DiscGeometry::bodyRotation() const {
  Eigen::Matrix3d tilt;
  tilt.col(0) = e1_;
  tilt.col(1) = e2_;
  tilt.col(2) = e3_;
  return tilt * Eigen::AngleAxisd(spinAngle_, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

bool DiscGeometry::contains(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d l = toPan(x);
  const double outer = spec_.radius + 2.0 * spec_.lipRadius;
  return l.z() >= 0.0 && l.z() <= spec_.depth + 2.0 * spec_.radius &&
         l.x() * l.x() + l.y() * l.y() <= outer * outer;
}

bool DiscGeometry::clearWithin(const Eigen::Vector3d& x, double r, double reach) const {
  // contacts() returns nothing for r <= z <= L and rho <= R - r; moving the centre by at most
  // `reach` changes z and rho by at most that much.
  const Eigen::Vector3d d = x - spec_.origin;
  const double z = d.dot(e3_);
  const double rho = (d - z * e3_).norm();
  const double R = spec_.radius;
  return z - reach >= r && z + reach <= spec_.depth && R > r && rho + reach <= R - r;
}

int DiscGeometry::contacts(const Eigen::Vector3d& x, double r,
                           std::array<WallContact, kDiscFeatureCount>& out) const {
  const Eigen::Vector3d d = x - spec_.origin;
  const double z = d.dot(e3_);
  const Eigen::Vector3d radial = d - z * e3_;
  const double R = spec_.radius;
  const double rho2 = radial.squaredNorm();
  // Most beads touch nothing: clear of the base, inside the rim, below the lip.
  if (z >= r && z <= spec_.depth && R > r && rho2 <= (R - r) * (R - r)) return 0;
  const double rho = std::sqrt(rho2);
  int count = 0;

  // Flat base (plane z = 0), inside the rim.
  if (z < r && rho < R) {
    const double delta = r - z;
    out[count++] = {static_cast<int>(DiscFeature::Base), e3_, delta, r,
                    x - (r - 0.5 * delta) * e3_};
  }
  // Inner cylindrical rim (concave), from base to lip.
  if (z >= 0.0 && z <= spec_.depth && rho > R - r && rho > 0.0) {
    const double delta = r - (R - rho);
    const Eigen::Vector3d n = -radial / rho;
    out[count++] = {static_cast<int>(DiscFeature::Rim), n, delta,
                    mixing::effectiveRadiusInConcaveCylinder(r, R), x - (r - 0.5 * delta) * n};
  }
  // Rounded lip: a torus of tube radius a whose tube centre circle has radius R + a at height L.
  if (z > spec_.depth && rho > 0.0) {
    const double a = spec_.lipRadius;
    const Eigen::Vector3d radialUnit = radial / rho;
    const double qr = rho - (R + a), qz = z - spec_.depth;
    const double dist = std::sqrt(qr * qr + qz * qz);
    const double delta = r + a - dist;
    if (delta > 0.0 && dist > 0.0) {
      const Eigen::Vector3d n = (qr * radialUnit + qz * e3_) / dist;
      // Principal curvatures of the torus surface: 1/a across the tube, ~1/(R + a) along it.
      const double k1 = 1.0 / r + 1.0 / a, k2 = 1.0 / r + 1.0 / (R + a);
      out[count++] = {static_cast<int>(DiscFeature::Lip), n, delta, 1.0 / std::sqrt(k1 * k2),
                      x - (r - 0.5 * delta) * n};
    }
  }
  return count;
}

}  // namespace discsim
