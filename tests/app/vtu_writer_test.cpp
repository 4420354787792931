// VTU snapshots read back by VTK itself (scripts/read_vtu.py, VTK's XML readers under Debian's
// /usr/bin/python3 with python3-vtk9), and the atomic file writer they go through.
#include "vtu_writer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>

#include "app_test_util.h"
#include "atomic_file.h"
#include "physics/disc_setup.h"

namespace discsim {
namespace {

namespace fs = std::filesystem;

using testutil::slurp;
using testutil::TempDir;

struct CommandResult {
  int status = -1;
  std::string out, err;
};

CommandResult run(const std::string& command, const fs::path& errFile) {
  CommandResult r;
  FILE* pipe = ::popen((command + " 2>'" + errFile.string() + "'").c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buffer;
  std::size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    r.out.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = slurp(errFile);
  return r;
}

/// What VTK read from `file`, as parsed JSON; a test failure (never a skip) when VTK's Python
/// bindings are missing or the reader rejects the file.
nlohmann::json readWithVtk(const fs::path& file, const std::string& flags = "") {
  const std::string script = std::string(DISCSIM_SOURCE_DIR) + "/scripts/read_vtu.py";
  const CommandResult r = run("/usr/bin/python3 '" + script + "' '" + file.string() + "' " + flags,
                              file.string() + ".stderr");
  if (r.status == 3) {
    ADD_FAILURE() << "VTK's Python bindings are not importable with /usr/bin/python3; install "
                     "python3-vtk9 (scripts/install-deps.sh). "
                  << r.err;
    return {};
  }
  if (r.status != 0) {
    ADD_FAILURE() << "read_vtu.py failed on " << file << " (exit " << r.status << "): " << r.err;
    return {};
  }
  try {
    return nlohmann::json::parse(r.out);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "read_vtu.py printed no JSON (" << e.what() << "): " << r.out << r.err;
    return {};
  }
}

/// Relative closeness (absolute near zero).
void expectClose(double got, double want, const std::string& what) {
  EXPECT_LE(std::abs(got - want), 1e-12 * std::max(1.0, std::abs(want))) << what;
}

/// The study's pan at FD 0.2 % (172 beads), a short drop onto the base with the pan turning,
/// so that velocities, spins, contacts and contact forces are all non-trivial.
std::unique_ptr<World> smallSpinningBed() {
  DiscCase c;
  c.fillFraction = 0.002;
  auto world = makeDiscWorld(c);
  world->disc()->setAngularSpeed(2.0);
  for (int k = 0; k < 1500; ++k) world->step();
  return world;
}

TEST(VtuWriter, VtkReadsBackEveryBeadAndFieldExactly) {
  TempDir dir("vtu");
  auto world = smallSpinningBed();
  // Retire one bead by hand: it stays in the file, flagged lost, with no contact force.
  const std::size_t lostBead = 5;
  world->particles().lost[lostBead] = 1;
  const ParticleStore& p = world->particles();
  const std::size_t n = p.size();
  ASSERT_GT(n, 100u);
  // The disc case keeps its beads in a spatial order: point k of the file is bead id k, stored
  // at index at[k] (not k).
  const std::vector<int> at = p.indexOfId();
  ASSERT_GT(world->diagnostics().reorders, 0);
  std::size_t moved = 0;
  for (std::size_t k = 0; k < n; ++k) moved += at[k] != static_cast<int>(k) ? 1 : 0;
  ASSERT_GT(moved, n / 2) << "beads not re-sorted: the test would not check the id order";
  const fs::path file = dir.path() / "beads_000001.vtu";
  writeVtu(file, *world);
  EXPECT_FALSE(fs::exists(file.string() + ".tmp-" + std::to_string(::getpid())));

  const nlohmann::json vtk = readWithVtk(file, "--values");
  ASSERT_FALSE(vtk.is_null());
  EXPECT_EQ(vtk["points"].get<std::size_t>(), n);
  EXPECT_EQ(vtk["cells"].get<std::size_t>(), n);
  EXPECT_EQ(vtk["cell_types"], nlohmann::json::array({1})) << "one VTK_VERTEX per bead";
  ASSERT_TRUE(vtk["field_data"].contains("TIME"));
  expectClose(vtk["field_data"]["TIME"][0].get<double>(), world->time(), "TIME");
  EXPECT_GT(world->time(), 0.0);

  const auto& positions = vtk["positions"];
  ASSERT_EQ(positions.size(), n);
  for (std::size_t k = 0; k < n; ++k)
    for (int c = 0; c < 3; ++c)
      expectClose(positions[k][c].get<double>(), p.position[at[k]][c],
                  "position " + std::to_string(k));

  const std::vector<int> contacts = world->contactCounts();
  const Eigen::Vector3d g = world->settings().gravity;
  const std::map<std::string, std::pair<int, std::string>> expected = {
      {"id", {1, "long long"}},  // vtkTypeInt64 on Linux
      {"radius", {1, "double"}},     {"velocity", {3, "double"}},
      {"speed", {1, "double"}},      {"angular_velocity", {3, "double"}},
      {"contacts", {1, "int"}},      {"contact_force", {3, "double"}},
      {"lost", {1, "unsigned char"}}};
  std::map<std::string, nlohmann::json> arrays;
  for (const auto& a : vtk["point_data"]) arrays[a["name"].get<std::string>()] = a;
  for (const auto& [name, spec] : expected) {
    ASSERT_TRUE(arrays.count(name)) << "missing point data " << name;
    const auto& a = arrays[name];
    EXPECT_EQ(a["components"].get<int>(), spec.first) << name;
    EXPECT_EQ(a["tuples"].get<std::size_t>(), n) << name;
    EXPECT_EQ(a["type"].get<std::string>(), spec.second) << name;
  }
  EXPECT_EQ(arrays.size(), expected.size()) << "unexpected extra arrays";

  double sumSpin = 0.0, sumForce = 0.0;
  int sumContacts = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = static_cast<std::size_t>(at[k]);  // bead id k
    const std::string of = " of bead " + std::to_string(k);
    const Eigen::Vector3d f =
        p.lost[i] ? Eigen::Vector3d::Zero() : Eigen::Vector3d(p.load[i].force - p.mass[i] * g);
    EXPECT_EQ(arrays["id"]["values"][k].get<long>(), static_cast<long>(k));
    expectClose(arrays["radius"]["values"][k].get<double>(), p.radius[i], "radius" + of);
    expectClose(arrays["speed"]["values"][k].get<double>(), p.velocity[i].norm(), "speed" + of);
    EXPECT_EQ(arrays["contacts"]["values"][k].get<int>(), contacts[i]) << "contacts" << of;
    EXPECT_EQ(arrays["lost"]["values"][k].get<int>(), i == lostBead ? 1 : 0) << "lost" << of;
    for (int c = 0; c < 3; ++c) {
      expectClose(arrays["velocity"]["values"][3 * k + c].get<double>(), p.velocity[i][c],
                  "velocity" + of);
      expectClose(arrays["angular_velocity"]["values"][3 * k + c].get<double>(),
                  p.angularVelocity[i][c], "angular_velocity" + of);
      expectClose(arrays["contact_force"]["values"][3 * k + c].get<double>(), f[c],
                  "contact_force" + of);
    }
    sumSpin += p.angularVelocity[i].norm();
    sumForce += f.norm();
    sumContacts += contacts[i];
  }
  // The snapshot is not trivially zero: the bed has landed and the pan drags it round.
  EXPECT_GT(sumContacts, static_cast<int>(n));
  EXPECT_GT(sumSpin, 0.0);
  EXPECT_GT(sumForce, 0.0);
}

TEST(VtuWriter, EmptyWorldBeforeTheFirstStepIsAValidFile) {
  TempDir dir("vtu-empty");
  DiscCase c;
  World world(c.materials, c.world);
  world.setDisc(c.disc);
  const fs::path file = dir.path() / "empty.vtu";
  writeVtu(file, world);
  const nlohmann::json vtk = readWithVtk(file);
  ASSERT_FALSE(vtk.is_null());
  EXPECT_EQ(vtk["points"].get<int>(), 0);
  EXPECT_EQ(vtk["point_data"].size(), 8u);
  EXPECT_EQ(vtk["field_data"]["TIME"][0].get<double>(), 0.0);
}

TEST(VtuWriter, PvdCollectsTheSnapshotsAsATimeSeries) {
  TempDir dir("pvd");
  auto world = smallSpinningBed();
  std::vector<std::pair<double, std::string>> snapshots;
  for (int k = 0; k < 3; ++k) {
    const std::string name = "beads_" + std::to_string(k) + ".vtu";
    writeVtu(dir.path() / name, *world);
    snapshots.emplace_back(world->time(), name);
    for (int s = 0; s < 25; ++s) world->step();
  }
  const fs::path pvd = dir.path() / "beads.pvd";
  writePvd(pvd, snapshots);
  const nlohmann::json vtk = readWithVtk(pvd);
  ASSERT_FALSE(vtk.is_null());
  ASSERT_EQ(vtk["timesteps"].size(), 3u);
  for (int k = 0; k < 3; ++k) {
    expectClose(vtk["timesteps"][k].get<double>(), snapshots[k].first, "timestep");
    EXPECT_EQ(vtk["points"][k].get<std::size_t>(), world->particles().size());
  }
}

TEST(VtuWriter, UnwritableDirectoryThrowsNamingTheFile) {
  TempDir dir("vtu-bad");
  DiscCase c;
  World world(c.materials, c.world);
  const fs::path file = dir.path() / "no-such-dir" / "beads.vtu";
  try {
    writeVtu(file, world);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
}

TEST(AtomicFile, ReplacesTheFileWholeAndLeavesNoTemporary) {
  TempDir dir("atomic");
  const fs::path file = dir.path() / "summary.json";
  writeFileAtomically(file, [](std::ostream& out) { out << "first\n"; });
  EXPECT_EQ(slurp(file), "first\n");
  writeFileAtomically(file, [](std::ostream& out) { out << "second\n"; });
  EXPECT_EQ(slurp(file), "second\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1)
      << "only the target is left in the directory";
}

TEST(AtomicFile, FailedWriteKeepsTheOldFileAndRemovesTheTemporary) {
  TempDir dir("atomic-fail");
  const fs::path file = dir.path() / "state.bin";
  writeFileAtomically(file, [](std::ostream& out) { out << "old"; });
  // The writer itself throws half-way: its exception comes through unchanged.
  EXPECT_THROW(writeFileAtomically(file,
                                   [](std::ostream& out) {
                                     out << "half";
                                     throw std::logic_error("interrupted");
                                   }),
               std::logic_error);
  EXPECT_EQ(slurp(file), "old");
  // The stream goes bad: a runtime_error naming the file.
  try {
    writeFileAtomically(file, [](std::ostream& out) { out.setstate(std::ios::badbit); });
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
  EXPECT_EQ(slurp(file), "old");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
  // A missing directory: a runtime_error naming the file, nothing created.
  EXPECT_THROW(writeFileAtomically(dir.path() / "missing" / "x", [](std::ostream&) {}),
               std::runtime_error);
  EXPECT_FALSE(fs::exists(dir.path() / "missing"));
}

}  // namespace
}  // namespace discsim
