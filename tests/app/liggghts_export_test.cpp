// `discsim export liggghts`: the pan mesh coincides with discsim's analytic pan, and the deck
// carries the case's beads, materials, time step and rotation. When a `liggghts` executable is
// on PATH, the exported deck is also run for a few hundred steps.
#include "liggghts_export.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "app_test_util.h"
#include "physics/disc_geometry.h"
#include "physics/filling.h"

namespace discsim {
namespace {

namespace fs = std::filesystem;

using testutil::slurp;
using testutil::TempDir;

/// The deck's command lines (comments dropped, '&' continuations joined), split into words.
std::vector<std::vector<std::string>> deckCommands(const std::string& text) {
  std::vector<std::vector<std::string>> commands;
  std::istringstream in(text);
  std::string line, pending;
  while (std::getline(in, line)) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    pending += " " + line;
    const auto last = pending.find_last_not_of(" \t");
    if (last != std::string::npos && pending[last] == '&') {
      pending.erase(last);
      continue;
    }
    std::istringstream words(pending);
    std::vector<std::string> command{std::istream_iterator<std::string>(words), {}};
    if (!command.empty()) commands.push_back(command);
    pending.clear();
  }
  return commands;
}

/// The commands whose first words are `head` (e.g. {"fix", "m1"}).
std::vector<std::string> findCommand(const std::vector<std::vector<std::string>>& commands,
                                     const std::vector<std::string>& head) {
  for (const auto& c : commands)
    if (c.size() >= head.size() && std::equal(head.begin(), head.end(), c.begin())) return c;
  return {};
}

/// The word after `key` in a command, as a number.
double after(const std::vector<std::string>& command, const std::string& key, int offset = 1) {
  for (std::size_t k = 0; k + offset < command.size(); ++k)
    if (command[k] == key) return std::stod(command[k + offset]);
  ADD_FAILURE() << "no '" << key << "' in the command";
  return std::nan("");
}

void expectRel(double got, double want, double tol, const std::string& what) {
  EXPECT_LE(std::abs(got - want), tol * std::abs(want))
      << what << ": got " << got << ", want " << want;
}

struct StlFacet {
  Eigen::Vector3d normal;
  std::array<Eigen::Vector3d, 3> v;
};

std::vector<StlFacet> readAsciiStl(const fs::path& file) {
  std::ifstream in(file);
  std::string word;
  std::vector<StlFacet> facets;
  in >> word;
  EXPECT_EQ(word, "solid");
  std::getline(in, word);
  while (in >> word && word == "facet") {
    StlFacet f;
    in >> word;  // normal
    EXPECT_EQ(word, "normal");
    in >> f.normal.x() >> f.normal.y() >> f.normal.z() >> word >> word;  // outer loop
    for (auto& v : f.v) {
      in >> word;
      EXPECT_EQ(word, "vertex");
      in >> v.x() >> v.y() >> v.z();
    }
    in >> word >> word;  // endloop endfacet
    EXPECT_EQ(word, "endfacet");
    facets.push_back(f);
  }
  EXPECT_EQ(word, "endsolid");
  return facets;
}

DiscCase studyCase() {
  DiscCase c;  // the study's centre point: FD 5 %, AI 50 deg, RS 20 rpm, measured parameters
  c.disc.origin = Eigen::Vector3d(0.01, -0.02, 0.03);  // off the world origin on purpose
  return c;
}

void checkPanStl(const LiggghtsExportOptions& options) {
  TempDir dir("liggghts-stl");
  const DiscCase c = studyCase();
  const int segments = options.segments;
  exportLiggghts(c, 1.0, dir.path(), options);
  const auto facets = readAsciiStl(dir.path() / "pan.stl");
  const DiscGeometry g(c.disc);
  const double R = c.disc.radius, L = c.disc.depth;
  const double eps = 1e-12;
  ASSERT_GT(facets.size(), 2u * segments);

  double baseArea = 0.0, rimArea = 0.0, longestEdge = 0.0, smallestAngle = 10.0;
  std::size_t baseFacets = 0, rimFacets = 0;
  for (const StlFacet& f : facets) {
    EXPECT_NEAR(f.normal.norm(), 1.0, 1e-12);
    const Eigen::Vector3d cross = (f.v[1] - f.v[0]).cross(f.v[2] - f.v[0]);
    // Vertex order agrees with the normal (counter-clockwise seen from inside).
    EXPECT_GT(cross.normalized().dot(f.normal), 1.0 - 1e-9);
    bool onBase = true;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d l = g.toPan(f.v[k]);
      EXPECT_LE(std::hypot(l.x(), l.y()), R * (1 + eps));
      EXPECT_GE(l.z(), -eps);
      EXPECT_LE(l.z(), L * (1 + eps));
      onBase = onBase && std::abs(l.z()) < eps;
      centroid += l / 3.0;
      longestEdge = std::max(longestEdge, (f.v[(k + 1) % 3] - f.v[k]).norm());
      const Eigen::Vector3d a = f.v[(k + 1) % 3] - f.v[k], b = f.v[(k + 2) % 3] - f.v[k];
      smallestAngle = std::min(smallestAngle, std::acos(a.normalized().dot(b.normalized())));
    }
    if (onBase) {
      ++baseFacets;
      baseArea += 0.5 * cross.norm();
      EXPECT_GT(f.normal.dot(g.axis()), 1.0 - 1e-12) << "base normal is +e3 (into the pan)";
    } else {
      ++rimFacets;
      rimArea += 0.5 * cross.norm();
      const Eigen::Vector3d inward =
          -(centroid.x() * g.across() + centroid.y() * g.upSlope()).normalized();
      EXPECT_GT(f.normal.dot(inward), std::cos(std::numbers::pi / segments) - 1e-12)
          << "rim normal points to the axis";
      EXPECT_NEAR(f.normal.dot(g.axis()), 0.0, 1e-12);
      // Rim facets span the rim's radius: every vertex is on the circle R.
      for (const auto& v : f.v) {
        const Eigen::Vector3d l = g.toPan(v);
        EXPECT_NEAR(std::hypot(l.x(), l.y()), R, 1e-12);
      }
    }
  }
  // The base tiles the inscribed 180-gon exactly (no gaps, no overlaps), the rim its prism.
  const double polygonArea = 0.5 * segments * R * R * std::sin(2.0 * std::numbers::pi / segments);
  expectRel(baseArea, polygonArea, 1e-9, "base area");
  expectRel(rimArea, segments * 2.0 * R * std::sin(std::numbers::pi / segments) * L, 1e-9,
            "rim area");
  EXPECT_GE(baseFacets, static_cast<std::size_t>(segments));
  EXPECT_GE(rimFacets, 2u * segments);
  // Fine facets: no edge much longer than the facet size or the pitch, and no slivers.
  const double pitch = 2.0 * std::numbers::pi * R / segments;
  EXPECT_LT(longestEdge, 2.0 * std::max(options.facetSize, pitch));
  EXPECT_GT(smallestAngle * 180.0 / std::numbers::pi, 15.0);
}

