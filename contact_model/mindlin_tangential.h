// SPDX-License-Identifier: MIT
// Mindlin (no-slip) tangential spring with history, viscous damping and a Coulomb limit.
//
//   S_t   = 8 G* sqrt(R* delta_n)                  tangential stiffness
//   xi   <- R(n) xi + v_t dt                       accumulated tangential displacement (history)
//   F_t   = -S_t xi - c_t v_t                      c_t from damping::coefficient(beta, S_t, m*)
//   |F_t| <= mu_s F_n; when exceeded the force is scaled onto the cone and the spring is reset
//   to hold exactly it, xi = -F_t / S_t (the contact slides).
//
// R(n) carries xi into the current tangent plane: it is projected onto the plane and rescaled
// to its previous length, i.e. rotated with the contact normal. A rotation keeps (1/2) S_t |xi|^2,
// so no energy is gained when the contact frame turns (a plain projection would only lose it).
// Source: R.D. Mindlin, J. Appl. Mech. 16 (1949) 259-268; Mindlin & Deresiewicz, J. Appl. Mech.
// 20 (1953) 327-344 ("no-slip" simplification as in Tsuji et al., Powder Technol. 71 (1992)
// 239-250 and EDEM's Hertz-Mindlin (no slip)); rotating-disc study (KONA 2024) section 2.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace discsim::mindlin {

/// S_t (unit: N/m) at overlap delta (m).
inline double stiffness(double effectiveShear, double effectiveRadius, double delta) {
  return 8.0 * effectiveShear * std::sqrt(effectiveRadius * delta);
}

/// The same from the contact radius a = sqrt(R* delta) (unit: m): S_t = 8 G* a.
inline double stiffnessFromContactRadius(double effectiveShear, double contactRadius) {
  return 8.0 * effectiveShear * contactRadius;
}

/// Carries the history vector into the tangent plane of unit normal n, keeping its length.
inline void rotateIntoPlane(Eigen::Vector3d& xi, const Eigen::Vector3d& normal) {
  const double oldLength2 = xi.squaredNorm();
  if (oldLength2 == 0.0) return;
  xi -= xi.dot(normal) * normal;
  const double newLength2 = xi.squaredNorm();
  if (newLength2 > 0.0) xi *= std::sqrt(oldLength2 / newLength2);
}

struct TangentialResult {
  Eigen::Vector3d force;  ///< tangential force on body i (unit: N)
  bool sliding;           ///< the Coulomb limit was reached this step
};

/// Advances the spring by v_t dt and returns the limited force. xi must already lie in the
/// tangent plane (see rotateIntoPlane).
inline TangentialResult force(double tangentialStiffness, double dampingCoefficient,
                              double frictionLimit, const Eigen::Vector3d& tangentialVelocity,
                              double dt, Eigen::Vector3d& xi) {
  xi += tangentialVelocity * dt;
  Eigen::Vector3d f = -tangentialStiffness * xi - dampingCoefficient * tangentialVelocity;
  const double f2 = f.squaredNorm();
  if (f2 > frictionLimit * frictionLimit) {
    f *= frictionLimit / std::sqrt(f2);
    xi = tangentialStiffness > 0.0 ? Eigen::Vector3d(-f / tangentialStiffness)
                                   : Eigen::Vector3d::Zero();
    return {f, true};
  }
  return {f, false};
}

}  // namespace discsim::mindlin
