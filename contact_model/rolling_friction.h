// SPDX-License-Identifier: MIT
// Rolling friction models, one chosen per run.
//
// edem (default) - directional constant torque, EDEM's "standard" rolling friction:
//     tau_i = -mu_R F_n R_i omega_i/|omega_i|,  R_i = distance from centre i to the contact point,
//   each particle with its own omega (Ai, Chen, Rotter & Ooi, Powder Technol. 206 (2011) 269-282,
//   model A; rotating-disc study (KONA 2024) section 2). The torque is not applied explicitly:
//   contacts add mu_R F_n R_i to a per-particle budget and the integrator removes up to
//   budget * dt / I from |omega| along omega (never reversing it), so a bead at rest does not
//   chatter. For |omega| larger than that it is exactly the torque above.
// cdt - constant directional torque on the relative rolling velocity, as LIGGGHTS
//   "rolling_friction cdt": w_r = omega_i - omega_j with its normal (twisting) part removed,
//     tau_i = -mu_R F_n R* w_r/|w_r|,  tau_j = -tau_i,
//   limited so that one step never reverses w_r (|tau| <= |w_r| / (dt (1/I_i + 1/I_j))).
//   Known limitation (measured in rolling_test.cpp): the cap ignores the other torques of the
//   step, so on a slope below the rolling-resistance angle omega settles at the one-step value
//   omega* = a m g sin(alpha) dt / I (2.0e-3 rad/s at dt 4e-5 s) and the bead creeps at a omega*;
//   edem (the default) and epsd2 hold it exactly.
// epsd2 - elastic-plastic spring (Ai et al. 2011, model C, LIGGGHTS "epsd2" form without damping):
//     M_r <- R(n) M_r - k_r w_r dt,  k_r = S_t R*^2,  |M_r| <= mu_R F_n R*,
//     tau_i = M_r,  tau_j = -M_r.
// F_n is the elastic Hertz force in all three (as LIGGGHTS).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace discsim::rolling {

enum class Model { Edem, Cdt, Epsd2 };

/// edem: magnitude of the directional torque this contact adds to particle i (unit: N m).
inline double edemTorqueMagnitude(double mu, double normalForce, double arm) {
  return mu * normalForce * arm;
}

/// edem: applies a torque budget (N m) over dt to omega, never reversing it (rad/s).
inline void applyEdemBudget(Eigen::Vector3d& omega, double budget, double invInertia, double dt) {
  const double reduction = budget * invInertia * dt;
  if (reduction == 0.0) return;  // no rolling contact: omega is left exactly as it is
  const double speed = omega.norm();
  if (speed <= reduction) {
    omega.setZero();
  } else {
    omega *= (speed - reduction) / speed;
  }
}

/// Relative rolling angular velocity: omega_i - omega_j without its component along n (rad/s).
inline Eigen::Vector3d relativeRolling(const Eigen::Vector3d& omegaI, const Eigen::Vector3d& omegaJ,
                                       const Eigen::Vector3d& normal) {
  Eigen::Vector3d w = omegaI - omegaJ;
  return w - w.dot(normal) * normal;
}

/// cdt: torque on i (N m); invInertiaSum = 1/I_i + 1/I_j (1/(kg m^2)).
inline Eigen::Vector3d cdtTorque(double mu, double normalForce, double effectiveRadius,
                                 const Eigen::Vector3d& rollingVelocity, double invInertiaSum,
                                 double dt) {
  const double speed = rollingVelocity.norm();
  if (speed == 0.0) return Eigen::Vector3d::Zero();
  double magnitude = mu * normalForce * effectiveRadius;
  if (invInertiaSum > 0.0) magnitude = std::min(magnitude, speed / (dt * invInertiaSum));
  return -magnitude / speed * rollingVelocity;
}

/// epsd2: advances the spring torque M_r (history, N m) and returns the torque on i.
inline Eigen::Vector3d epsd2Torque(double mu, double normalForce, double effectiveRadius,
                                   double tangentialStiffness,
                                   const Eigen::Vector3d& rollingVelocity,
                                   const Eigen::Vector3d& normal, double dt,
                                   Eigen::Vector3d& springTorque) {
  springTorque -= springTorque.dot(normal) * normal;
  const double kr = tangentialStiffness * effectiveRadius * effectiveRadius;
  springTorque -= kr * dt * rollingVelocity;
  const double limit = mu * normalForce * effectiveRadius;
  const double m = springTorque.norm();
  if (m > limit) springTorque *= limit / m;
  return springTorque;
}

}  // namespace discsim::rolling
