// The relative-displacement criterion (physics/displacement_cells.h): its bound holds for every
// pair of beads that could meet, and a world that keeps its list by it misses no contact while
// building the list less often than the half-skin criterion.
#include "physics/displacement_cells.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <random>
#include <utility>
#include <vector>

#include "physics/world.h"
#include "physics_test_util.h"

namespace discsim {
namespace {

using testutil::kBeadRadius;

/// Beads at random in a 0.1 m cube, and a displacement field: a shear along x growing with y,
/// random jitter and a few beads that jumped far.
struct Field {
  std::vector<Eigen::Vector3d> atBuild, now;
  std::vector<std::uint8_t> lost;
};

Field randomField(std::uint64_t seed, double shearRate, double jitter) {
  Field f;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> box(0.0, 0.1), unit(-1.0, 1.0);
  for (int i = 0; i < 1500; ++i) {
    const Eigen::Vector3d x(box(rng), box(rng), box(rng));
    Eigen::Vector3d d(shearRate * (x.y() - 0.05), 0.0, 0.0);
    d += jitter * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
    if (i % 500 == 7) d += Eigen::Vector3d(0.0, 0.0, 0.004);  // a jump
    f.atBuild.push_back(x);
    f.now.push_back(x + d);
    f.lost.push_back(0);
  }
  return f;
}

/// The largest |D_i - D_j| over beads in play that were closer than `within` at the build.
double bruteClosing(const Field& f, double within) {
  double worst = 0.0;
  for (std::size_t i = 0; i < f.now.size(); ++i)
    for (std::size_t j = i; j < f.now.size(); ++j) {
      if (f.lost[i] || f.lost[j]) continue;
      if ((f.atBuild[i] - f.atBuild[j]).norm() >= within) continue;
      worst = std::max(worst, ((f.now[i] - f.atBuild[i]) - (f.now[j] - f.atBuild[j])).norm());
    }
  return worst;
}

TEST(DisplacementCells, BoundHoldsForEveryPairThatWasWithinACellSide) {
  const double cell = 0.012;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    Field f = randomField(seed, 0.02 * static_cast<double>(seed), 2e-4);
    DisplacementCells cells;
    cells.build(f.atBuild, f.lost, cell);
    const double bound = std::sqrt(cells.closingBound2(f.now, f.atBuild, f.lost));
    // Beads closer than a cell side lie in the same or neighbouring cells.
    const double brute = bruteClosing(f, cell);
    std::printf("seed %d: %zu cells, bound %.3f mm, largest closing within a side %.3f mm\n",
                static_cast<int>(seed), cells.cellCount(), 1e3 * bound, 1e3 * brute);
    EXPECT_GE(bound, brute);
    // Not wildly loose: the jumps (4 mm) and the shear across two cells set it.
    EXPECT_LT(bound, brute + 2.0 * 0.02 * static_cast<double>(seed) * 2.0 * cell + 4 * 2e-4);
  }
}

TEST(DisplacementCells, RigidTranslationClosesNothingAndLostBeadsCount) {
  Field f = randomField(9, 0.0, 0.0);
  for (std::size_t i = 0; i < f.now.size(); ++i)
    f.now[i] = f.atBuild[i] + Eigen::Vector3d(0.003, -0.001, 0.002);
  DisplacementCells cells;
  cells.build(f.atBuild, f.lost, 0.012);
  // Zero but for the rounding of x + u - x (1e-17 m against the skin's 2e-3).
  EXPECT_LT(std::sqrt(cells.closingBound2(f.now, f.atBuild, f.lost)), 1e-16);
  // A bead retired after the build is left out, wherever it went; one in play is not.
  f.now[10] += Eigen::Vector3d(1.0, 0.0, 0.0);
  f.lost[10] = 1;
  EXPECT_LT(std::sqrt(cells.closingBound2(f.now, f.atBuild, f.lost)), 1e-16);
  f.lost[10] = 0;
  EXPECT_GT(std::sqrt(cells.closingBound2(f.now, f.atBuild, f.lost)), 0.999);
}

TEST(DisplacementCells, NonFiniteOrFarBuildPositionsAreBinnedNowhere) {
  // A checkpoint may hold any bytes: beads at NaN, infinity or beyond the broadphase's reach get
  // no cell (no undefined conversion to an integer key), the others still do.
  Field f = randomField(4, 0.0, 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  f.atBuild[0] = Eigen::Vector3d(0.01, nan, 0.02);
  f.atBuild[1] = Eigen::Vector3d(std::numeric_limits<double>::infinity(), 0.0, 0.0);
  f.atBuild[2] = Eigen::Vector3d(0.0, 0.0, -1e9);
  f.now = f.atBuild;
  DisplacementCells cells;
  cells.build(f.atBuild, f.lost, 0.012);
  EXPECT_GT(cells.cellCount(), 100u);
  f.now[5] += Eigen::Vector3d(0.0, 0.001, 0.0);
  EXPECT_NEAR(std::sqrt(cells.closingBound2(f.now, f.atBuild, f.lost)), 0.001, 1e-12);
}

// World skips evaluating the bound while its last value plus 2 sqrt(3) L stays below the skin, L
// being the farthest any bead moved since (World::listExpired). Beads moved by up to L in random
// directions (and a few by exactly L along a diagonal, the worst case of the componentwise boxes)
// never raise the bound by more.
TEST(DisplacementCells, BoundGrowsByAtMostTwoRootThreeTimesTheFarthestMove) {
  const double cell = 0.012;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    Field f = randomField(seed, 0.01 * static_cast<double>(seed), 1e-4);
    DisplacementCells cells;
    cells.build(f.atBuild, f.lost, cell);
    const double before = std::sqrt(cells.closingBound2(f.now, f.atBuild, f.lost));
    std::mt19937_64 rng(seed + 100);
    std::uniform_real_distribution<double> unit(-1.0, 1.0), length(0.0, 1.0);
    const double farthest = 1e-4 * static_cast<double>(seed);
    std::vector<Eigen::Vector3d> later = f.now;
    double moved = 0.0;
    for (std::size_t i = 0; i < later.size(); ++i) {
      Eigen::Vector3d dir(unit(rng), unit(rng), unit(rng));
      if (i % 97 == 0) dir = Eigen::Vector3d(1.0, 1.0, 1.0) * (i % 194 == 0 ? 1.0 : -1.0);
      const double len = i % 97 == 0 ? farthest : farthest * length(rng);
      later[i] += len * dir.normalized();
      moved = std::max(moved, (later[i] - f.now[i]).norm());
    }
    const double after = std::sqrt(cells.closingBound2(later, f.atBuild, f.lost));
    const double limit = before + 2.0 * std::sqrt(3.0) * moved;
    std::printf("seed %d: bound %.4f -> %.4f mm, beads moved <= %.4f mm, limit %.4f mm\n",
                static_cast<int>(seed), 1e3 * before, 1e3 * after, 1e3 * moved, 1e3 * limit);
    EXPECT_LE(after, limit * (1.0 + 1e-12));
    EXPECT_GT(after, before);  // the moves do open the boxes
  }
}

// The pair test (VerletCriterion::RelativePairs) on beads of radii 0.9-1 r at random in a cube,
// a list with a 3 mm skin and a far limit of 1.5 skins.
constexpr double kSkin = 3e-3, kFar = 1.5 * kSkin;

struct PairField {
  Field f;
  std::vector<double> radius;
  double cell = 0.0;
};

/// 4 000 beads at random in a 0.1 m cube (some overlapping: listed pairs), displaced by shear
/// bands: x moves by amplitude sin(2 pi y / 15 mm), plus a jitter of up to 0.1 mm a component.
/// Every displacement stays below the far limit (World builds the list again before any bead
/// reaches it).
PairField pairField(std::uint64_t seed, double amplitude) {
  PairField p;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> box(0.0, 0.1), unit(-1.0, 1.0), size(0.9, 1.0);
  for (int i = 0; i < 4000; ++i) {
    const Eigen::Vector3d x(box(rng), box(rng), box(rng));
    const Eigen::Vector3d d =
        Eigen::Vector3d(amplitude * std::sin(2.0 * M_PI * x.y() / 0.015), 0.0, 0.0) +
        1e-4 * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
    p.f.atBuild.push_back(x);
    p.f.now.push_back(x + d);
    p.f.lost.push_back(0);
    p.radius.push_back(size(rng) * kBeadRadius);
  }
  p.cell = 2.0 * kBeadRadius + 2.0 * kFar;
  return p;
}

/// Pairs the list left out (r_i + r_j + skin or more apart at the build) that touch at `now`.
long leftOutTouching(const PairField& p, const std::vector<Eigen::Vector3d>& now) {
  long count = 0;
  const Field& f = p.f;
  for (std::size_t i = 0; i < now.size(); ++i)
    for (std::size_t j = i + 1; j < now.size(); ++j) {
      if (f.lost[i] || f.lost[j]) continue;
      const double reach = p.radius[i] + p.radius[j];
      if ((f.atBuild[i] - f.atBuild[j]).norm() < reach + kSkin) continue;  // listed
      if ((now[i] - now[j]).norm() < reach) ++count;
    }
  return count;
}

// The verdict is brute force's, at every watch level: expired exactly when a pair the list left
// out touches. The fields range from no such pair to many.
TEST(DisplacementCells, PairTestExpiresExactlyWhenAPairTheListLeftOutTouches) {
  int expired = 0, kept = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    PairField p = pairField(seed, 0.6e-3 * static_cast<double>(seed));
    const long touching = leftOutTouching(p, p.f.now);
    for (const double watch : {0.25, 0.75, 1.0}) {
      DisplacementCells cells;
      cells.build(p.f.atBuild, p.f.lost, p.radius, p.cell);
      const DisplacementCells::Slack s =
          cells.evaluatePairs(p.f.now, p.f.atBuild, p.f.lost, kSkin, watch * kSkin, kFar);
      EXPECT_EQ(s.expired, touching > 0) << "seed " << seed << ", watch " << watch;
      if (!s.expired) {
        EXPECT_GT(s.pairs, 0.0);
        EXPECT_GE(s.boxes, (1.0 - watch) * kSkin / (2.0 * std::sqrt(3.0)) * (1.0 - 1e-6));
      }
      // The measure alone gives the same verdict on the same positions.
      EXPECT_EQ(cells.measureWatched(p.f.now, p.f.lost).expired, s.expired);
    }
    std::printf("seed %d: %ld pairs left out touch\n", static_cast<int>(seed), touching);
    (touching > 0 ? expired : kept) += 1;
  }
  EXPECT_GT(expired, 0);
  EXPECT_GT(kept, 0);
}

