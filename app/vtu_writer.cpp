// SPDX-License-Identifier: MIT
#include "vtu_writer.h"

#include <charconv>
#include <cstdint>
#include <ostream>
#include <system_error>

#include "atomic_file.h"

namespace discsim {
namespace {

/// Shortest text that reads back as exactly the same double.
void putDouble(std::ostream& out, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.write(buffer, result.ptr - buffer);
}

/// Up to this many values per line keeps the files readable and the lines short.
constexpr std::size_t kPerLine = 9;

template <class Value>
void dataArray(std::ostream& out, const char* type, const char* name, int components,
               std::size_t tuples, const Value& valueAt) {
  out << "        <DataArray type=\"" << type << "\" Name=\"" << name << "\" NumberOfComponents=\""
      << components << "\" format=\"ascii\">\n";
  const std::size_t count = tuples * static_cast<std::size_t>(components);
  for (std::size_t k = 0; k < count; ++k) {
    out << (k % kPerLine == 0 ? "          " : " ");
    valueAt(out, k / components, static_cast<int>(k % components));
    if (k % kPerLine == kPerLine - 1 || k + 1 == count) out << '\n';
  }
  out << "        </DataArray>\n";
}

void fieldTime(std::ostream& out, const char* name, double time) {
  out << "      <DataArray type=\"Float64\" Name=\"" << name
      << "\" NumberOfTuples=\"1\" format=\"ascii\">";
  putDouble(out, time);
  out << "</DataArray>\n";
}

std::string xmlEscape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace

void writeVtu(const std::filesystem::path& path, const World& world) {
  const ParticleStore& p = world.particles();
  const std::size_t n = p.size();
  // Points in bead-id order (World may keep its arrays in another order): point k is bead k in
  // every snapshot.
  const std::vector<int> at = p.indexOfId();
  const auto byId = [&at](auto valueAt) {
    return [&at, valueAt](std::ostream& o, std::size_t k, int c) {
      valueAt(o, static_cast<std::size_t>(at[k]), c);
    };
  };
  const std::vector<int> contacts = world.contactCounts();
  const Eigen::Vector3d g = world.settings().gravity;
  const bool haveForces = world.diagnostics().step > 0;
  const auto contactForce = [&](std::size_t i) -> Eigen::Vector3d {
    if (!haveForces || p.lost[i]) return Eigen::Vector3d::Zero();
    return p.load[i].force - p.mass[i] * g;
  };

  writeFileAtomically(path, [&](std::ostream& out) {
    const auto vec = [&](const std::vector<Eigen::Vector3d>& v) {
      return [&v](std::ostream& o, std::size_t i, int c) { putDouble(o, v[i][c]); };
    };
    out << "<?xml version=\"1.0\"?>\n"
           "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
           "header_type=\"UInt64\">\n"
           "  <UnstructuredGrid>\n"
           "    <FieldData>\n";
    fieldTime(out, "TIME", world.time());
    fieldTime(out, "TimeValue", world.time());
    out << "    </FieldData>\n"
        << "    <Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n << "\">\n"
        << "      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
    dataArray(out, "Int64", "id", 1, n,
              byId([&](std::ostream& o, std::size_t i, int) { o << p.id[i]; }));
    dataArray(out, "Float64", "radius", 1, n,
              byId([&](std::ostream& o, std::size_t i, int) { putDouble(o, p.radius[i]); }));
    dataArray(out, "Float64", "velocity", 3, n, byId(vec(p.velocity)));
    dataArray(out, "Float64", "speed", 1, n, byId([&](std::ostream& o, std::size_t i, int) {
                putDouble(o, p.velocity[i].norm());
              }));
    dataArray(out, "Float64", "angular_velocity", 3, n, byId(vec(p.angularVelocity)));
    dataArray(out, "Int32", "contacts", 1, n, byId([&](std::ostream& o, std::size_t i, int) {
                o << (i < contacts.size() ? contacts[i] : 0);
              }));
    dataArray(
        out, "Float64", "contact_force", 3, n,
        byId([&](std::ostream& o, std::size_t i, int c) { putDouble(o, contactForce(i)[c]); }));
    dataArray(out, "UInt8", "lost", 1, n,
              byId([&](std::ostream& o, std::size_t i, int) { o << (p.lost[i] ? 1 : 0); }));
    out << "      </PointData>\n"
           "      <Points>\n";
    dataArray(out, "Float64", "position", 3, n, byId(vec(p.position)));
    out << "      </Points>\n"
           "      <Cells>\n";
    dataArray(out, "Int64", "connectivity", 1, n,
              [](std::ostream& o, std::size_t i, int) { o << i; });
    dataArray(out, "Int64", "offsets", 1, n,
              [](std::ostream& o, std::size_t i, int) { o << i + 1; });
    constexpr int kVtkVertex = 1;
    dataArray(out, "UInt8", "types", 1, n,
              [](std::ostream& o, std::size_t, int) { o << kVtkVertex; });
    out << "      </Cells>\n"
           "    </Piece>\n"
           "  </UnstructuredGrid>\n"
           "</VTKFile>\n";
  });
}

void writePvd(const std::filesystem::path& path,
              const std::vector<std::pair<double, std::string>>& snapshots) {
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "<?xml version=\"1.0\"?>\n"
           "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
           "  <Collection>\n";
    for (const auto& [time, file] : snapshots) {
      out << "    <DataSet timestep=\"";
      putDouble(out, time);
      out << "\" group=\"\" part=\"0\" file=\"" << xmlEscape(file) << "\"/>\n";
    }
    out << "  </Collection>\n"
           "</VTKFile>\n";
  });
}

}  // namespace discsim
