// SPDX-License-Identifier: MIT
#include "report.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iterator>
#include <sstream>

#include "atomic_file.h"

namespace discsim::doe {

namespace fs = std::filesystem;

std::string base64(const std::string& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += table[(v >> 6) & 63];
    out += table[v & 63];
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == bytes.size()) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8);
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += table[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

std::string htmlEscape(const std::string& text) {
  std::string s;
  for (char ch : text) {
    switch (ch) {
      case '&':
        s += "&amp;";
        break;
      case '<':
        s += "&lt;";
        break;
      case '>':
        s += "&gt;";
        break;
      case '"':
        s += "&quot;";
        break;
      default:
        s += ch;
    }
  }
  return s;
}

namespace {

std::string num(const nlohmann::json& v, int digits = 5) {
  if (!v.is_number()) return v.is_boolean() ? (v.get<bool>() ? "yes" : "no") : "&ndash;";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v.get<double>());
  return buf;
}

std::string num(double v, int digits = 5) { return num(nlohmann::json(v), digits); }

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string duration(double s) {
  char buf[40];
  const long t = std::lround(s);
  std::snprintf(buf, sizeof buf, "%ldh %02ldm %02lds", t / 3600, (t % 3600) / 60, t % 60);
  return buf;
}

void fitSection(std::ostream& h, const fs::path& dir, const nlohmann::json& j) {
  const nlohmann::json& m = j["model"];
  h << "<h2>Fit of " << htmlEscape(j.value("response", ""))
    << (j.value("group", "").empty() ? "" : " &mdash; group " + htmlEscape(j["group"]))
    << "</h2>\n";
  h << "<p class=\"eq\">" << htmlEscape(j.value("equation", "")) << "</p>\n";
  h << "<p>R&sup2; = " << num(m["r2"], 4) << ", adjusted R&sup2; = " << num(m["adj_r2"], 4)
    << ", n = " << m.value("n", 0) << ", F = " << num(m["f"], 4) << " (p = " << num(m["p_f"], 3)
    << "). Model before elimination: " << htmlEscape(j.value("model_terms", "quadratic"))
    << " terms in the coded variables" << (j.value("cubic", false) ? " with cubic terms" : "")
    << ", backward elimination at the " << num(100 * j.value("alpha", 0.05), 3)
    << " % level (t-tests); full model: R&sup2; = " << num(j["full_model"]["r2"], 4) << ".</p>\n";
  h << "<table><tr><th>term</th><th>estimate</th><th>std. error</th><th>t</th><th>p</th></tr>\n";
  for (const auto& c : m["coefficients"])
    h << "<tr><td>" << htmlEscape(c["term"]) << "</td><td>" << num(c["estimate"]) << "</td><td>"
      << num(c["std_error"]) << "</td><td>" << num(c["t"], 4) << "</td><td>" << num(c["p"], 3)
      << "</td></tr>\n";
  h << "</table>\n";
  if (!j.value("not_estimable", nlohmann::json::array()).empty()) {
    h << "<p>Not estimable from the finished runs (left out of the model):";
    for (const auto& t : j["not_estimable"]) h << " " << htmlEscape(t.get<std::string>());
    h << "</p>\n";
  }
  if (!m["eliminated"].empty()) {
    h << "<p>Eliminated, in order (p when removed):";
    for (const auto& c : m["eliminated"])
      h << " " << htmlEscape(c["term"]) << " (" << num(c["p"], 3) << ")";
    h << "</p>\n";
  }
  h << "<h3>ANOVA</h3>\n<table><tr><th>source</th><th>df</th><th>SS</th><th>MS</th><th>F</th>"
       "<th>p</th></tr>\n";
  for (const auto& r : m["anova"])
    h << "<tr><td>" << htmlEscape(r["source"]) << "</td><td>" << num(r["df"]) << "</td><td>"
      << num(r["ss"]) << "</td><td>" << num(r["ms"]) << "</td><td>" << num(r["f"], 4) << "</td><td>"
      << num(r["p"], 3) << "</td></tr>\n";
  h << "</table>\n";
  for (const auto& name : j.value("images", std::vector<std::string>{})) {
    const fs::path img = dir / name;
    if (!fs::exists(img)) continue;
    h << "<figure><img alt=\"" << htmlEscape(name) << "\" src=\"data:image/png;base64,"
      << base64(slurp(img)) << "\"><figcaption>" << htmlEscape(name) << "</figcaption></figure>\n";
  }
  h << "<h3>Observed and fitted</h3>\n<table><tr><th>run</th><th>observed</th><th>fitted</th>"
       "<th>residual</th></tr>\n";
  for (const auto& d : j["data"])
    h << "<tr><td>" << htmlEscape(d["run"]) << "</td><td>" << num(d["observed"]) << "</td><td>"
      << num(d["fitted"]) << "</td><td>" << num(d["residual"], 3) << "</td></tr>\n";
  h << "</table>\n";
  const bool havePng = !j.value("images", std::vector<std::string>{}).empty();
  if (!havePng)
    h << "<p>Plot data (no images): pareto.csv and contour-*.csv in " << htmlEscape(dir.string())
      << ".</p>\n";
}

}  // namespace