// What World relies on between evaluations: beads moved by less than the slack for the boxes
// leave every pair that could touch among the watched ones, so a measure alone finds exactly the
// left-out pairs that touch; moved by less than both slacks, none touches.
TEST(DisplacementCells, PairTestSlacksHoldForMovesWithinThem) {
  int fields = 0, touchedAfterMoves = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    PairField p = pairField(seed, 0.3e-3 * static_cast<double>(seed));
    if (leftOutTouching(p, p.f.now) > 0) continue;  // expired already: no slack to test
    ++fields;
    DisplacementCells cells;
    cells.build(p.f.atBuild, p.f.lost, p.radius, p.cell);
    const DisplacementCells::Slack s =
        cells.evaluatePairs(p.f.now, p.f.atBuild, p.f.lost, kSkin, 0.75 * kSkin, kFar);
    ASSERT_FALSE(s.expired);
    std::mt19937_64 rng(seed + 200);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    for (const double move : {std::min(s.boxes, s.pairs), s.boxes}) {
      std::vector<Eigen::Vector3d> later = p.f.now;
      for (std::size_t i = 0; i < later.size(); ++i) {
        Eigen::Vector3d dir(unit(rng), unit(rng), unit(rng));
        if (i % 3 == 0) dir = Eigen::Vector3d(1.0, 1.0, 1.0) * (i % 2 == 0 ? 1.0 : -1.0);
        later[i] += 0.999 * move * dir.normalized();
      }
      const long touching = leftOutTouching(p, later);
      const bool withinBoth = move == std::min(s.boxes, s.pairs);
      if (withinBoth) {
        EXPECT_EQ(touching, 0) << "seed " << seed;
      }
      EXPECT_EQ(cells.measureWatched(later, p.f.lost).expired, touching > 0) << "seed " << seed;
      if (!withinBoth) touchedAfterMoves += touching > 0 ? 1 : 0;
      std::printf("seed %d: slacks %.4f / %.4f mm, moves %.4f mm: %ld left-out pairs touch\n",
                  static_cast<int>(seed), 1e3 * s.boxes, 1e3 * s.pairs, 1e3 * move, touching);
    }
  }
  EXPECT_GE(fields, 3);
  EXPECT_GT(touchedAfterMoves, 0);  // the larger moves do bring left-out pairs into contact
  // A watched bead whose position is not a number ends the list.
  PairField p = pairField(8, 2.4e-3);
  DisplacementCells cells;
  cells.build(p.f.atBuild, p.f.lost, p.radius, p.cell);
  cells.evaluatePairs(p.f.now, p.f.atBuild, p.f.lost, kSkin, 0.75 * kSkin, kFar);
  ASSERT_GT(cells.watchedPairs(), 0u);
  std::vector<Eigen::Vector3d> broken = p.f.now;
  for (auto& x : broken) x.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(cells.measureWatched(broken, p.f.lost).expired);
}