TEST(LiggghtsExport, PanStlIsDiscsimsPanFacingInward) {
  SCOPED_TRACE("default: 180 segments, 20 mm rows and rings");
  checkPanStl({});
}

TEST(LiggghtsExport, PanStlWithSquareFacetsToo) {
  LiggghtsExportOptions options;
  options.segments = 90;
  options.facetSize = 0.0;  // rows and rings one pitch apart: 90 rings of about square facets
  checkPanStl(options);
}

TEST(LiggghtsExport, DeckCarriesTheCase) {
  TempDir dir("liggghts-deck");
  DiscCase c = studyCase();
  const double spinTime = 3.0;
  exportLiggghts(c, spinTime, dir.path());
  const std::string text = slurp(dir.path() / "in.discsim");
  const auto commands = deckCommands(text);
  const double dt = c.world.timeStep;

  EXPECT_EQ(findCommand(commands, {"atom_style", "granular"}).size(), 2u);
  EXPECT_EQ(findCommand(commands, {"units", "si"}).size(), 2u);
  const std::vector<std::string> law = {
      "gran", "model", "hertz", "tangential", "history", "rolling_friction", "cdt"};
  std::vector<std::string> pair = {"pair_style"};
  pair.insert(pair.end(), law.begin(), law.end());
  EXPECT_EQ(findCommand(commands, pair).size(), pair.size()) << text;
  const auto wall = findCommand(commands, {"fix", "wall", "all", "wall/gran"});
  ASSERT_FALSE(wall.empty());
  EXPECT_NE(std::search(wall.begin(), wall.end(), law.begin() + 1, law.end()), wall.end());
  EXPECT_EQ(
      findCommand(commands, {"fix", "cad", "all", "mesh/surface", "file", "pan.stl", "type", "2"})
          .size(),
      8u);

  // Beads: N = beadsForFillDegree, radius, density.
  const long n = beadsForFillDegree(c.fillFraction, c.disc, c.solidFraction, c.beadDiameter);
  EXPECT_EQ(n, 4306);
  const auto ins = findCommand(commands, {"fix", "ins", "all", "insert/pack"});
  ASSERT_FALSE(ins.empty());
  EXPECT_EQ(after(ins, "particles_in_region"), static_cast<double>(n));
  const auto pts = findCommand(commands, {"fix", "pts", "all", "particletemplate/sphere"});
  ASSERT_FALSE(pts.empty());
  expectRel(after(pts, "radius", 2), 0.5 * c.beadDiameter, 1e-15, "radius");
  expectRel(after(pts, "density", 2), c.materials.particle.density, 1e-15, "density");

  // Time step and run lengths: settling (the case's cap) then spinning.
  expectRel(after(findCommand(commands, {"timestep"}), "timestep"), dt, 1e-15, "timestep");
  std::vector<long> runs;
  for (const auto& cmd : commands)
    if (cmd[0] == "run") runs.push_back(std::stol(cmd.at(1)));
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0], std::lround(c.maxSettleTime / dt));
  EXPECT_EQ(runs[1], std::lround(spinTime / dt));

  // Materials: E = 2 G (1 + nu) per type, pp and pw pair matrices.
  const auto m1 = findCommand(commands, {"fix", "m1", "all", "property/global", "youngsModulus"});
  ASSERT_EQ(m1.size(), 8u);
  expectRel(std::stod(m1[6]), 2.0 * 1.0e6 * 1.22, 1e-15, "E glass");
  expectRel(std::stod(m1[7]), 2.0 * 7.0e10 * 1.30, 1e-15, "E steel");
  const auto m2 = findCommand(commands, {"fix", "m2", "all", "property/global", "poissonsRatio"});
  ASSERT_EQ(m2.size(), 8u);
  EXPECT_EQ(std::stod(m2[6]), 0.22);
  EXPECT_EQ(std::stod(m2[7]), 0.30);
  const auto pairMatrix = [&](const char* id, const char* name, double pp, double pw) {
    const auto cmd =
        findCommand(commands, {"fix", id, "all", "property/global", name, "peratomtypepair", "2"});
    ASSERT_EQ(cmd.size(), 11u) << name;
    EXPECT_EQ(std::stod(cmd[7]), pp) << name;
    EXPECT_EQ(std::stod(cmd[8]), pw) << name;
    EXPECT_EQ(std::stod(cmd[9]), pw) << name;
  };
  pairMatrix("m3", "coefficientRestitution", 0.90, 0.69);
  pairMatrix("m4", "coefficientFriction", 0.62, 0.33);
  pairMatrix("m5", "coefficientRollingFriction", 0.014, 0.013);

  // Gravity along -z.
  const auto grav = findCommand(commands, {"fix", "gravi", "all", "gravity"});
  ASSERT_EQ(grav.size(), 9u);
  EXPECT_EQ(std::stod(grav[4]), 9.81);
  EXPECT_EQ(std::stod(grav[8]), -1.0);

  // Rotation: about e3 through the base centre, period 2 pi / Omega.
  const auto move =
      findCommand(commands, {"fix", "move", "all", "move/mesh", "mesh", "cad", "rotate"});
  ASSERT_EQ(move.size(), 17u);
  expectRel(after(move, "period"), 2.0 * std::numbers::pi / c.spinSpeed, 1e-9, "period");
  const DiscGeometry g(c.disc);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(after(move, "origin", 1 + k), c.disc.origin[k], 1e-15);
    EXPECT_NEAR(after(move, "axis", 1 + k), g.axis()[k], 1e-15);
  }
  // The move comes after the settling run.
  EXPECT_LT(text.find("run  "), text.find("move/mesh"));

  // The insertion region lies inside the pan: its six planes bound a pan-frame box, each corner
  // of which is a bead radius or more off the base, the rim and the lip height.
  std::vector<std::vector<std::string>> planes;
  for (const auto& cmd : commands)
    if (cmd.size() == 11 && cmd[0] == "region" && cmd[2] == "plane") planes.push_back(cmd);
  ASSERT_EQ(planes.size(), 6u);
  const double r = 0.5 * c.beadDiameter;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(-1e9), hi = Eigen::Vector3d::Constant(1e9);
  for (const auto& pl : planes) {
    const Eigen::Vector3d point(std::stod(pl[3]), std::stod(pl[4]), std::stod(pl[5]));
    const Eigen::Vector3d normal(std::stod(pl[6]), std::stod(pl[7]), std::stod(pl[8]));
    const Eigen::Vector3d l = g.toPan(point), nl = g.toPan(c.disc.origin + normal);
    int k;
    EXPECT_NEAR(nl.cwiseAbs().maxCoeff(&k), 1.0, 1e-12) << "normal along e1, e2 or e3";
    if (nl[k] > 0)
      lo[k] = std::max(lo[k], l[k]);
    else
      hi[k] = std::min(hi[k], l[k]);
  }
  ASSERT_TRUE((lo.array() < hi.array()).all()) << lo.transpose() << " / " << hi.transpose();
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d x((corner & 1) ? hi.x() : lo.x(), (corner & 2) ? hi.y() : lo.y(),
                            (corner & 4) ? hi.z() : lo.z());
    EXPECT_LE(std::hypot(x.x(), x.y()), c.disc.radius - r);
    EXPECT_GE(x.z(), r);
    EXPECT_LE(x.z(), c.disc.depth - r);
  }
  // Near the low point: the region starts at the down-slope side of the pan.
  EXPECT_LT(lo.y(), -0.5 * c.disc.radius);
  // Large enough for a loose random pour (bead volume <= 25 % of it).
  const double beadVolume = std::numbers::pi * std::pow(c.beadDiameter, 3) / 6.0;
  EXPECT_LE(n * beadVolume, 0.25 * (hi - lo).prod());

  // The simulation box holds the whole pan.
  const auto domain = findCommand(commands, {"region", "domain", "block"});
  ASSERT_EQ(domain.size(), 11u);
  for (const auto& f : readAsciiStl(dir.path() / "pan.stl"))
    for (const auto& v : f.v)
      for (int k = 0; k < 3; ++k) {
        EXPECT_GT(v[k], std::stod(domain[3 + 2 * k]));
        EXPECT_LT(v[k], std::stod(domain[4 + 2 * k]));
      }
}