fs::path writeReport(const Campaign& c) {
  const auto& d = c.design;
  std::ostringstream h;
  const std::time_t now = std::time(nullptr);
  char date[40];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>discsim campaign "
    << htmlEscape(c.dir.filename().string()) << "</title>\n<style>\n"
    << "body{font-family:sans-serif;max-width:75em;margin:1em auto;padding:0 1em;color:#222}\n"
    << "table{border-collapse:collapse;margin:0.5em 0;font-size:0.9em}\n"
    << "td,th{border:1px solid #bbb;padding:0.15em 0.5em;text-align:right}\n"
    << "th{background:#eee} td:first-child{text-align:left}\n"
    << ".eq{font-family:monospace;font-size:1.05em;background:#f4f4f4;padding:0.5em}\n"
    << "img{max-width:100%;border:1px solid #ddd} figure{display:inline-block;max-width:48%;"
       "margin:0.5em}\n</style></head><body>\n";
  h << "<h1>Campaign " << htmlEscape(c.dir.filename().string()) << "</h1>\n";
  h << "<p><b>Design " << htmlEscape(d.id) << "</b>: " << htmlEscape(d.description) << "</p>\n";
  h << "<p>" << htmlEscape(d.notes) << "</p>\n";

  // Design table with status and responses.
  const char* responses[] = {"contacts_per_bead",   "fc_max_N", "departure_angle_deg",
                             "steady_state_time_s", "beads",    "wall_time_s"};
  int done = 0;
  double wall = 0.0;
  fs::file_time_type first{}, last{};
  int timed = 0;
  std::ostringstream rows;
  for (const auto& r : d.runs) {
    const RunStatus s = runStatus(c, r);
    nlohmann::json j;
    if (s == RunStatus::Done) {
      j = c.summary(r);
      ++done;
      wall += j.value("wall_time_s", 0.0);
      // A run's case.toml is written when it starts, its summary.json when it ends.
      std::error_code e1, e2;
      const auto started = fs::last_write_time(c.runDir(r) / "case.toml", e1);
      const auto ended = fs::last_write_time(c.runDir(r) / "summary.json", e2);
      if (!e1 && !e2) {
        if (++timed == 1 || started < first) first = started;
        if (timed == 1 || ended > last) last = ended;
      }
    }
    rows << "<tr><td>" << htmlEscape(r.name) << "</td>";
    if (!d.runs.front().group.empty()) rows << "<td>" << htmlEscape(r.group) << "</td>";
    rows << "<td>" << htmlEscape(r.kind) << "</td>";
    for (double v : r.coded) rows << "<td>" << num(v, 4) << "</td>";
    for (double v : r.natural) rows << "<td>" << num(v, 5) << "</td>";
    rows << "<td>" << statusName(s) << "</td>";
    for (const char* f : responses)
      rows << "<td>" << (j.is_object() && j.contains(f) ? num(j[f]) : "&ndash;") << "</td>";
    rows << "</tr>\n";
  }
  h << "<p>" << done << " of " << d.runs.size() << " runs done; wall time of the finished runs "
    << duration(wall) << " (sum over runs)";
  if (timed > 0)
    h << ", campaign wall time " << duration(std::chrono::duration<double>(last - first).count())
      << " (first run's start to last run's end)";
  h << ". Report written " << date << ".</p>\n";
  h << "<h2>Design and responses</h2>\n<table><tr><th>run</th>";
  if (!d.runs.front().group.empty()) h << "<th>group</th>";
  h << "<th>kind</th>";
  for (const auto& f : d.factors) h << "<th>" << htmlEscape(f.name) << "<br>coded</th>";
  for (const auto& f : d.factors)
    h << "<th>" << htmlEscape(f.name) << (f.unit.empty() ? "" : "<br>(" + htmlEscape(f.unit) + ")")
      << "</th>";
  h << "<th>status</th>";
  for (const char* f : responses) h << "<th>" << f << "</th>";
  h << "</tr>\n" << rows.str() << "</table>\n";

  // Fits.
  std::vector<fs::path> fits;
  if (fs::exists(c.dir / "fit"))
    for (const auto& e : fs::recursive_directory_iterator(c.dir / "fit"))
      if (e.path().filename() == "fit.json") fits.push_back(e.path());
  std::sort(fits.begin(), fits.end());
  if (fits.empty())
    h << "<p>No fit yet: <code>discsim doe fit " << htmlEscape(c.dir.string())
      << " --response contacts_per_bead</code>.</p>\n";
  for (const auto& p : fits) {
    std::ifstream in(p);
    try {
      fitSection(h, p.parent_path(), nlohmann::json::parse(in));
    } catch (const nlohmann::json::exception& e) {
      throw InputError(p.string() + ": malformed fit file (" + e.what() + ")");
    }
  }
  h << "</body></html>\n";
  const fs::path out = c.dir / "report.html";
  writeFileAtomically(out, [&](std::ostream& o) { o << h.str(); });
  return out;
}

}  // namespace discsim::doe