/// Pairs in contact (closer than r_i + r_j), by a sweep along x independent of the engine.
long contactsBySweep(const ParticleStore& p) {
  std::vector<std::size_t> order(p.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return p.position[a].x() < p.position[b].x(); });
  const double rMax = *std::max_element(p.radius.begin(), p.radius.end());
  long count = 0;
  for (std::size_t a = 0; a < order.size(); ++a)
    for (std::size_t b = a + 1; b < order.size(); ++b) {
      const std::size_t i = order[a], j = order[b];
      if (p.position[j].x() - p.position[i].x() >= 2.0 * rMax) break;
      const double cut = p.radius[i] + p.radius[j];
      if ((p.position[i] - p.position[j]).squaredNorm() < cut * cut) ++count;
    }
  return count;
}

/// No gravity, no walls, a time step of 20 us, and the given Verlet criterion.
WorldSettings freeSpace(VerletCriterion criterion = WorldSettings{}.verletCriterion) {
  WorldSettings s;
  s.gravity.setZero();
  s.timeStep = 2.0e-5;
  s.verletCriterion = criterion;
  return s;
}

/// Six beads of the study's radius at rest in a row along x, `gap` apart (unit: m).
void addRow(World& w, const MaterialSet& ms, double gap) {
  for (int i = 0; i < 6; ++i)
    w.particles().add(Eigen::Vector3d(i * (2.0 * kBeadRadius + gap), 0.0, 0.0), kBeadRadius,
                      ms.particle.density);
}