TEST(LiggghtsExport, NegativeSpeedTurnsTheOtherWayAndOptionsApply) {
  TempDir dir("liggghts-options");
  DiscCase c = studyCase();
  c.spinSpeed = -1.0;
  c.fillFraction = 0.02;
  c.world.rollingModel = rolling::Model::Epsd2;
  LiggghtsExportOptions options;
  options.settleTime = 0.5;
  options.segments = 90;
  exportLiggghts(c, 0.25, dir.path(), options);
  const auto commands = deckCommands(slurp(dir.path() / "in.discsim"));
  const auto move = findCommand(commands, {"fix", "move", "all", "move/mesh"});
  ASSERT_FALSE(move.empty());
  const DiscGeometry g(c.disc);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(after(move, "axis", 1 + k), -g.axis()[k], 1e-15);
  expectRel(after(move, "period"), 2.0 * std::numbers::pi, 1e-12, "period");
  EXPECT_FALSE(findCommand(commands, {"pair_style", "gran", "model", "hertz", "tangential",
                                      "history", "rolling_friction", "epsd2"})
                   .empty());
  std::vector<long> runs;
  for (const auto& cmd : commands)
    if (cmd[0] == "run") runs.push_back(std::stol(cmd.at(1)));
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0], 12500);
  EXPECT_EQ(runs[1], 6250);
  EXPECT_EQ(after(findCommand(commands, {"fix", "ins"}), "particles_in_region"), 1722.0);
}

