// SPDX-License-Identifier: MIT
// `discsim export liggghts`: the same disc case as a LIGGGHTS 3.8 input deck, so that discsim can
// be checked against the peer code (and timed beside it, see bench/compare-liggghts).
//
// Writes two files into a directory:
//   in.discsim  the deck: granular atoms in SI units; Hertz / tangential history / rolling
//               friction (cdt, or epsd2 when the case uses epsd2: LIGGGHTS has no counterpart of
//               discsim's edem model, cdt is the nearest) for bead-bead and bead-pan contacts;
//               per-type materials (type 1 beads, type 2 pan) with E = 2 G (1 + nu); N beads
//               (beadsForFillDegree) poured by insert/pack into a box inside the pan near its low
//               point, settled with the pan at rest, then the pan spun about its axis (the mesh
//               turned by move/mesh, or given the rotation's surface velocity); thermo output of
//               the bead count, energies and the pp contact count (contacts_per_bead = v_cpb).
//               Run it from that directory: `liggghts -in in.discsim` (it reads pan.stl there).
//   pan.stl     ASCII STL of the pan in world coordinates (base disc + inner rim cylinder, no lip,
//               DiscGeometry's frame, tilt and origin), normals pointing into the pan: n segments
//               around, the rim cut into rows and the base into concentric rings about facetSize
//               apart (triangles zipped between rings, so none is a sliver). Vertices lie on
//               circles, so the flat rim facets sit at most R (1 - cos(pi/n)) inside discsim's
//               exact cylinder (26 um for R = 0.175 m and n = 180).
// Differences from discsim's own protocol: LIGGGHTS inserts the beads at random (not on
// discsim's lattice) and settles them for a fixed time (discsim stops settling once the bed is
// still); the lip is not modelled; beads leaving the simulation box are dropped.
#pragma once

#include <filesystem>

#include "physics/disc_setup.h"

namespace discsim {

struct LiggghtsExportOptions {
  double settleTime = -1.0;  ///< pan at rest before spinning (unit: s); < 0: c.maxSettleTime
  int segments = 180;        ///< facets around the circumference in pan.stl (>= 12)
  /// Radial (base) and axial (rim) facet size (unit: m); <= 0: the circumferential pitch
  /// 2 pi R / segments. LIGGGHTS's wall cost grows with the facet count: at FD 5 % a 6 mm mesh
  /// (17 100 facets) is 2x slower than 20 mm (5 220), and 0.2 m slivers (540) are slow again.
  double facetSize = 0.02;
  double thermoInterval = 0.05;  ///< thermo output interval (unit: s of simulated time)
  /// Spin the pan by a surface velocity (mesh/surface surface_ang_vel) instead of moving the mesh
  /// (move/mesh rotate): the same wall velocities; LIGGGHTS 3.8 spins FD 5 % about 2x faster.
  bool surfaceVelocity = false;
};

/// Writes in.discsim and pan.stl for case `c` with `spinTime` (s) of spinning into `outDir`
/// (created if missing; each file written atomically). Throws std::invalid_argument for a case
/// LIGGGHTS cannot take (rigid wall material, beads that do not fit the insertion region, bad
/// options) and std::runtime_error when a file cannot be written.
void exportLiggghts(const DiscCase& c, double spinTime, const std::filesystem::path& outDir,
                    const LiggghtsExportOptions& options = {});

}  // namespace discsim