struct ShearRun {
  long builds = 0, steps = 0, mismatches = 0, contacts = 0;
  World::BoundTests tests;
  std::uint64_t hash = 0;
};

/// By default a block of 8 x 24 x 8 beads (a cubic lattice 2 % wider than the beads, jittered)
/// sheared along x at 15 /s (+-1.1 m/s at its faces) with random velocities of up to 0.1 m/s a
/// component, no gravity, no walls (rows, shear rate, random speed and lattice spacing are the
/// last arguments but the near list's skin); each step the engine's contact count against the
/// sweep's.
ShearRun shearedBlock(VerletCriterion criterion, bool skipBoundEvaluations = true,
                      double pairWatchInSkins = WorldSettings{}.pairWatchInSkins, int rows = 24,
                      double shearRate = 15.0, double jiggle = 0.1, double spacingInRadii = 2.04,
                      double nearSkinInSkins = WorldSettings{}.nearSkinInSkins) {
  MaterialSet ms = studyMeasuredSet();
  WorldSettings s = freeSpace(criterion);
  s.skipBoundEvaluations = skipBoundEvaluations;
  s.pairWatchInSkins = pairWatchInSkins;
  s.nearSkinInSkins = nearSkinInSkins;
  World w(ms, s);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), size(0.95, 1.0);
  const double spacing = spacingInRadii * kBeadRadius;
  const double middle = 0.5 * (rows - 1) * spacing;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < rows; ++j)
      for (int k = 0; k < 8; ++k) {
        const Eigen::Vector3d x = spacing * Eigen::Vector3d(i, j, k) +
                                  0.01 * kBeadRadius * Eigen::Vector3d(unit(rng), unit(rng), 0);
        const Eigen::Vector3d v = Eigen::Vector3d(shearRate * (x.y() - middle), 0.0, 0.0) +
                                  jiggle * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
        w.particles().add(x, size(rng) * kBeadRadius, ms.particle.density, v);
      }
  ShearRun run;
  for (int step = 0; step < 2000; ++step) {
    w.step();
    // Read through the const accessor: the other tells the world beads may have been moved.
    const long brute = contactsBySweep(std::as_const(w).particles());
    run.contacts += brute;
    if (brute != w.diagnostics().contactsPP && run.mismatches++ < 5)
      ADD_FAILURE() << "step " << step << ": engine evaluated " << w.diagnostics().contactsPP
                    << " contacts, the sweep finds " << brute;
  }
  run.builds = w.diagnostics().listBuilds;
  run.steps = 2000;
  run.tests = w.boundTests();
  run.hash = stateHash(std::as_const(w).particles());
  return run;
}

