// SPDX-License-Identifier: MIT
#include "case_file.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>

#include "contact_model/registry.h"

namespace discsim {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDeg = std::numbers::pi / 180.0;
}  // namespace

const std::vector<CaseKey>& caseKeys() {
  static const std::vector<CaseKey> keys = {
      {"run.fill_degree_percent", "%", 5.0, 0.0, 50.0, true, false,
       "filling degree FD: bulk bed volume / pan volume"},
      {"run.inclination_deg", "deg", 50.0, 0.0, 90.0, true, false,
       "inclination AI of the base to the horizontal"},
      {"run.speed_rpm", "rpm", 20.0, 0.0, 200.0, false, false, "rotational speed RS of the pan"},
      {"run.time_s", "s", 30.0, 0.0, 1.0e5, true, false, "simulated time with the pan spinning"},
      {"run.window_s", "s", 10.0, 0.0, 1.0e5, true, false,
       "averaging window for the responses: the last window_s of the run"},
      {"run.time_step_s", "s", 4.0e-5, 0.0, 1.0e-2, true, false,
       "time step (checked against 20 % of the Rayleigh time and 1/20 of the Hertz contact time)"},
      {"run.force_time_step", "", false, 0, 0, false, false,
       "run even if the time step fails the stability check"},
      {"run.solid_fraction", "", 0.60, 0.0, 0.74, true, false,
       "bulk solid fraction phi that turns FD into a bead count"},
      {"run.seed", "", 1L, 0.0, 4.0e18, false, false, "seed of the insertion jitter"},
      {"run.rolling_model", "", std::string("edem"), 0, 0, false, false,
       "rolling friction: edem (EDEM standard, per-particle omega), cdt (LIGGGHTS, relative "
       "rolling), epsd2 (spring-limited)"},
      {"run.settle_max_s", "s", 2.0, 0.0, 100.0, true, false,
       "cap on the settling phase with the pan at rest"},
      {"run.settle_min_s", "s", 0.0, 0.0, 100.0, false, false,
       "minimum settling time (settle_min_s = settle_max_s settles for exactly that long, as "
       "bench/compare-liggghts does)"},
      {"pan.diameter_m", "m", 0.35, 0.0, 10.0, true, false, "inner diameter D of the pan"},
      {"pan.depth_m", "m", 0.20, 0.0, 10.0, true, false, "rim length L (base to lip)"},
      {"beads.diameter_m", "m", 6.35e-3, 0.0, 1.0, true, false, "bead diameter d"},
      {"beads.density_kg_m3", "kg/m^3", 2455.0, 0.0, 1.0e5, true, false, "bead density"},
      {"beads.shear_modulus_pa", "Pa", 1.0e6, 0.0, 1.0e13, true, false,
       "bead shear modulus G (E = 2G(1+nu))"},
      {"beads.poisson", "", 0.22, -1.0, 0.5, true, true, "bead Poisson's ratio"},
      {"wall.shear_modulus_pa", "Pa", 7.0e10, 0.0, 1.0e13, true, false, "pan shear modulus"},
      {"wall.poisson", "", 0.30, -1.0, 0.5, true, true, "pan Poisson's ratio"},
      {"wall.density_kg_m3", "kg/m^3", 8000.0, 0.0, 1.0e5, true, false, "pan density"},
      {"pp.restitution", "", 0.900, 0.0, 1.0, true, false, "bead-bead coefficient of restitution"},
      {"pp.static_friction", "", 0.620, 0.0, kInf, false, true, "bead-bead static friction"},
      {"pp.rolling_friction", "", 0.014, 0.0, kInf, false, true, "bead-bead rolling friction"},
      {"pw.restitution", "", 0.690, 0.0, 1.0, true, false, "bead-pan coefficient of restitution"},
      {"pw.static_friction", "", 0.330, 0.0, kInf, false, true, "bead-pan static friction"},
      {"pw.rolling_friction", "", 0.013, 0.0, kInf, false, true, "bead-pan rolling friction"},
      {"output.sample_interval_s", "s", 0.05, 0.0, 100.0, true, false,
       "interval of the response samples (contacts, departure angle, velocity profile)"},
      {"output.timeseries_interval_s", "s", 0.01, 0.0, 100.0, true, false,
       "interval of the rows of timeseries.csv"},
      {"output.snapshot_interval_s", "s", 1.0, 0.0, 1.0e5, false, false,
       "interval of the VTU snapshots for ParaView (0 = none)"},
      {"output.checkpoint_interval_s", "s", 2.0, 0.0, 1.0e5, true, false,
       "interval of the checkpoints (simulated time)"},
      {"output.images", "", true, 0, 0, false, false,
       "write the front photo-view and speed images and the plots of the last state"},
      {"output.image_size_px", "px", 1024L, 16.0, 8192.0, false, false,
       "width and height of the images and frames"},
      {"output.frame_interval_s", "s", 0.0, 0.0, 1.0e5, false, false,
       "interval of the animation frames (front photo view, frames/; 0 = none)"},
  };
  return keys;
}

