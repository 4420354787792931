// SPDX-License-Identifier: MIT
// Reading back the snapshots that vtu_writer.h writes (its own ASCII layout: DataArrays by name,
// values in shortest round-trip form, so the doubles come back exactly).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace discsim {

struct VtuSnapshot {
  double time = 0.0;                      ///< simulated time, TIME field (unit: s)
  std::vector<Eigen::Vector3d> position;  ///< (unit: m)
  std::vector<Eigen::Vector3d> velocity;  ///< (unit: m/s)
  std::vector<double> radius;             ///< (unit: m)
  std::vector<int> contacts;              ///< pp + wall
  std::vector<std::uint8_t> lost;         ///< 1 = retired
};

/// Reads a .vtu written by writeVtu; throws InputError naming the file and the missing or bad
/// array when it is not one.
VtuSnapshot readVtu(const std::filesystem::path& path);

/// The (time s, file relative to the .pvd's folder) entries of a .pvd written by writePvd, in
/// file order; throws InputError naming the file.
std::vector<std::pair<double, std::string>> readPvd(const std::filesystem::path& path);

}  // namespace discsim