TEST(VerletCriterion, RelativeDisplacementMissesNoContactAndBuildsLessOften) {
  const ShearRun relative = shearedBlock(VerletCriterion::RelativeDisplacement);
  const ShearRun half = shearedBlock(VerletCriterion::HalfSkin);
  std::printf(
      "sheared block: relative criterion %ld builds (%.1f steps a build), half skin %ld (%.1f); "
      "contacts %ld / %ld\n",
      relative.builds, double(relative.steps) / relative.builds, half.builds,
      double(half.steps) / half.builds, relative.contacts, half.contacts);
  EXPECT_EQ(relative.mismatches, 0);
  EXPECT_EQ(half.mismatches, 0);
  EXPECT_GT(relative.contacts, 2000);  // the beads do collide
  // The block's faces move 2.2 m/s apart, beads a cell apart about 0.2 m/s: lists last
  // several times longer.
  EXPECT_LT(2 * relative.builds, half.builds);
}

// Skipping the bound's evaluation while it is known to be below the skin changes no decision: the
// same builds at the same steps (the same trajectory, bit for bit), for fewer evaluations.
TEST(VerletCriterion, SkippedBoundEvaluationsChangeNoDecision) {
  const ShearRun skipping = shearedBlock(VerletCriterion::RelativeDisplacement, true);
  const ShearRun every = shearedBlock(VerletCriterion::RelativeDisplacement, false);
  std::printf(
      "sheared block: bound evaluated %ld times, %ld tests skipped (%ld builds); without "
      "skipping %ld evaluations (%ld builds)\n",
      skipping.tests.evaluations, skipping.tests.skips, skipping.builds, every.tests.evaluations,
      every.builds);
  EXPECT_EQ(skipping.mismatches, 0);
  EXPECT_EQ(skipping.builds, every.builds);
  EXPECT_EQ(skipping.hash, every.hash);
  EXPECT_EQ(every.tests.skips, 0);
  EXPECT_GT(skipping.tests.skips, 0);
  EXPECT_EQ(skipping.tests.evaluations + skipping.tests.skips, every.tests.evaluations);
  EXPECT_LT(skipping.tests.evaluations, every.tests.evaluations);
}

/// A gas: 8 x 8 x 8 beads on a lattice of 2.6 radii (gaps of 1.9 mm, under the skin), at random
/// velocities of up to 0.5 m/s a component, unsheared. Neighbours do not move together, and the
/// far limit (4.5 mm, some 300 steps at the fastest beads) is far off.
ShearRun beadGas(VerletCriterion criterion, double pairWatchInSkins,
                 double nearSkinInSkins = WorldSettings{}.nearSkinInSkins) {
  return shearedBlock(criterion, true, pairWatchInSkins, 8, 0.0, 0.5, 2.6, nearSkinInSkins);
}