namespace {

const CaseKey* findKey(const std::string& name) {
  for (const auto& k : caseKeys())
    if (name == k.name) return &k;
  return nullptr;
}

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1] ? 1 : 0)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

std::string formatValue(const CaseValue& v) {
  if (const double* d = std::get_if<double>(&v)) {
    // The fewest digits that read back as the same double (a resumed run reads case.toml).
    char buf[64];
    for (const int digits : {10, 15, 16, 17}) {
      std::snprintf(buf, sizeof buf, "%.*g", digits, *d);
      if (std::strtod(buf, nullptr) == *d) break;
    }
    std::string s = buf;
    if (s.find_first_of(".eEin") == std::string::npos) s += ".0";
    return s;
  }
  if (const long* l = std::get_if<long>(&v)) return std::to_string(*l);
  if (const bool* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  return "\"" + std::get<std::string>(v) + "\"";
}

std::string rangeText(const CaseKey& k) {
  char buf[120];
  auto bound = [](double x) {
    char b[40];
    if (std::isinf(x)) return std::string(x > 0 ? "inf" : "-inf");
    std::snprintf(b, sizeof b, "%g", x);
    return std::string(b);
  };
  std::snprintf(buf, sizeof buf, "%s%s, %s%s", k.loOpen ? "(" : "[", bound(k.lo).c_str(),
                bound(k.hi).c_str(), k.hiOpen ? ")" : "]");
  return buf;
}

void checkRange(const CaseKey& k, double x) {
  const bool okLo = k.loOpen ? x > k.lo : x >= k.lo;
  const bool okHi = k.hiOpen ? x < k.hi : x <= k.hi;
  if (!(okLo && okHi) || std::isnan(x)) {
    std::ostringstream msg;
    msg << k.name << " = " << x << (k.unit[0] ? " " : "") << k.unit
        << " is out of range; valid: " << rangeText(k) << (k.unit[0] ? " " : "") << k.unit;
    throw InputError(msg.str());
  }
}

const char* typeName(const CaseValue& v) {
  switch (v.index()) {
    case 0:
      return "a number";
    case 1:
      return "an integer";
    case 2:
      return "true or false";
    default:
      return "a string";
  }
}

}  // namespace

std::string suggestKey(const std::string& key) {
  std::string best;
  std::size_t bestDistance = 1000;
  const std::string bare = key.substr(key.find('.') == std::string::npos ? 0 : key.find('.') + 1);
  for (const auto& k : caseKeys()) {
    const std::string name = k.name;
    const std::string kBare = name.substr(name.find('.') + 1);
    const std::size_t d = std::min(editDistance(key, name), editDistance(bare, kBare));
    if (d < bestDistance) bestDistance = d, best = name;
  }
  return bestDistance <= std::max<std::size_t>(3, key.size() / 3) ? best : "";
}

CaseConfig::CaseConfig() {
  for (const auto& k : caseKeys()) values_[k.name] = k.defaultValue;
}

