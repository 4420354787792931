// SPDX-License-Identifier: MIT
// ParaView snapshots of the beads: VTK XML UnstructuredGrid (.vtu) files and the ParaView
// collection (.pvd) that strings them into a time series.
//
// A .vtu holds one point per bead (every bead of the world, in index order, so point k is bead k
// in every snapshot of a run; beads retired as lost stay in with lost = 1, frozen where they
// left, so use ParaView's Threshold on `lost` to hide them) and one VTK_VERTEX cell per point.
// ASCII, doubles written in their shortest round-trip form (reading a file back gives the exact
// doubles). Point data, SI units:
//   id                Int64    bead index
//   radius            Float64  (unit: m)
//   velocity          Float64  3 components (unit: m/s)
//   speed             Float64  |velocity| (unit: m/s)
//   angular_velocity  Float64  3 components (unit: rad/s)
//   contacts          Int32    contacts of the bead at the last step, pp + wall
//                              (World::contactCounts())
//   contact_force     Float64  3 components: sum of the contact forces on the bead at the last
//                              step, force - m g (unit: N); zero before the first step and for
//                              lost beads
//   lost              UInt8    1 once the bead has left the pan and was retired
// Field data: TIME and TimeValue (the simulated time, s; ParaView shows TimeValue as the time of
// a lone file or a file series).
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "physics/world.h"

namespace discsim {

/// Writes the world's beads as a .vtu file (atomically, see writeFileAtomically). Throws
/// std::runtime_error naming the file when it cannot be written.
void writeVtu(const std::filesystem::path& path, const World& world);

/// Writes a ParaView collection (.pvd): one DataSet per snapshot, (time in s, file name of the
/// .vtu relative to the .pvd's directory), in the order given. Atomic, like writeVtu.
void writePvd(const std::filesystem::path& path,
              const std::vector<std::pair<double, std::string>>& snapshots);

}  // namespace discsim
