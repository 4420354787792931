// SPDX-License-Identifier: MIT
// The contact histories of many contacts (Verlet-list pairs, bead-wall slots) as arrays: the
// tangential springs always, the epsd2 rolling-spring torques only when the rolling model has
// them (24 bytes a contact instead of 48 with edem and cdt, whose rolling torque is no state).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "contact_model/contact_law.h"

namespace discsim {

struct ContactHistories {
  std::vector<Eigen::Vector3d> shear;          ///< xi, tangential spring (unit: m)
  std::vector<Eigen::Vector3d> rollingTorque;  ///< epsd2 spring torque (unit: N m); else empty
  bool withRollingTorque = false;              ///< keeps rollingTorque (epsd2)

  std::size_t size() const { return shear.size(); }
  /// n fresh (zero) histories.
  void assign(std::size_t n) {
    shear.assign(n, Eigen::Vector3d::Zero());
    rollingTorque.assign(withRollingTorque ? n : 0, Eigen::Vector3d::Zero());
  }
  ContactHistory get(std::size_t k) const {
    return {shear[k], withRollingTorque ? rollingTorque[k] : Eigen::Vector3d::Zero()};
  }
  void set(std::size_t k, const ContactHistory& h) {
    shear[k] = h.shear;
    if (withRollingTorque) rollingTorque[k] = h.rollingTorque;
  }
  void reset(std::size_t k) {
    shear[k].setZero();
    if (withRollingTorque) rollingTorque[k].setZero();
  }
  /// As ContactHistory records (the checkpoint's layout), and back.
  std::vector<ContactHistory> records() const {
    std::vector<ContactHistory> out(size());
    for (std::size_t k = 0; k < out.size(); ++k) out[k] = get(k);
    return out;
  }
  void setRecords(const std::vector<ContactHistory>& in) {
    assign(in.size());
    for (std::size_t k = 0; k < in.size(); ++k) set(k, in[k]);
  }
};

}  // namespace discsim
