// SPDX-License-Identifier: MIT
// Candidate pairs from Bullet's broadphase. The only file of discsim that sees Bullet.
//
// Design (measured with Debian's Bullet 3.24, double precision):
//  - A btCollisionWorld holds the pan as a kinematic btCollisionObject (btCylinderShapeZ with
//    the pan's true pose); each bead is a bare broadphase proxy (88 bytes, where a
//    btCollisionObject takes 624). Bullet's narrowphase, manifolds and solver are never used:
//    we set every AABB ourselves and read Bullet's overlapping-pair cache (a "pass over the pair
//    cache" instead of a near callback).
//  - The default broadphase is sweep and prune (bt32BitAxisSweep3, bounds from the pan and the
//    beads, re-made when outgrown): incremental, so a rebuild costs the endpoint swaps since the
//    last one. At FD 5 % it rebuilt in 4.1 ms against 8.1 ms for btDbvtBroadphase, whose
//    pair cache re-inserts every moved leaf's pairs (bench_disc --broadphase sap,dbvt).
//  - btCollisionWorld::updateAabbs would inflate each AABB by gContactBreakingThreshold (0.02 m,
//    three bead radii), so it is not called; AABBs are set with btBroadphaseInterface::setAabb.
//  - btDbvtBroadphase fattens its leaves by a fixed 0.05 (Bullet units). In SI that is 50 mm and
//    gives millions of pairs; Bullet coordinates are therefore scaled (default x100), making the
//    fat margin 0.5 mm of real space.
//  - Objects never deactivate (DISABLE_DEACTIVATION), so no AABB stops being updated.
//  - The cache may keep stale pairs (it cleans a fraction per update); the caller filters every
//    candidate by exact distance, so the cache only needs to be a superset.
//  - Tiles: the sweep and prune's cost per bead grows with the density of edges along each axis,
//    which grows as N^(2/3) in a larger pan (53 % of a step at 100 000 beads), and one instance
//    runs on one thread. Space is therefore cut, on the bed's two longest axes, into a grid of
//    tiles at the quantiles of the beads' centres, each with a sweep and prune of its own
//    holding the beads of its region and the ghosts within the reach w = 2 (r_max + margin) of
//    it (and the pan). A pair closer than r_i + r_j + 2 margin then has both beads in the tile
//    where its lower-numbered bead lives, and is reported by that tile alone: the pairs are
//    exactly those of one sweep and prune, so the results do not depend on the tiling. A ghost
//    leaves a tile only past 1.5 w (hysteresis), with the others past it, once a few dozen have
//    gathered (each removal of any size costs a pass over the tile's edges), and the tiles are
//    cut again when one of them outgrows its handles or the bed drifts across them. Tiles are
//    updated in parallel.
//  - Groups (setGroupSize): a proxy may stand for a run of g consecutive beads (the world keeps
//    the bead arrays sorted along a space-filling curve, so a run is a compact clump), its box
//    the union of their boxes. Bead pairs are then read out of each overlapping pair of groups
//    (and within each group) by the bead-box or sphere test: the same pairs as with a proxy per
//    bead, since two overlapping bead boxes lie in overlapping group boxes. The sweep and prune
//    then sorts g times fewer edges along axes g times less crowded, and its edge swaps, the
//    bulk of a build in a large bed, fall accordingly.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

#include "physics/pair_span.h"

namespace discsim {

struct DiscSpec;

/// Bullet's broadphase type. Sweep and prune (bt32BitAxisSweep3) is incremental: a rebuild
/// costs the endpoint swaps since the last one, which the Verlet skin keeps few; the dynamic AABB
/// tree (btDbvtBroadphase) re-collides every moved leaf and re-inserts its pairs.
enum class BroadphaseKind { SweepAndPrune, DynamicTree };

/// Which of Bullet's overlapping pairs update() returns: every pair of overlapping boxes, or
/// only those whose spheres of radius r + margin overlap (|x_i - x_j| < r_i + r_j + 2 margin,
/// the Verlet list's own test, applied while the pairs are read out).
enum class PairTest { Boxes, Spheres };

struct BroadphaseStats {
  long updates = 0;            ///< pair-cache refreshes so far
  std::size_t cachePairs = 0;  ///< bead pairs read out of Bullet's cache at the last update
  long proxiesAdded = 0;       ///< bead proxies put into the tiles so far (ghosts included)
  long proxiesRemoved = 0;     ///< and taken out (ghosts leaving, beads retired)
  std::size_t groupPairs = 0;  ///< pairs of proxies read out at the last update (groups: of groups)
  long regroups = 0;           ///< times the beads were grouped again because a group had spread
};

class BulletBroadphase {
 public:
  /// Runs body(k) for k = 0 .. count - 1, in any order and on any threads.
  using ParallelFor = std::function<void(int count, const std::function<void(int)>& body)>;
  static constexpr int kMaxTiles = 64;
  /// With tiles = 0, a tile per this many proxies (beads, or groups: measured with a proxy per
  /// bead, bench_scaling --tiles).
  static constexpr std::size_t kBeadsPerTile = 6000;