void CaseConfig::set(const std::string& key, const CaseValue& value) {
  const CaseKey* k = findKey(key);
  if (!k) {
    const std::string hint = suggestKey(key);
    throw InputError("unknown key '" + key + "'" +
                     (hint.empty() ? "" : "; did you mean '" + hint + "'?") +
                     " (discsim run --help lists every key)");
  }
  CaseValue v = value;
  if (k->defaultValue.index() == 0 && v.index() == 1) v = static_cast<double>(std::get<long>(v));
  if (v.index() != k->defaultValue.index())
    throw InputError(std::string(k->name) + " must be " + typeName(k->defaultValue));
  if (const double* d = std::get_if<double>(&v)) checkRange(*k, *d);
  if (const long* l = std::get_if<long>(&v)) checkRange(*k, static_cast<double>(*l));
  if (key == "run.rolling_model") {
    try {
      parseRollingModel(std::get<std::string>(v));
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("run.rolling_model: ") + e.what());
    }
  }
  values_[key] = v;
}

void CaseConfig::setFromText(const std::string& key, const std::string& text) {
  const CaseKey* k = findKey(key);
  if (!k) return set(key, CaseValue(text));  // reports the unknown key
  try {
    std::size_t used = 0;
    switch (k->defaultValue.index()) {
      case 0: {
        const double d = std::stod(text, &used);
        if (used != text.size()) throw std::invalid_argument(text);
        return set(key, CaseValue(d));
      }
      case 1: {
        const long l = std::stol(text, &used);
        if (used != text.size()) throw std::invalid_argument(text);
        return set(key, CaseValue(l));
      }
      case 2:
        if (text == "true" || text == "1") return set(key, CaseValue(true));
        if (text == "false" || text == "0") return set(key, CaseValue(false));
        throw std::invalid_argument(text);
      default:
        return set(key, CaseValue(text));
    }
  } catch (const std::logic_error&) {
    throw InputError(key + " = '" + text + "' is not " + typeName(k->defaultValue));
  }
}

void CaseConfig::loadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in || std::filesystem::is_directory(path))
    throw InputError("case file " + path.string() + ": cannot be read: " +
                     (in ? std::string("it is a directory") : std::strerror(errno)));
  std::ostringstream contents;
  contents << in.rdbuf();
  if (in.bad()) throw InputError("case file " + path.string() + ": read error");
  loadText(contents.str(), path.string());
}

void CaseConfig::loadText(std::string_view text, std::string_view name) {
  const std::string file(name);
  toml::table table;
  try {
    table = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    std::ostringstream msg;
    msg << "case file " << file;
    if (e.source().begin.line > 0)
      msg << ":" << e.source().begin.line << ":" << e.source().begin.column;
    msg << ": " << e.description();
    throw InputError(msg.str());
  }
  for (const auto& [sectionKey, node] : table) {
    const std::string section(sectionKey.str());
    const toml::table* inner = node.as_table();
    if (!inner) {
      throw InputError("case file " + file + ": '" + section + "' must be a [section]; " +
                       (suggestKey(section).empty()
                            ? std::string("see discsim run --help")
                            : "did you mean '" + suggestKey(section) + "'?"));
    }
    for (const auto& [nameKey, value] : *inner) {
      const std::string key = section + "." + std::string(nameKey.str());
      try {
        if (auto d = value.value_exact<double>())
          set(key, CaseValue(*d));
        else if (auto i = value.value_exact<int64_t>())
          set(key, CaseValue(static_cast<long>(*i)));
        else if (auto b = value.value_exact<bool>())
          set(key, CaseValue(*b));
        else if (auto s = value.value_exact<std::string>())
          set(key, CaseValue(*s));
        else
          throw InputError(key + " has an unsupported type");
      } catch (const InputError& e) {
        throw InputError("case file " + file + ": " + e.what());
      }
    }
  }
}

double CaseConfig::number(const std::string& key) const {
  return std::get<double>(values_.at(key));
}
long CaseConfig::integer(const std::string& key) const { return std::get<long>(values_.at(key)); }
bool CaseConfig::flag(const std::string& key) const { return std::get<bool>(values_.at(key)); }
const std::string& CaseConfig::text(const std::string& key) const {
  return std::get<std::string>(values_.at(key));
}

