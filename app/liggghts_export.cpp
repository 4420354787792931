// SPDX-License-Identifier: MIT
#include "liggghts_export.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "atomic_file.h"
#include "physics/filling.h"

namespace discsim {
namespace {

/// Shortest text that reads back as exactly the same double (-0 written as 0).
std::string num(double value) {
  if (value == 0.0) value = 0.0;
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

/// Ten significant digits, for the comments a person reads.
std::string human(double value) {
  char buffer[32];
  const auto result =
      std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, 10);
  return std::string(buffer, result.ptr);
}

std::string vec(const Eigen::Vector3d& v) {
  return num(v.x()) + " " + num(v.y()) + " " + num(v.z());
}

/// LIGGGHTS wants its random seeds to be primes above 10000.
std::uint64_t primeAtLeast(std::uint64_t n) {
  const auto isPrime = [](std::uint64_t k) {
    if (k < 2) return false;
    for (std::uint64_t d = 2; d * d <= k; ++d)
      if (k % d == 0) return false;
    return true;
  };
  while (!isPrime(n)) ++n;
  return n;
}

struct Facet {
  std::array<Eigen::Vector3d, 3> v;
};

/// The pan as triangles in world coordinates, counter-clockwise seen from inside the pan.
/// Base: concentric rings about `spacing` apart (ring k of radius R k / nr has about n k / nr
/// vertices, the outer one exactly n, shared with the rim) zipped together, so no triangle is a
/// sliver; rim: n columns by rows about `spacing` high. spacing = facetSize, or the
/// circumferential pitch 2 pi R / n when facetSize <= 0 (about square facets).
std::vector<Facet> panFacets(const DiscGeometry& g, int n, double facetSize) {
  const DiscSpec& s = g.spec();
  const double R = s.radius, L = s.depth;
  const double spacing = facetSize > 0.0 ? facetSize : 2.0 * std::numbers::pi * R / n;
  const auto point = [&](double rho, int j, int count, double z) {
    const double phi = 2.0 * std::numbers::pi * (j % count) / count;
    return g.toWorld(Eigen::Vector3d(rho * std::cos(phi), rho * std::sin(phi), z));
  };
  std::vector<Facet> facets;

  const int rings = std::max(1, static_cast<int>(std::lround(R / spacing)));
  const auto ringCount = [&](int k) {
    return k == 0       ? 1
           : k == rings ? n
                        : std::max(6, static_cast<int>(std::lround(1.0 * n * k / rings)));
  };
  for (int k = 1; k <= rings; ++k) {
    const int ni = ringCount(k - 1), no = ringCount(k);
    const double ri = R * (k - 1) / rings, ro = R * k / rings;
    int i = 0, j = 0;
    while (i < ni || j < no) {
      // Advance along whichever ring has its next vertex at the smaller angle.
      const double nextInner = (ni == 1) ? 1e9 : static_cast<double>(i + 1) / ni;
      const double nextOuter = static_cast<double>(j + 1) / no;
      if (j < no && (i >= ni || nextOuter <= nextInner)) {
        facets.push_back(
            {{point(ri, i, ni, 0.0), point(ro, j, no, 0.0), point(ro, j + 1, no, 0.0)}});
        ++j;
      } else {
        facets.push_back(
            {{point(ri, i, ni, 0.0), point(ro, j, no, 0.0), point(ri, i + 1, ni, 0.0)}});
        ++i;
      }
      if (ni == 1 && j == no) break;  // the centre: a fan
    }
  }

  const int rows = std::max(1, static_cast<int>(std::ceil(L / spacing)));
  for (int k = 0; k < rows; ++k) {
    const double z0 = L * k / rows, z1 = L * (k + 1) / rows;
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector3d a = point(R, j, n, z0), b = point(R, j + 1, n, z0);
      const Eigen::Vector3d c = point(R, j, n, z1), d = point(R, j + 1, n, z1);
      facets.push_back({{a, c, b}});
      facets.push_back({{b, c, d}});
    }
  }
  return facets;
}

void writeStl(std::ostream& out, const std::vector<Facet>& facets) {
  out << "solid pan\n";
  for (const Facet& f : facets) {
    const Eigen::Vector3d normal = (f.v[1] - f.v[0]).cross(f.v[2] - f.v[0]).normalized();
    out << "  facet normal " << vec(normal) << "\n    outer loop\n";
    for (const auto& v : f.v) out << "      vertex " << vec(v) << "\n";
    out << "    endloop\n  endfacet\n";
  }
  out << "endsolid pan\n";
}

/// Writes deck lines: a command name padded to a column, then its arguments separated by spaces
/// (numbers in their shortest round-trip form, vectors as three numbers).
class Deck {
 public:
  explicit Deck(std::ostream& out) : out_(out) {}
  void blank() { out_ << '\n'; }
  void comment(const std::string& text) { out_ << (text.empty() ? "#" : "# " + text) << '\n'; }
  template <class... Args>
  void command(const std::string& name, const Args&... args) {
    std::string line = name;
    line.resize(std::max<std::size_t>(line.size() + 1, 16), ' ');
    bool first = true;
    ((append(line, first, args)), ...);
    out_ << line << '\n';
  }

