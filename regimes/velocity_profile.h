// SPDX-License-Identifier: MIT
// Velocity profile of a rolling bed along a reference line from the rim to the free surface, on
// the section parallel to the base through the middle of the bed's depth; passive and active
// layer thicknesses from its sign change.
//
// Frame: the pan frame of physics/disc_geometry.h (e1, e2 in the base plane, e3 = axis; the pan
// frame does not spin). Bead positions are projected into the base plane: p = (x1, x2).
//
// Bed beads B: not lost, 0 <= x3 <= L (pan depth), |p| <= R.
//
// Reference line, fixed from the FIRST snapshot passed to add() that yields one (or given with
// setLine()) and then kept for the whole window, so that every snapshot is sampled at the same
// points:
//  1. Bed depth h = the 95th percentile (nearest rank: the ceil(0.95 N)-th smallest) of x3 + r
//     over B; the mid-depth section is z_mid = h / 2.
//  2. Slab S = beads of B with |x3 - z_mid| < d, d = the mean bead diameter over B (kept fixed:
//     slabHalfWidth = stripHalfWidth = d, beadRadius = d / 2).
//  3. c = the centroid of the slab beads' p; the 2x2 covariance of p about c; the free-surface
//     direction t = its major principal axis (for a flat surface the section of the bed is a
//     circular segment, symmetric about the perpendicular bisector of its chord, so the axes are
//     exactly along and across the chord, and the line through c along n passes through the pan
//     centre); n = the minor axis, oriented from the rim towards the pan centre (n . c < 0).
//  4. Rim point q = c + s_rim n, where the line meets the rim |p| = R on the rim side (s_rim < 0).
//  5. Streamwise direction: t oriented so that + is the direction of the wall's motion at q,
//     t . (sign(Omega) e3 x q) > 0 (sign = +1 for Omega = 0): + = moving up with the wall.
//  6. Free surface: over the strip of slab beads with |t . (p - c)| < d, the 95th percentile
//     (nearest rank) of n . (p - c) is the centre of the surface beads; the surface distance is
//     D = that - s_rim + d / 2 (from the wall to the tops of the surface beads).
//  7. Points: u_k = k D_0 / (points - 1), k = 0 .. points - 1, at p_k = q + u_k n (u_0 = 0 on the
//     wall, the last on the free surface), D_0 = D of the snapshot that fixed the line.
// Every snapshot (the first included):
//  - the slab is re-selected with the fixed z_mid and d; at each point p_k, the `nearest` slab
//    beads nearest to p_k in the base plane (2D distance; ties to the lower bead index);
//    streamwise velocity = the mean of v . T over them, T = t1 e1 + t2 e2 (the world vector of t);
//    speed = the mean of |v| (full 3D speed);
//  - the surface distance D of step 6 is re-measured along the fixed line (fixed c, t, n, d);
//  - a snapshot with fewer than `nearest` slab beads or an empty strip is skipped (not counted).
// Result (window means = plain means over the counted snapshots):
//  - profile: u_k, mean streamwise velocity, mean speed;
//  - surfaceDistance_m = the mean of the per-snapshot D;
//  - passiveLayer_m: scanning from the rim, the first k with v_k > 0 and v_{k+1} <= 0; linear
//    interpolation u_k + (u_{k+1} - u_k) v_k / (v_k - v_{k+1}) (found = false if there is none);
//  - activeLayer_m = surfaceDistance_m - passiveLayer_m.
// With no line (no snapshot gave one) or no counted snapshot, found = false and the profile is
// empty; passive and active are NaN whenever found is false.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <iosfwd>
#include <limits>
#include <optional>
#include <vector>

#include "physics/disc_geometry.h"
#include "regimes/bed_snapshot.h"

namespace discsim {

/// The fixed reference line and section (pan-frame base-plane coordinates, unit: m).
struct ProfileLine {
  double zMid = 0.0;            ///< height of the section above the base
  double slabHalfWidth = 0.0;   ///< slab: |x3 - zMid| < slabHalfWidth
  double stripHalfWidth = 0.0;  ///< surface strip: |t . (p - c)| < stripHalfWidth
  double beadRadius = 0.0;      ///< added to the surface beads' centres for the surface
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();     ///< c
  Eigen::Vector2d normal = Eigen::Vector2d::UnitY();      ///< n, unit, rim -> surface
  Eigen::Vector2d streamwise = Eigen::Vector2d::UnitX();  ///< t, unit, + = with the wall at q
  double rimOffset = 0.0;        ///< s_rim (< 0): rim point q = centroid + rimOffset normal
  double surfaceDistance = 0.0;  ///< D_0: the points span [0, D_0] along n from q

  Eigen::Vector2d rimPoint() const { return centroid + rimOffset * normal; }
};

struct VelocityProfilePoint {
  double distanceFromRim_m;       ///< u_k
  double streamwiseVelocity_mps;  ///< signed, + = moving up with the wall
  double speed_mps;
};

struct VelocityProfileResult {
  bool found = false;  ///< a + to - sign change was found
  std::vector<VelocityProfilePoint> profile;
  double passiveLayer_m = std::numeric_limits<double>::quiet_NaN();
  double activeLayer_m = std::numeric_limits<double>::quiet_NaN();
  double surfaceDistance_m = std::numeric_limits<double>::quiet_NaN();
  long samples = 0;  ///< snapshots counted
  std::optional<ProfileLine> line;

  /// Header "distance_from_rim_m,streamwise_velocity_mps,speed_mps" and one row per point.
  void toCsv(std::ostream& out) const;
  /// Writes toCsv to a file; throws std::runtime_error if it cannot be written.
  void writeCsv(const std::filesystem::path& path) const;
};

class VelocityProfileEstimator {
 public:
  /// spec: the pan (R, L, inclination, origin; the sign of angularSpeed orients "+").
  explicit VelocityProfileEstimator(const DiscSpec& spec, int points = 15, int nearest = 5);

  /// Accumulates one instant (positions and velocities required). Returns whether the snapshot
  /// was counted. Throws std::invalid_argument on inconsistent array sizes.
  bool add(const BedSnapshot& snapshot);
  VelocityProfileResult result() const;

  /// Steps 1-6 on one snapshot (nullopt if B or the slab or the strip is empty, or the slab's
  /// centroid is within a bead diameter of the pan centre, where n has no meaning).
  std::optional<ProfileLine> estimateLine(const BedSnapshot& snapshot) const;
  /// Fixes the line instead of estimating it from the first snapshot (normal and streamwise are
  /// normalised); clears what was accumulated.
  void setLine(const ProfileLine& line);
  const std::optional<ProfileLine>& line() const { return line_; }
  long samples() const { return samples_; }

 private:
  /// D of step 6 measured along `line`; NaN if the strip is empty.
  double surfaceDistance(const BedSnapshot& snapshot, const ProfileLine& line) const;
  /// Pan-frame coordinates of the bed beads (B) and their indices.
  void bedBeads(const BedSnapshot& snapshot, std::vector<Eigen::Vector3d>& local,
                std::vector<std::size_t>& index) const;

  DiscGeometry geometry_;
  double sign_;
  int points_;
  int nearest_;
  std::optional<ProfileLine> line_;
  std::vector<double> sumStreamwise_, sumSpeed_;
  double sumSurface_ = 0.0;
  long samples_ = 0;
};

}  // namespace discsim