TEST(LiggghtsExport, SurfaceVelocityRedefinesThePanAfterSettling) {
  TempDir dir("liggghts-surface");
  const DiscCase c = studyCase();
  LiggghtsExportOptions options;
  options.surfaceVelocity = true;
  exportLiggghts(c, 1.0, dir.path(), options);
  const std::string text = slurp(dir.path() / "in.discsim");
  const auto commands = deckCommands(text);
  EXPECT_EQ(text.find("move/mesh"), std::string::npos);
  // The second definition of the mesh carries the rotation's angular velocity.
  std::vector<std::vector<std::string>> meshes;
  for (const auto& cmd : commands)
    if (cmd.size() > 3 && cmd[0] == "fix" && cmd[1] == "cad") meshes.push_back(cmd);
  ASSERT_EQ(meshes.size(), 2u);
  const auto& spun = meshes[1];
  ASSERT_EQ(spun.size(), 19u);
  EXPECT_EQ(spun[8], "surface_ang_vel");
  const DiscGeometry g(c.disc);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(after(spun, "origin", 1 + k), c.disc.origin[k], 1e-15);
    EXPECT_NEAR(after(spun, "axis", 1 + k), g.axis()[k], 1e-15);
  }
  expectRel(after(spun, "omega"), c.spinSpeed, 1e-15, "omega");
  // unfix wall, unfix cad, mesh, wall, all between the two runs.
  const auto settle = text.find("\nrun "), unfix = text.find("unfix           wall");
  EXPECT_LT(settle, unfix);
  EXPECT_LT(unfix, text.find("surface_ang_vel"));
  EXPECT_LT(text.find("surface_ang_vel"), text.rfind("\nrun "));
}