 private:
  static std::string text(double v) { return num(v); }
  static std::string text(int v) { return std::to_string(v); }
  static std::string text(long v) { return std::to_string(v); }
  static std::string text(unsigned long v) { return std::to_string(v); }
  static std::string text(unsigned long long v) { return std::to_string(v); }
  static std::string text(const char* v) { return v; }
  static std::string text(const std::string& v) { return v; }
  static std::string text(const Eigen::Vector3d& v) { return vec(v); }
  template <class T>
  static void append(std::string& line, bool& first, const T& value) {
    const std::string word = text(value);
    if (word.empty()) return;
    if (!first) line += ' ';
    line += word;
    first = false;
  }
  std::ostream& out_;
};

const char* rollingKeyword(rolling::Model model) {
  return model == rolling::Model::Epsd2 ? "epsd2" : "cdt";
}

}  // namespace

void exportLiggghts(const DiscCase& c, double spinTime, const std::filesystem::path& outDir,
                    const LiggghtsExportOptions& options) {
  const MaterialSet& m = c.materials;
  const double eBead = m.particle.youngsModulus(), eWall = m.wall.youngsModulus();
  if (!std::isfinite(eBead) || !std::isfinite(eWall) || eBead <= 0.0 || eWall <= 0.0)
    throw std::invalid_argument(
        "export liggghts: LIGGGHTS needs finite, positive Young's moduli for the bead and wall "
        "materials (got " +
        num(eBead) + " and " + num(eWall) + " Pa)");
  if (options.segments < 12) throw std::invalid_argument("export liggghts: segments must be >= 12");
  if (!(spinTime >= 0.0)) throw std::invalid_argument("export liggghts: spin time must be >= 0 s");
  const double dt = c.world.timeStep;
  if (!(dt > 0.0)) throw std::invalid_argument("export liggghts: time step must be > 0 s");
  const double gravity = c.world.gravity.norm();
  if (!(gravity > 0.0)) throw std::invalid_argument("export liggghts: gravity must not be zero");

  const DiscSpec& spec = c.disc;
  DiscSpec atRest = spec;
  atRest.angularSpeed = 0.0;
  const DiscGeometry g(atRest);
  const long beads = beadsForFillDegree(c.fillFraction, spec, c.solidFraction, c.beadDiameter);
  const double r = 0.5 * c.beadDiameter;
  const double R = spec.radius, L = spec.depth;
  const double settleTime = options.settleTime < 0.0 ? c.maxSettleTime : options.settleTime;
  const long settleSteps = std::max(1L, std::lround(settleTime / dt));
  const long spinSteps = std::lround(spinTime / dt);
  const long thermoEvery = std::max(1L, std::lround(options.thermoInterval / dt));

  // Simulation box: the pan's bounding box (rim and lip) with a margin for beads thrown about.
  Eigen::Vector3d lo, hi;
  {
    const double rho = R + 2.0 * spec.lipRadius;
    const Eigen::Vector3d top = spec.origin + L * g.axis();
    for (int k = 0; k < 3; ++k) {
      const double half = rho * std::sqrt(std::max(0.0, 1.0 - g.axis()[k] * g.axis()[k]));
      lo[k] = std::min(spec.origin[k], top[k]) - half;
      hi[k] = std::max(spec.origin[k], top[k]) + half;
    }
    const double margin = std::max(0.02, 0.2 * R);
    lo.array() -= margin;
    hi.array() += margin;
  }

  // Insertion region for the bead centres, in the pan frame: the square prism inscribed in the
  // rim (kept r (1 + gap) off every wall), from its down-slope face up the slope as far as needed
  // for a loose random pack (bead volume <= 15 % of the region).
  const double clearance = r * (1.0 + std::max(0.05, c.insertionGap));
  const double half = (R - clearance) / std::numbers::sqrt2;
  const double w0 = clearance, w1 = L - clearance;
  const double beadVolume =
      std::numbers::pi * c.beadDiameter * c.beadDiameter * c.beadDiameter / 6.0;
  const double wanted = beads * beadVolume / 0.15;
  const double v0 = -half;
  const double v1 = std::min(half, v0 + wanted / (2.0 * half * (w1 - w0)));
  const double packing = beads * beadVolume / (2.0 * half * (v1 - v0) * (w1 - w0));
  if (half <= 0.0 || w1 <= w0 || packing > 0.25)
    throw std::invalid_argument("export liggghts: " + std::to_string(beads) +
                                " beads do not fit LIGGGHTS's random insertion region in the pan "
                                "(bead volume fraction " +
                                num(packing) + " > 0.25)");
  Eigen::Vector3d boxLo = Eigen::Vector3d::Constant(1e300), boxHi = -boxLo;
  for (const double u : {-half, half})
    for (const double v : {v0, v1})
      for (const double w : {w0, w1}) {
        const Eigen::Vector3d x = g.toWorld(Eigen::Vector3d(u, v, w));
        boxLo = boxLo.cwiseMin(x);
        boxHi = boxHi.cwiseMax(x);
      }

  const double omega = c.spinSpeed;
  const Eigen::Vector3d axis = omega < 0.0 ? Eigen::Vector3d(-g.axis()) : g.axis();
  const double period = omega == 0.0 ? 0.0 : 2.0 * std::numbers::pi / std::abs(omega);
  const char* rollingModel = rollingKeyword(c.world.rollingModel);
  const InteractionParams& pp = m.particleParticle;
  const InteractionParams& pw = m.particleWall;
  const std::uint64_t seedBase = 15485863ULL + 1000ULL * (c.seed % 1000000ULL);
  const std::uint64_t seedTemplate = primeAtLeast(seedBase);
  const std::uint64_t seedDistribution = primeAtLeast(seedTemplate + 1);
  const std::uint64_t seedInsert = primeAtLeast(seedDistribution + 1);
  const double deg = 180.0 / std::numbers::pi;

  std::filesystem::create_directories(outDir);
  writeFileAtomically(outDir / "pan.stl", [&](std::ostream& out) {
    writeStl(out, panFacets(g, options.segments, options.facetSize));
  });

  writeFileAtomically(outDir / "in.discsim", [&](std::ostream& out) {
    Deck d(out);
    d.comment(
        "LIGGGHTS 3.8 input deck written by `discsim export liggghts`: the same rotating-disc");
    d.comment("(pan granulator) case as discsim's, for cross-checking. Run it in this directory:");
    d.comment("  liggghts -in in.discsim        (or: mpirun -np 2 liggghts -in in.discsim)");
    d.comment(
        "Units SI. World frame: z up. Pan frame: e3 = pan axis, e2 = up the slope of the base.");
    d.comment("");
    d.comment("Case: FD " + human(100.0 * c.fillFraction) + " % of the pan volume -> " +
              std::to_string(beads) + " beads (bulk solid fraction " + human(c.solidFraction) +
              "), d = " + human(c.beadDiameter) + " m");
    d.comment("      pan R = " + human(R) + " m, L = " + human(L) + " m, inclination " +
              human(spec.inclination * deg) + " deg, speed " +
              human(omega * 60.0 / (2.0 * std::numbers::pi)) + " rpm");
    d.comment("      dt = " + human(dt) + " s, settling " + human(settleSteps * dt) +
              " s (pan at rest), spinning " + human(spinSteps * dt) + " s");
    d.comment(std::string("      discsim rolling model: ") +
              (c.world.rollingModel == rolling::Model::Edem
                   ? "edem (LIGGGHTS has no counterpart; cdt used here)"
                   : rollingModel));
    d.blank();

    d.comment(
        "--- Simulation domain: a fixed box around the tilted pan (atoms leaving it are lost).");
    d.command("atom_style", "granular");
    d.command("atom_modify", "map array");
    d.command("boundary", "f f f");
    d.command("newton", "off");
    d.command("communicate", "single vel yes");
    d.command("units", "si");
    d.comment(
        "LIGGGHTS refuses E outside [5 MPa, 1 GPa] in SI units unless told: the study's glass");
    d.comment("is deliberately soft (2.44 MPa) and its steel pan is stiff (182 GPa).");
    d.command("soft_particles", "yes");
    d.command("hard_particles", "yes");
    d.command("region", "domain block", lo.x(), hi.x(), lo.y(), hi.y(), lo.z(), hi.z(),
              "units box");
    d.command("create_box", 2, "domain");
    d.comment("Neighbour lists: the same Verlet skin as discsim, checked every step.");
    d.command("neighbor", c.world.skin, "bin");
    d.command("neigh_modify", "delay 0");
    d.blank();

    d.comment("--- Materials. Atom type 1 = glass beads, type 2 = the pan (steel).");
    d.comment("Young's modulus E = 2 G (1 + nu) from discsim's shear moduli; pair matrices are");
    d.comment("[bead-bead bead-wall; wall-bead wall-wall] (wall-wall unused).");
    d.command("fix", "m1 all property/global youngsModulus peratomtype", eBead, eWall);
    d.command("fix", "m2 all property/global poissonsRatio peratomtype", m.particle.poissonRatio,
              m.wall.poissonRatio);
    const auto matrix = [&](const char* id, const char* name, double vpp, double vpw) {
      d.command("fix", id, "all property/global", name, "peratomtypepair 2", vpp, vpw, vpw, vpw);
    };
    matrix("m3", "coefficientRestitution", pp.restitution, pw.restitution);
    matrix("m4", "coefficientFriction", pp.staticFriction, pw.staticFriction);
    matrix("m5", "coefficientRollingFriction", pp.rollingFriction, pw.rollingFriction);
    d.blank();

    const std::string law =
        std::string("model hertz tangential history rolling_friction ") + rollingModel;
    d.comment(
        "--- Contact law: Hertz normal force with viscous damping from e, Mindlin tangential");
    d.comment(std::string("spring with history and the Coulomb limit, rolling friction ") +
              rollingModel + ".");
    d.command("pair_style", "gran", law);
    d.command("pair_coeff", "* *");
    d.command("timestep", dt);
    d.comment("Gravity along the world's -z (discsim's WorldSettings::gravity).");
    d.command("fix", "gravi all gravity", gravity, "vector", c.world.gravity / gravity);
    d.blank();

    d.comment("--- The pan: base disc + inner rim as a triangle mesh (pan.stl, world coordinates,");
    d.comment("discsim's frame and tilt), the same contact law against it.");
    const auto definePan = [&](const std::string& motion) {
      d.command("fix", "cad all mesh/surface file pan.stl type 2", motion);
      d.command("fix", "wall all wall/gran", law, "mesh n_meshes 1 meshes cad");
    };
    definePan("");
    d.blank();

    d.comment("--- Beads: " + std::to_string(beads) +
              " monodisperse spheres poured at random, without overlap, into a");
    d.comment("box inside the pan near its lowest point: pan-frame e1 in [" + human(-half) + ", " +
              human(half) + "] m,");
    d.comment("e2 in [" + human(v0) + ", " + human(v1) + "] m, e3 in [" + human(w0) + ", " +
              human(w1) + "] m (six half-spaces and their bounding block).");
    d.command("fix", "pts all particletemplate/sphere", seedTemplate,
              "atom_type 1 density constant", m.particle.density, "radius constant", r);
    d.command("fix", "pdd all particledistribution/discrete", seedDistribution, "1 pts 1.0");
    d.command("region", "insbox block", boxLo.x(), boxHi.x(), boxLo.y(), boxHi.y(), boxLo.z(),
              boxHi.z(), "units box");
    const auto plane = [&](const char* id, double u, double v, double w, const Eigen::Vector3d& n) {
      d.command("region", id, "plane", g.toWorld(Eigen::Vector3d(u, v, w)), n, "units box");
    };
    plane("ins1", -half, 0.0, 0.0, g.across());
    plane("ins2", half, 0.0, 0.0, -g.across());
    plane("ins3", 0.0, v0, 0.0, g.upSlope());
    plane("ins4", 0.0, v1, 0.0, -g.upSlope());
    plane("ins5", 0.0, 0.0, w0, g.axis());
    plane("ins6", 0.0, 0.0, w1, -g.axis());
    d.command("region", "insreg intersect 7 insbox ins1 ins2 ins3 ins4 ins5 ins6");
    d.command("fix", "ins all insert/pack seed", seedInsert,
              "distributiontemplate pdd vel constant 0 0 0 insert_every once overlapcheck yes",
              "particles_in_region", beads, "region insreg");
    d.blank();

    d.comment("--- Integration (velocity Verlet for translation and rotation) and output.");
    d.command("fix", "integr all nve/sphere");
    d.comment(
        "pp contacts: c_cn counts each contact for both beads, so contacts_per_bead = v_cpb.");
    d.command("compute", "tke all ke");
    d.command("compute", "rke all erotate/sphere");
    d.command("compute", "cn all contact/atom");
    d.command("compute", "cpp all reduce sum c_cn");
    d.command("variable", "cpb equal c_cpp/(2*(atoms+(atoms==0)))");
    d.command("thermo_style", "custom step time atoms c_tke c_rke c_cpp v_cpb cpu");
    d.command("thermo", thermoEvery);
    d.command("thermo_modify", "lost ignore norm no");
    d.comment("Snapshots for ParaView (uncomment):");
    d.comment("dump          dmp all custom/vtk " + std::to_string(thermoEvery) +
              " post/beads_*.vtk id type x y z vx vy vz omegax omegay omegaz radius");
    d.blank();

    d.comment(
        "--- Settling: insertion on the first step, then the bed settles with the pan at rest");
    d.comment("for " + human(settleSteps * dt) + " s.");
    d.command("run", settleSteps);
    d.blank();

    if (period == 0.0) {
      d.comment("--- Spinning: speed 0, the pan stays at rest.");
    } else if (!options.surfaceVelocity) {
      d.comment(
          "--- Spinning: the mesh turns about the pan axis e3 through the centre of the base");
      d.comment("at " + human(std::abs(omega)) +
                " rad/s (period 2 pi / Omega), right-handed about the axis given.");
      d.command("fix", "move all move/mesh mesh cad rotate origin", spec.origin, "axis", axis,
                "period", period);
    } else {
      d.comment("--- Spinning: the pan is a surface of revolution, so instead of moving the mesh");
      d.comment(
          "it is given the velocity field of the rotation about e3 through the centre of the");
      d.comment("base (the same wall velocities, without moving the mesh every step). Re-defining");
      d.comment("the mesh resets the bead-wall tangential springs once, as spinning starts.");
      d.command("unfix", "wall");
      d.command("unfix", "cad");
      definePan("surface_ang_vel origin " + vec(spec.origin) + " axis " + vec(axis) + " omega " +
                num(std::abs(omega)));
    }
    d.command("run", spinSteps);
  });
}

}  // namespace discsim
