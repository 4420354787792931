// SPDX-License-Identifier: MIT
#include "vtu_reader.h"

#include <charconv>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>

#include "case_file.h"

namespace discsim {
namespace {

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read " + path.string());
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// The text between the '>' of the DataArray named `name` and its closing tag.
std::string_view arrayText(const std::string& xml, const std::string& name,
                           const std::filesystem::path& path) {
  const std::string key = "Name=\"" + name + "\"";
  const auto at = xml.find(key);
  if (at == std::string::npos) throw InputError(path.string() + ": no DataArray " + name);
  const auto open = xml.find('>', at);
  const auto close = xml.find("</DataArray>", at);
  if (open == std::string::npos || close == std::string::npos || close < open)
    throw InputError(path.string() + ": DataArray " + name + " is not closed");
  return std::string_view(xml).substr(open + 1, close - open - 1);
}

std::vector<double> numbers(std::string_view text, const std::string& name,
                            const std::filesystem::path& path) {
  std::vector<double> out;
  const char* p = text.data();
  const char* end = p + text.size();
  while (true) {
    while (p < end && (*p == ' ' || *p == '\n' || *p == '\r' || *p == '\t')) ++p;
    if (p >= end) break;
    double v = 0;
    const auto r = std::from_chars(p, end, v);
    if (r.ec != std::errc()) throw InputError(path.string() + ": bad number in " + name);
    out.push_back(v);
    p = r.ptr;
  }
  return out;
}

std::vector<double> array(const std::string& xml, const std::string& name, std::size_t count,
                          const std::filesystem::path& path) {
  auto v = numbers(arrayText(xml, name, path), name, path);
  if (v.size() != count)
    throw InputError(path.string() + ": DataArray " + name + " has " + std::to_string(v.size()) +
                     " values, expected " + std::to_string(count));
  return v;
}

std::string attribute(const std::string& tag, const std::string& name) {
  const std::string key = name + "=\"";
  const auto at = tag.find(key);
  if (at == std::string::npos) return {};
  const auto end = tag.find('"', at + key.size());
  return tag.substr(at + key.size(), end - at - key.size());
}

std::string unescape(std::string s) {
  const std::pair<const char*, char> entities[] = {
      {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}, {"&amp;", '&'}};
  for (const auto& [entity, c] : entities)
    for (std::size_t at; (at = s.find(entity)) != std::string::npos;)
      s.replace(at, std::char_traits<char>::length(entity), 1, c);
  return s;
}

}  // namespace

VtuSnapshot readVtu(const std::filesystem::path& path) {
  const std::string xml = slurp(path);
  const auto piece = xml.find("<Piece ");
  if (piece == std::string::npos)
    throw InputError(path.string() + ": not a discsim VTU (no Piece)");
  const std::string points =
      attribute(xml.substr(piece, xml.find('>', piece) - piece), "NumberOfPoints");
  char* end = nullptr;
  const unsigned long long n = std::strtoull(points.c_str(), &end, 10);
  if (points.empty() || *end != '\0') throw InputError(path.string() + ": bad NumberOfPoints");
  VtuSnapshot s;
  const auto time = numbers(arrayText(xml, "TIME", path), "TIME", path);
  if (time.size() != 1) throw InputError(path.string() + ": TIME must hold one value");
  s.time = time[0];
  const auto pos = array(xml, "position", 3 * n, path);
  const auto vel = array(xml, "velocity", 3 * n, path);
  s.radius = array(xml, "radius", n, path);
  const auto contacts = array(xml, "contacts", n, path);
  const auto lost = array(xml, "lost", n, path);
  s.position.resize(n);
  s.velocity.resize(n);
  s.contacts.resize(n);
  s.lost.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.position[i] = {pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]};
    s.velocity[i] = {vel[3 * i], vel[3 * i + 1], vel[3 * i + 2]};
    s.contacts[i] = static_cast<int>(contacts[i]);
    s.lost[i] = lost[i] != 0 ? 1 : 0;
  }
  return s;
}

std::vector<std::pair<double, std::string>> readPvd(const std::filesystem::path& path) {
  const std::string xml = slurp(path);
  std::vector<std::pair<double, std::string>> out;
  for (auto at = xml.find("<DataSet "); at != std::string::npos;
       at = xml.find("<DataSet ", at + 1)) {
    const std::string tag = xml.substr(at, xml.find('>', at) - at);
    const std::string t = attribute(tag, "timestep"), file = attribute(tag, "file");
    double time = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), time);
    if (t.empty() || r.ec != std::errc() || file.empty())
      throw InputError(path.string() + ": DataSet without timestep or file");
    out.emplace_back(time, unescape(file));
  }
  return out;
}

}  // namespace discsim