// The near list passes over candidates that cannot touch before its next build: the same
// contacts at every step (against the sweep's), the same list builds and the same bits as
// reading every candidate, for fewer candidates read. In a sheared block of 8 x 48 x 8 beads
// (neighbours move together, 2.3 m/s at the faces; two force blocks of about 1 536 rows, so
// two of the pair loop's chunks each) and in the gas (they do not), at a thin and a thick
// near skin.
TEST(NearList, SameContactsAndBitsAsReadingEveryCandidate) {
  const double watch = WorldSettings{}.pairWatchInSkins;
  struct Case {
    const char* name;
    ShearRun every, thin, standard, thick;
  };
  const auto block = [&](double near) {
    return shearedBlock(VerletCriterion::RelativePairs, true, watch, 48, 15.0, 0.1, 2.04, near);
  };
  const auto gas = [&](double near) {
    return beadGas(VerletCriterion::RelativePairs, watch, near);
  };
  const double standard = WorldSettings{}.nearSkinInSkins;
  for (const Case& c : {Case{"sheared block", block(0.0), block(0.05), block(standard), block(0.9)},
                        Case{"bead gas", gas(0.0), gas(0.05), gas(standard), gas(0.9)}}) {
    SCOPED_TRACE(c.name);
    std::printf(
        "%s: candidates read per step %.1f (every one), %.1f / %.1f / %.1f with a near skin of "
        "0.05 / %.2f / 0.9 skins; near lists built at %ld / %ld / %ld of %ld steps\n",
        c.name, double(c.every.tests.nearScanned) / c.every.steps,
        double(c.thin.tests.nearScanned) / c.thin.steps,
        double(c.standard.tests.nearScanned) / c.standard.steps,
        double(c.thick.tests.nearScanned) / c.thick.steps, standard, c.thin.tests.nearBuilds,
        c.standard.tests.nearBuilds, c.thick.tests.nearBuilds, c.every.steps);
    EXPECT_EQ(c.every.tests.nearBuilds, 0);
    EXPECT_GT(c.every.contacts, 500);
    for (const ShearRun* r : {&c.thin, &c.standard, &c.thick}) {
      EXPECT_EQ(r->mismatches, 0);
      EXPECT_EQ(r->contacts, c.every.contacts);
      EXPECT_EQ(r->builds, c.every.builds);
      EXPECT_EQ(r->hash, c.every.hash);
      EXPECT_GE(r->tests.nearBuilds, r->builds);  // at least once a Verlet list
      EXPECT_LT(r->tests.nearBuilds, r->steps);
      EXPECT_LT(r->tests.nearScanned, c.every.tests.nearScanned);
    }
    // A thinner near skin is built again more often (the drifts close it sooner).
    EXPECT_GT(c.thin.tests.nearBuilds, c.thick.tests.nearBuilds);
  }
}

// A bead moved by hand (through World::particles()) into a listed partner that was not near
// at the near list's build, by less than it takes to build the Verlet list again: the near list
// is built afresh and the contact is seen.
TEST(NearList, BeadMovedByHandIsSeen) {
  MaterialSet ms = studyMeasuredSet();
  const WorldSettings s = freeSpace(VerletCriterion::RelativePairs);
  World w(ms, s);
  // Gaps of 2 mm: under the skin (the pairs are listed), over the near skin (not near).
  const double gap = 2.0e-3;
  ASSERT_LT(gap, s.skin);
  ASSERT_GT(gap, s.nearSkinInSkins * s.skin);
  addRow(w, ms, gap);
  for (int k = 0; k < 3; ++k) w.step();
  ASSERT_EQ(w.diagnostics().listBuilds, 1);
  ASSERT_EQ(w.neighbors().pairCount(), 5u);
  const long nearBuilds = w.boundTests().nearBuilds;
  EXPECT_EQ(nearBuilds, 1);                     // the beads are at rest: the near list holds
  w.particles().position[2].x() += gap + 1e-4;  // 0.1 mm into bead 3
  w.step();
  ASSERT_EQ(w.diagnostics().listBuilds, 1);  // the Verlet list holds, its pair 2-3 with it
  EXPECT_EQ(w.boundTests().nearBuilds, nearBuilds + 1);
  EXPECT_EQ(w.diagnostics().contactsPP, 1);
  EXPECT_EQ(contactsBySweep(std::as_const(w).particles()), 1);
}