  /// scale: Bullet units per metre.
  explicit BulletBroadphase(double scale = 100.0,
                            BroadphaseKind kind = BroadphaseKind::SweepAndPrune);
  ~BulletBroadphase();
  BulletBroadphase(const BulletBroadphase&) = delete;
  BulletBroadphase& operator=(const BulletBroadphase&) = delete;

  /// Adds the kinematic pan body (cylinder enclosing the pan's inner volume and lip).
  void setDisc(const DiscSpec& spec);
  /// Moves the pan body to its current pose (called every step).
  void setDiscPose(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& origin);
  /// The frame in which Bullet sees beads and pan (its axes as columns of `rotation` and its
  /// origin, both in the lab frame; the lab frame by default). Pairs are found at one instant,
  /// so any rigid frame finds the same pairs; in the pan's own frame the beads riding with the
  /// pan barely move between builds, so the sweep and prune has few edges to swap.
  void setFrame(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& origin);
  /// The tiles are made again at the next update, all their beads inserted at once (after a
  /// change of frame, which moves every box).
  void remakeTiles();

  /// Sets each bead's AABB to centre +- (radius + margin) (margin in m), refreshes Bullet's pair
  /// cache and returns the bead-bead pairs (i < j) that pass `test`, and the beads paired with
  /// the pan. Beads with lost[i] != 0 are removed from the broadphase and paired with nothing.
  void update(const std::vector<Eigen::Vector3d>& position, const std::vector<double>& radius,
              const std::vector<std::uint8_t>& lost, double margin,
              std::vector<std::pair<int, int>>& beadPairs, std::vector<int>& discBeads,
              PairTest test = PairTest::Boxes);
  /// The same, with the pairs left where the tiles found them: runs that stay valid until the
  /// next update, permute, setTiles or setParallelFor (no copy of the pairs is made).
  void update(const std::vector<Eigen::Vector3d>& position, const std::vector<double>& radius,
              const std::vector<std::uint8_t>& lost, double margin,
              std::vector<PairSpan>& beadPairs, std::vector<int>& discBeads,
              PairTest test = PairTest::Boxes);

  /// Frees what the last update returned and its per-bead scratch (about 75 bytes a bead at
  /// the study's pair density): the runs of pairs it returned are no longer valid. The next
  /// update makes them again.
  void releaseOutput();
  /// Bytes held for the last update's output and per-bead scratch (0 after releaseOutput).
  std::size_t outputBytes() const;

  /// The sweep and prune's tile count: 1 .. kMaxTiles, or 0 (the default) for the larger of the
  /// thread count and one per kBeadsPerTile proxies. Beds too small for the grid get fewer tiles.
  /// The dynamic tree always has one. Takes effect at the next update.
  void setTiles(int tiles);
  /// Beads per proxy (1 .. kMaxGroupSize): a proxy per run of this many consecutive beads. The
  /// pairs returned do not depend on it. Takes effect at the next update (the tiles are made
  /// again).
  void setGroupSize(int beads);
  int groupSize() const;
  static constexpr int kMaxGroupSize = 64;
  /// How tiles are updated in parallel, on `threads` threads (by default one after another).
  void setParallelFor(int threads, ParallelFor parallelFor);
  /// Tiles in use (0 before the first update).
  int tileCount() const;

  /// Renumbers the beads (bead i becomes newOfOld[i]); their proxies stay where they are (with
  /// groups, whose runs of beads change, the tiles are made again at the next update).
  void permute(const std::vector<int>& newOfOld);

  const BroadphaseStats& stats() const { return stats_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  BroadphaseStats stats_;
};

}  // namespace discsim