TEST(LiggghtsExport, RejectsWhatLiggghtsCannotTake) {
  TempDir dir("liggghts-bad");
  DiscCase rigid = studyCase();
  rigid.materials.wall = Material::rigid();
  EXPECT_THROW(exportLiggghts(rigid, 1.0, dir.path()), std::invalid_argument);
  DiscCase packed = studyCase();
  packed.fillFraction = 0.40;  // far more beads than a random pour can place in the pan
  EXPECT_THROW(exportLiggghts(packed, 1.0, dir.path()), std::invalid_argument);
  EXPECT_THROW(exportLiggghts(studyCase(), -1.0, dir.path()), std::invalid_argument);
}

/// Runs the exported deck for a few hundred steps when LIGGGHTS is installed (it is not a
/// dependency of discsim's tests: skipped otherwise), with either way of spinning the pan.
void runInLiggghts(bool surfaceVelocity) {
  TempDir dir(surfaceVelocity ? "liggghts-run-surface" : "liggghts-run-move");
  DiscCase c = studyCase();
  c.fillFraction = 0.0059;  // the study's smallest FD: 508 beads
  LiggghtsExportOptions options;
  options.settleTime = 200 * c.world.timeStep;
  options.thermoInterval = 100 * c.world.timeStep;
  options.surfaceVelocity = surfaceVelocity;
  exportLiggghts(c, 200 * c.world.timeStep, dir.path(), options);
  const std::string command = "cd '" + dir.path().string() +
                              "' && liggghts -in in.discsim -log log.liggghts > screen.txt 2>&1";
  const int status = std::system(command.c_str());
  const std::string log = slurp(dir.path() / "screen.txt");
  ASSERT_EQ(status, 0) << log;
  EXPECT_EQ(log.find("ERROR"), std::string::npos) << log;
  EXPECT_EQ(log.find("WARNING"), std::string::npos) << log;
  const long n = beadsForFillDegree(c.fillFraction, c.disc, c.solidFraction, c.beadDiameter);
  EXPECT_NE(log.find("inserted " + std::to_string(n) + " particle templates"), std::string::npos)
      << log;
  // Two runs of 200 steps completed with every bead inserted and none lost.
  std::size_t loops = 0;
  const std::string done = "for 200 steps with " + std::to_string(n) + " atoms";
  for (std::size_t at = log.find(done); at != std::string::npos; at = log.find(done, at + 1))
    ++loops;
  EXPECT_EQ(loops, 2u) << log;
}

TEST(LiggghtsExport, DeckRunsInLiggghtsWhenInstalled) {
  if (std::system("command -v liggghts >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "liggghts is not installed (apt-get install liggghts)";
  {
    SCOPED_TRACE("move/mesh");
    runInLiggghts(false);
  }
  {
    SCOPED_TRACE("surface_ang_vel");
    runInLiggghts(true);
  }
}

}  // namespace
}  // namespace discsim