TEST(NearList, SkinOutsideItsRangeIsRefused) {
  MaterialSet ms = studyMeasuredSet();
  for (double near : {-0.1, 1.0, std::nan("")}) {
    WorldSettings s;
    s.nearSkinInSkins = near;
    EXPECT_THROW(World(ms, s), std::invalid_argument) << near;
  }
}

// The pair test builds the list only once a pair it left out touches: no contact missed, and
// fewer builds than the bound alone, which must assume the worst of each cell pair.
TEST(VerletCriterion, PairTestMissesNoContactAndBuildsLessOften) {
  const double watch = WorldSettings{}.pairWatchInSkins;
  const ShearRun pairs = beadGas(VerletCriterion::RelativePairs, watch);
  const ShearRun relative = beadGas(VerletCriterion::RelativeDisplacement, watch);
  std::printf(
      "bead gas: pair test %ld builds (%ld as a pair touched, %ld at the far limit), bound "
      "alone %ld (%ld at the far limit); contacts %ld / %ld\n",
      pairs.builds, pairs.tests.touchBuilds, pairs.tests.farBuilds, relative.builds,
      relative.tests.farBuilds, pairs.contacts, relative.contacts);
  EXPECT_EQ(pairs.mismatches, 0);
  EXPECT_EQ(relative.mismatches, 0);
  EXPECT_GT(pairs.contacts, 500);
  EXPECT_GT(pairs.tests.touchBuilds, 0);
  EXPECT_LT(pairs.builds, relative.builds);
}

// The step at which the pair test builds the list depends only on the beads: whatever its watch
// level (and so its evaluations and measures in between), the same builds and the same bits.
TEST(VerletCriterion, PairTestBuildsAtTheSameStepsWhateverItsWatchLevel) {
  const ShearRun low = beadGas(VerletCriterion::RelativePairs, 0.25);
  const ShearRun mid = beadGas(VerletCriterion::RelativePairs, 0.75);
  const ShearRun top = beadGas(VerletCriterion::RelativePairs, 1.0);
  std::printf(
      "bead gas, pair test watching at 0.25 / 0.75 / 1 skin: %ld / %ld / %ld builds, %ld / %ld / "
      "%ld evaluations, %ld / %ld / %ld measures alone, %ld / %ld / %ld bead pairs examined\n",
      low.builds, mid.builds, top.builds, low.tests.evaluations, mid.tests.evaluations,
      top.tests.evaluations, low.tests.pairMeasures, mid.tests.pairMeasures, top.tests.pairMeasures,
      low.tests.pairsExamined, mid.tests.pairsExamined, top.tests.pairsExamined);
  EXPECT_EQ(low.mismatches + mid.mismatches + top.mismatches, 0);
  EXPECT_GT(mid.tests.touchBuilds, 0);
  EXPECT_EQ(low.builds, mid.builds);
  EXPECT_EQ(top.builds, mid.builds);
  EXPECT_EQ(low.hash, mid.hash);
  EXPECT_EQ(top.hash, mid.hash);
  // The schedules did differ: more pairs watched at the lower level, more evaluations at the top.
  EXPECT_GT(low.tests.pairsExamined, mid.tests.pairsExamined);
  EXPECT_GT(top.tests.evaluations, low.tests.evaluations);
}