DiscCase CaseConfig::toDiscCase() const {
  validate();
  DiscCase c;
  c.disc.radius = 0.5 * number("pan.diameter_m");
  c.disc.depth = number("pan.depth_m");
  c.disc.inclination = number("run.inclination_deg") * kDeg;
  c.fillFraction = number("run.fill_degree_percent") / 100.0;
  c.solidFraction = number("run.solid_fraction");
  c.beadDiameter = number("beads.diameter_m");
  c.spinSpeed = number("run.speed_rpm") * 2.0 * std::numbers::pi / 60.0;
  c.materials.particle = Material{"glass", number("beads.density_kg_m3"),
                                  number("beads.shear_modulus_pa"), number("beads.poisson")};
  c.materials.wall = Material{"stainless steel", number("wall.density_kg_m3"),
                              number("wall.shear_modulus_pa"), number("wall.poisson")};
  c.materials.particleParticle = {number("pp.restitution"), number("pp.static_friction"),
                                  number("pp.rolling_friction")};
  c.materials.particleWall = {number("pw.restitution"), number("pw.static_friction"),
                              number("pw.rolling_friction")};
  c.world.timeStep = number("run.time_step_s");
  c.world.forceTimeStep = flag("run.force_time_step");
  c.world.rollingModel = parseRollingModel(text("run.rolling_model"));
  c.seed = static_cast<std::uint64_t>(integer("run.seed"));
  c.maxSettleTime = number("run.settle_max_s");
  c.minSettleTime = number("run.settle_min_s");
  return c;
}

void CaseConfig::validate() const {
  for (const auto& k : caseKeys()) {
    const CaseValue& v = values_.at(k.name);
    if (const double* d = std::get_if<double>(&v)) checkRange(k, *d);
  }
  if (number("run.window_s") > number("run.time_s"))
    throw InputError("run.window_s = " + formatValue(values_.at("run.window_s")) +
                     " s is longer than run.time_s = " + formatValue(values_.at("run.time_s")) +
                     " s; valid: (0, run.time_s]");
  if (number("run.settle_min_s") > number("run.settle_max_s"))
    throw InputError("run.settle_min_s = " + formatValue(values_.at("run.settle_min_s")) +
                     " s is longer than run.settle_max_s = " +
                     formatValue(values_.at("run.settle_max_s")) + " s; valid: [0, settle_max_s]");
  if (number("beads.diameter_m") * 4.0 > number("pan.depth_m"))
    throw InputError("beads.diameter_m must be below a quarter of pan.depth_m");
  if (!flag("run.force_time_step")) {
    const double r = 0.5 * number("beads.diameter_m");
    MaterialSet ms;
    ms.particle = Material{"", number("beads.density_kg_m3"), number("beads.shear_modulus_pa"),
                           number("beads.poisson")};
    ms.wall = Material{"", number("wall.density_kg_m3"), number("wall.shear_modulus_pa"),
                       number("wall.poisson")};
    const TimeStepCheck check =
        checkTimeStep(ms, r, WorldSettings{}.impactSpeed, number("run.time_step_s"));
    if (!check.ok) {
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    "run.time_step_s = %g s is above the stability limit; valid: (0, %.3g] s",
                    check.timeStep, std::min(check.rayleighLimit, check.contactLimit));
      throw InputError(std::string(buf) + " (" + check.message +
                       "); set run.force_time_step = true (--force) to run anyway");
    }
  }
}

std::string CaseConfig::toToml() const {
  std::ostringstream out;
  out << "# discsim case, resolved (every key, with its unit)\n";
  std::string section;
  for (const auto& k : caseKeys()) {
    const std::string name = k.name;
    const std::string sec = name.substr(0, name.find('.'));
    if (sec != section) {
      out << (section.empty() ? "" : "\n") << "[" << sec << "]\n";
      section = sec;
    }
    out << name.substr(name.find('.') + 1) << " = " << formatValue(values_.at(name));
    out << "  # " << (k.unit[0] ? std::string(k.unit) + "; " : "") << k.description << "\n";
  }
  return out.str();
}

std::string caseKeyHelp() {
  std::ostringstream out;
  out << "Case file keys (TOML sections [run], [pan], [beads], [wall], [pp], [pw], [output]);\n"
         "any key can also be set with --set section.key=value:\n";
  for (const auto& k : caseKeys()) {
    out << "  " << k.name << " = " << formatValue(k.defaultValue);
    if (k.unit[0]) out << " " << k.unit;
    if (k.defaultValue.index() <= 1) out << "  range " << rangeText(k);
    out << "\n      " << k.description << "\n";
  }
  return out.str();
}

}  // namespace discsim
