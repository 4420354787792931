// SPDX-License-Identifier: MIT
// Filling the pan: the lowest N lattice sites, apart and clear of the walls, numbered along a
// space-filling curve, the same for the same seed.
#include "physics/filling.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace discsim {
namespace {

constexpr double kR = 3.175e-3;  // bead radius (unit: m)
constexpr double kGap = 0.10;    // lattice spacing 2 r (1 + gap)

DiscGeometry pan(double inclinationDeg) {
  DiscSpec s;
  s.radius = 0.175;
  s.depth = 0.20;
  s.inclination = inclinationDeg * std::acos(-1.0) / 180.0;
  return DiscGeometry(s);
}

TEST(FillPan, BeadsAreApartAndClearOfTheWalls) {
  const DiscGeometry disc = pan(50.0);
  const long n = beadsForFillDegree(0.05, disc.spec(), 0.6, 2.0 * kR);
  const std::vector<Eigen::Vector3d> x = fillPan(disc, n, kR, kGap, 7);
  ASSERT_EQ(static_cast<long>(x.size()), n);
  double closest = std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j)
      closest = std::min(closest, (x[i] - x[j]).norm());
  // Neighbouring sites are 2 r (1 + gap) apart and each moves by less than 0.45 gap r.
  EXPECT_GE(closest, 2.0 * kR * (1.0 + 0.1 * kGap));
  std::array<WallContact, kDiscFeatureCount> contacts;
  for (const Eigen::Vector3d& p : x) ASSERT_EQ(disc.contacts(p, kR, contacts), 0);
}

// The beads fill the pan from its lowest point up: the same pan filled with more beads holds
// the fewer beads' sites (each within the two jitters) and the rest of its beads lie no lower
// than the highest of those.
TEST(FillPan, FewerBeadsAreTheLowestSitesOfMore) {
  for (const double ai : {35.0, 65.0}) {
    const DiscGeometry disc = pan(ai);
    const std::vector<Eigen::Vector3d> few = fillPan(disc, 900, kR, kGap, 1);
    const std::vector<Eigen::Vector3d> more = fillPan(disc, 2500, kR, kGap, 2);
    const double jitter = 0.45 * kGap * kR;  // the largest move of a site in each coordinate
    const double match = 2.0 * std::sqrt(3.0) * jitter;
    std::vector<char> matched(more.size(), 0);
    double highestFew = -std::numeric_limits<double>::max();
    for (const Eigen::Vector3d& p : few) {
      highestFew = std::max(highestFew, p.z());
      long hits = 0;
      for (std::size_t k = 0; k < more.size(); ++k)
        if ((more[k] - p).norm() <= match) {
          matched[k] = 1;
          ++hits;
        }
      ASSERT_EQ(hits, 1) << "AI " << ai;
    }
    double lowestRest = std::numeric_limits<double>::max();
    for (std::size_t k = 0; k < more.size(); ++k)
      if (!matched[k]) lowestRest = std::min(lowestRest, more[k].z());
    EXPECT_GE(lowestRest, highestFew - 2.0 * jitter) << "AI " << ai;
  }
}

// Consecutive beads are neighbours in space (a Z-order curve): the mean step along the numbering
// is a few lattice spacings, where a random numbering would step a good part of the pan.
TEST(FillPan, NumberingFollowsSpace) {
  const DiscGeometry disc = pan(50.0);
  const std::vector<Eigen::Vector3d> x = fillPan(disc, 4306, kR, kGap, 3);
  double sum = 0.0;
  for (std::size_t i = 1; i < x.size(); ++i) sum += (x[i] - x[i - 1]).norm();
  const double spacing = 2.0 * kR * (1.0 + kGap);
  EXPECT_LT(sum / static_cast<double>(x.size() - 1), 2.0 * spacing);
}

TEST(FillPan, SameSeedSameBeadsOtherSeedOtherJitter) {
  const DiscGeometry disc = pan(50.0);
  const std::vector<Eigen::Vector3d> a = fillPan(disc, 1000, kR, kGap, 11);
  const std::vector<Eigen::Vector3d> b = fillPan(disc, 1000, kR, kGap, 11);
  const std::vector<Eigen::Vector3d> c = fillPan(disc, 1000, kR, kGap, 12);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), c.size());
  long sameAsOther = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i], b[i]);
    if (a[i] == c[i]) ++sameAsOther;
    // The other seed moves the same site by less than two jitters.
    EXPECT_LT((a[i] - c[i]).norm(), 2.0 * std::sqrt(3.0) * 0.45 * kGap * kR);
  }
  EXPECT_EQ(sameAsOther, 0);
}

TEST(FillPan, TooManyBeadsNamesWhatThePanHolds) {
  const DiscGeometry disc = pan(50.0);
  try {
    fillPan(disc, 10'000'000, kR, kGap, 1);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("holds at most"), std::string::npos) << what;
    EXPECT_NE(what.find("10000000"), std::string::npos) << what;
  }
  EXPECT_TRUE(fillPan(disc, 0, kR, kGap, 1).empty());
}

}  // namespace
}  // namespace discsim