// A bead grown by hand (through World::particles()) into a bead the list left out: the pair
// test assumed the build's radii, so the next step builds the list again.
TEST(VerletCriterion, BeadGrownByHandIsSeenByThePairTest) {
  MaterialSet ms = studyMeasuredSet();
  const WorldSettings s = freeSpace(VerletCriterion::RelativePairs);
  World w(ms, s);
  const double gap = 3.5e-3;
  addRow(w, ms, gap);
  w.step();
  w.step();
  ASSERT_EQ(w.diagnostics().listBuilds, 1);
  ASSERT_EQ(w.neighbors().pairCount(), 0u);
  w.particles().radius[2] += gap + 1e-4;  // no bead moved: only the radius reaches bead 3
  w.step();
  EXPECT_EQ(w.diagnostics().listBuilds, 2);
  EXPECT_EQ(w.diagnostics().contactsPP, 2);  // beads 1 and 3
  EXPECT_EQ(contactsBySweep(std::as_const(w).particles()), 2);
}

// A bead moved by hand between steps (through World::particles()) is not covered by the drifts
// the skipping counts: the next test evaluates the bound. Here a bead is put into contact with
// one that was farther than the skin at the build, by a move shorter than the largest allowed
// displacement, right after a build (when the bound is known to be zero).
TEST(VerletCriterion, BeadMovedByHandIsSeenByTheNextListTest) {
  MaterialSet ms = studyMeasuredSet();
  const WorldSettings s = freeSpace();
  World w(ms, s);
  // A row along x with gaps of 3.5 mm (more than the skin, less than the largest displacement
  // before a rebuild, 1.5 skins), at rest.
  const double gap = 3.5e-3;
  addRow(w, ms, gap);
  w.step();
  w.step();
  ASSERT_EQ(w.diagnostics().listBuilds, 1);
  ASSERT_EQ(w.diagnostics().contactsPP, 0);
  ASSERT_EQ(w.neighbors().pairCount(), 0u);  // the gaps are wider than the skin
  // Bead 2 moved 0.1 mm into bead 3, by gap + 0.1 mm (past half the skin: the list is tested).
  w.particles().position[2].x() += gap + 1e-4;
  w.step();
  EXPECT_EQ(w.diagnostics().listBuilds, 2);
  EXPECT_EQ(w.diagnostics().contactsPP, 1);
  EXPECT_EQ(contactsBySweep(std::as_const(w).particles()), 1);
}

// Two rigid blocks (6 x 6 x 6 beads each, at rest inside) closing head-on at 1 m/s, their
// faces 3 mm apart with a cell boundary between them, so that no cell holds beads of both: only
// the bound over neighbouring cells sees them close in. The list must be built again before they
// touch.
TEST(VerletCriterion, BlocksClosingAcrossACellBoundaryAreSeen) {
  MaterialSet ms = studyMeasuredSet();
  const WorldSettings s = freeSpace();
  World w(ms, s);
  const double r = kBeadRadius, spacing = 2.04 * r;
  const double cell = 2.0 * r + 2.0 * kFarDisplacementInSkins * s.skin;  // World's cell side
  const double boundary = 3.0 * cell, gap = 3.0e-3;
  for (int side = 0; side < 2; ++side)
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j)
        for (int k = 0; k < 6; ++k) {
          const double x = side == 0 ? boundary - 0.5 * gap - r - i * spacing
                                     : boundary + 0.5 * gap + r + i * spacing;
          const Eigen::Vector3d at(x, (j + 0.5) * spacing, (k + 0.5) * spacing);
          w.particles().add(at, r, ms.particle.density,
                            Eigen::Vector3d(side == 0 ? 0.5 : -0.5, 0.0, 0.0));
        }
  long mismatches = 0, contacts = 0;
  for (int step = 0; step < 300; ++step) {
    w.step();
    const long brute = contactsBySweep(std::as_const(w).particles());
    contacts += brute;
    if (brute != w.diagnostics().contactsPP && mismatches++ < 5)
      ADD_FAILURE() << "step " << step << ": engine evaluated " << w.diagnostics().contactsPP
                    << " contacts, the sweep finds " << brute;
  }
  std::printf("closing blocks: %ld list builds, %ld contacts over 300 steps\n",
              w.diagnostics().listBuilds, contacts);
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(contacts, 36 * 100);  // the faces' 36 pairs meet at step 150 and stay in contact
  EXPECT_GE(w.diagnostics().listBuilds, 2);
}

}  // namespace
}  // namespace discsim
