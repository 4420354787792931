// SPDX-License-Identifier: MIT
#include "campaign.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <map>
#include <ostream>
#include <sstream>
#include <thread>

#include "atomic_file.h"
#include "physics/thread_pool.h"

namespace discsim::doe {

namespace fs = std::filesystem;

namespace {

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string naturalHeader(const Factor& f) {
  return f.unit.empty() ? f.name : f.name + "_" + f.unit;
}

nlohmann::json designToJson(const Design& d) {
  nlohmann::json j;
  j["format"] = "discsim-campaign-1";
  j["design"] = d.id;
  j["description"] = d.description;
  j["notes"] = d.notes;
  j["cubic_terms"] = d.cubicTerms;
  for (const auto& f : d.factors) {
    nlohmann::json levels = nlohmann::json::array();
    for (const auto& [c, v] : f.levels) levels.push_back({c, v});
    j["factors"].push_back({{"name", f.name},
                            {"key", f.key},
                            {"unit", f.unit},
                            {"centre", f.centre},
                            {"step", f.step},
                            {"levels", levels}});
  }
  for (const auto& r : d.runs) {
    nlohmann::json fixed = nlohmann::json::object();
    for (const auto& [k, v] : r.fixed) fixed[k] = v;
    j["runs"].push_back({{"name", r.name},
                         {"group", r.group},
                         {"kind", r.kind},
                         {"coded", r.coded},
                         {"natural", r.natural},
                         {"fixed", fixed}});
  }
  return j;
}

Design designFromJson(const nlohmann::json& j) {
  Design d;
  d.id = j.at("design").get<std::string>();
  d.description = j.value("description", "");
  d.notes = j.value("notes", "");
  d.cubicTerms = j.value("cubic_terms", false);
  for (const auto& f : j.at("factors")) {
    Factor factor{
        f.at("name").get<std::string>(), f.at("key").get<std::string>(), f.value("unit", ""),
        f.at("centre").get<double>(),    f.at("step").get<double>(),     {}};
    for (const auto& l : f.value("levels", nlohmann::json::array()))
      factor.levels.emplace_back(l.at(0).get<double>(), l.at(1).get<double>());
    d.factors.push_back(factor);
  }
  for (const auto& r : j.at("runs")) {
    Run run;
    run.name = r.at("name").get<std::string>();
    run.group = r.value("group", "");
    run.kind = r.value("kind", "");
    run.coded = r.at("coded").get<std::vector<double>>();
    run.natural = r.at("natural").get<std::vector<double>>();
    const nlohmann::json fixed = r.value("fixed", nlohmann::json::object());
    for (const auto& [k, v] : fixed.items()) run.fixed.emplace_back(k, v.get<double>());
    if (run.coded.size() != d.factors.size() || run.natural.size() != d.factors.size())
      throw std::runtime_error("run " + run.name + " has the wrong number of factor values");
    d.runs.push_back(run);
  }
  return d;
}

std::string designCsv(const Design& d) {
  std::ostringstream o;
  o << "run,group,kind";
  for (const auto& f : d.factors) o << "," << f.name << "_coded";
  for (const auto& f : d.factors) o << "," << naturalHeader(f);
  o << "\n";
  for (const auto& r : d.runs) {
    o << r.name << "," << r.group << "," << r.kind;
    for (double c : r.coded) o << "," << number(c);
    for (double v : r.natural) o << "," << number(v);
    o << "\n";
  }
  return o.str();
}

std::string stamp() {
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%H:%M:%S", std::localtime(&now));
  return buf;
}

std::string duration(double s) {
  char buf[32];
  const long t = std::lround(s);
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t % 3600) / 60);
  else
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  return buf;
}

/// An exclusive, non-blocking lock on CAMPAIGN/runs/NAME.lock; -1 when another process holds it.
int tryLock(const fs::path& lockFile) {
  const int fd = ::open(lockFile.c_str(), O_RDWR | O_CREAT, 0644);
  if (fd < 0) throw std::runtime_error("cannot open " + lockFile.string());
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

std::atomic<int> gStopSignal{0};
extern "C" void onStopSignal(int sig) { gStopSignal = sig; }

}  // namespace

fs::path Campaign::caseFile(const Run& r) const { return dir / "cases" / (r.name + ".toml"); }
fs::path Campaign::runDir(const Run& r) const { return dir / "runs" / r.name; }
fs::path Campaign::logFile(const Run& r) const { return dir / "runs" / (r.name + ".log"); }

nlohmann::json Campaign::summary(const Run& r) const {
  const fs::path p = runDir(r) / "summary.json";
  std::ifstream in(p);
  if (!in) throw InputError(p.string() + ": not found (run " + r.name + " is not finished)");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(p.string() + ": malformed (" + e.what() + ")");
  }
}

Campaign planCampaign(const fs::path& dir, const Design& design, const CaseConfig& base) {
  if (fs::exists(dir))
    throw InputError("campaign directory " + dir.string() +
                     " already exists: choose another --out or remove it");
  if (design.runs.empty()) throw InputError("the design has no runs");
  // Every case first, so that nothing is written for a design with a bad run.
  std::vector<std::string> cases;
  for (const auto& r : design.runs) {
    CaseConfig config = base;
    try {
      for (std::size_t i = 0; i < design.factors.size(); ++i)
        config.set(design.factors[i].key, CaseValue(r.natural[i]));
      for (const auto& [key, value] : r.fixed) config.set(key, CaseValue(value));
      config.validate();
    } catch (const InputError& e) {
      throw InputError("design " + design.id + ", " + r.name + ": " + e.what());
    }
    std::ostringstream head;
    head << "# campaign " << dir.filename().string() << ", design " << design.id << ", " << r.name
         << (r.group.empty() ? "" : " (" + r.group + ")") << ", " << r.kind << ": coded (";
    for (std::size_t i = 0; i < r.coded.size(); ++i) head << (i ? ", " : "") << number(r.coded[i]);
    head << ") ->";
    for (std::size_t i = 0; i < r.natural.size(); ++i)
      head << " " << design.factors[i].name << " " << number(r.natural[i])
           << (design.factors[i].unit.empty() ? "" : " " + design.factors[i].unit);
    head << "\n";
    cases.push_back(head.str() + config.toToml());
  }
  const fs::path work = dir.string() + ".planning";
  fs::remove_all(work);
  fs::create_directories(work / "cases");
  fs::create_directories(work / "runs");
  for (std::size_t i = 0; i < design.runs.size(); ++i)
    writeFileAtomically(work / "cases" / (design.runs[i].name + ".toml"),
                        [&](std::ostream& o) { o << cases[i]; });
  writeFileAtomically(work / "design.csv", [&](std::ostream& o) { o << designCsv(design); });
  writeFileAtomically(work / "campaign.json",
                      [&](std::ostream& o) { o << designToJson(design).dump(2) << "\n"; });
  if (dir.has_parent_path()) fs::create_directories(dir.parent_path());
  fs::rename(work, dir);
  return Campaign{dir, design};
}

Campaign loadCampaign(const fs::path& dir) {
  const fs::path file = dir / "campaign.json";
  std::ifstream in(file);
  if (!in)
    throw InputError("campaign " + dir.string() + ": " + file.string() +
                     " not found (plan one with discsim doe plan --out " + dir.string() + ")");
  try {
    return Campaign{dir, designFromJson(nlohmann::json::parse(in))};
  } catch (const std::exception& e) {
    throw InputError(file.string() + ": malformed campaign file (" + e.what() + ")");
  }
}

const char* statusName(RunStatus s) {
  switch (s) {
    case RunStatus::Pending:
      return "pending";
    case RunStatus::Started:
      return "started";
    case RunStatus::Checkpointed:
      return "checkpointed";
    case RunStatus::Running:
      return "running";
    case RunStatus::Done:
      return "done";
    case RunStatus::Failed:
      return "failed";
  }
  return "?";
}

RunStatus runStatus(const Campaign& c, const Run& r) {
  const fs::path out = c.runDir(r);
  const fs::path partial = out.string() + ".partial";
  if (fs::exists(out / "summary.json") && !fs::exists(partial)) return RunStatus::Done;
  const fs::path lock = out.string() + ".lock";
  if (fs::exists(lock)) {
    const int fd = tryLock(lock);
    if (fd < 0) return RunStatus::Running;
    ::close(fd);
  }
  if (fs::exists(out.string() + ".failed")) return RunStatus::Failed;
  if (fs::exists(partial / "checkpoint.bin") || fs::exists(partial / "checkpoint.prev.bin"))
    return RunStatus::Checkpointed;
  if (fs::exists(partial)) return RunStatus::Started;
  return RunStatus::Pending;
}

void printStatus(const Campaign& c, std::ostream& out) {
  std::map<std::string, int> counts;
  out << "campaign " << c.dir.string() << ": design " << c.design.id << ", " << c.design.runs.size()
      << " runs\n";
  for (const auto& r : c.design.runs) {
    const RunStatus s = runStatus(c, r);
    ++counts[statusName(s)];
    out << "  " << r.name << (r.group.empty() ? "" : " " + r.group) << "  " << statusName(s);
    if (s == RunStatus::Done) {
      try {
        const nlohmann::json j = c.summary(r);
        char buf[128];
        std::snprintf(buf, sizeof buf, "  wall %s, contacts_per_bead %.4g",
                      duration(j.value("wall_time_s", 0.0)).c_str(),
                      j.value("contacts_per_bead", std::nan("")));
        out << buf;
      } catch (const std::exception&) {
      }
    }
    out << "\n";
  }
  out << "total:";
  for (const auto& [name, n] : counts) out << " " << n << " " << name;
  out << "\n";
}

std::vector<const Run*> selectRuns(const Campaign& c, const std::vector<std::string>& only) {
  std::vector<const Run*> runs;
  if (only.empty()) {
    for (const auto& r : c.design.runs) runs.push_back(&r);
    return runs;
  }
  for (const std::string& s : only) {
    const Run* found = nullptr;
    for (const auto& r : c.design.runs)
      if (r.name == s) found = &r;
    if (!found && !s.empty() && s.find_first_not_of("0123456789") == std::string::npos) {
      const unsigned long k = std::stoul(s);
      if (k >= 1 && k <= c.design.runs.size()) found = &c.design.runs[k - 1];
    }
    if (!found)
      throw InputError("--only " + s + ": no such run; valid: 1-" +
                       std::to_string(c.design.runs.size()) + " or a run name (" +
                       c.design.runs.front().name + " ...)");
    runs.push_back(found);
  }
  return runs;
}

std::vector<std::string> scalarFields(const nlohmann::json& summary) {
  std::vector<std::string> fields;
  for (const auto& [k, v] : summary.items())
    if (v.is_number() || v.is_boolean() || v.is_null()) fields.push_back(k);
  return fields;
}

int collectResults(const Campaign& c) {
  std::vector<std::string> fields;
  std::vector<nlohmann::json> summaries;
  int done = 0;
  for (const auto& r : c.design.runs) {
    nlohmann::json j;
    if (runStatus(c, r) == RunStatus::Done) {
      j = c.summary(r);
      ++done;
      for (const auto& f : scalarFields(j))
        if (std::find(fields.begin(), fields.end(), f) == fields.end()) fields.push_back(f);
    }
    summaries.push_back(j);
  }
  const std::string design = designCsv(c.design);
  std::istringstream lines(design);
  std::string line;
  std::ostringstream o;
  std::getline(lines, line);
  o << line << ",status";
  for (const auto& f : fields) o << "," << f;
  o << "\n";
  for (std::size_t i = 0; i < c.design.runs.size(); ++i) {
    std::getline(lines, line);
    o << line << "," << statusName(runStatus(c, c.design.runs[i]));
    for (const auto& f : fields) {
      o << ",";
      const nlohmann::json& j = summaries[i];
      if (!j.is_object() || !j.contains(f)) continue;
      const auto& v = j[f];
      if (v.is_boolean())
        o << (v.get<bool>() ? 1 : 0);
      else if (v.is_number())
        o << number(v.get<double>());
    }
    o << "\n";
  }
  writeFileAtomically(c.dir / "results.csv", [&](std::ostream& s) { s << o.str(); });
  return done;
}

int runLocal(const Campaign& c, const LocalRunOptions& options, std::ostream& out) {
  if (options.jobs < 1) throw InputError("-j " + std::to_string(options.jobs) + ": at least 1");
  if (options.binary.empty() || !fs::exists(options.binary))
    throw std::runtime_error("discsim executable not found: " + options.binary.string());
  const std::vector<const Run*> selected = selectRuns(c, options.only);
  fs::create_directories(c.dir / "runs");

  struct Child {
    const Run* run;
    int lockFd;
    std::chrono::steady_clock::time_point start;
  };
  std::vector<const Run*> queue;
  int done = 0, failed = 0, elsewhere = 0;
  for (const Run* r : selected) {
    const RunStatus s = runStatus(c, *r);
    if (s == RunStatus::Done)
      ++done;
    else if (s == RunStatus::Running)
      ++elsewhere;
    else
      queue.push_back(r);
  }
  const int total = static_cast<int>(selected.size());
  const auto wallStart = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
  };
  std::map<pid_t, Child> running;
  auto summaryLine = [&] {
    // Counted on disk: other processes (a second doe run, Slurm tasks) may finish runs too.
    done = 0;
    for (const Run* r : selected) done += runStatus(c, *r) == RunStatus::Done ? 1 : 0;
    char buf[200];
    std::snprintf(
        buf, sizeof buf,
        "[%s] progress: %d/%d done, %zu running, %zu waiting, %d failed%s, elapsed %s",
        stamp().c_str(), done, total, running.size(), queue.size(), failed,
        elsewhere
            ? std::string(", ").append(std::to_string(elsewhere)).append(" run elsewhere").c_str()
            : "",
        duration(elapsed()).c_str());
    out << buf << std::endl;
  };
  out << "campaign " << c.dir.string() << ": " << total << " runs, " << done << " already done, "
      << queue.size() << " to run, " << options.jobs << " at a time" << std::endl;

  gStopSignal = 0;
  struct sigaction action {};
  action.sa_handler = onStopSignal;
  sigemptyset(&action.sa_mask);
  struct sigaction oldInt {
  }, oldTerm{};
  sigaction(SIGINT, &action, &oldInt);
  sigaction(SIGTERM, &action, &oldTerm);

  auto start = [&](const Run* r) {
    const fs::path outDir = c.runDir(*r);
    const int fd = tryLock(outDir.string() + ".lock");
    if (fd < 0) {
      ++elsewhere;
      return;
    }
    // Another process (a second doe run, a Slurm task) may have finished it since we looked.
    if (fs::exists(outDir / "summary.json") && !fs::exists(outDir.string() + ".partial")) {
      ::close(fd);
      ++done;
      out << "[" << stamp() << "] " << r->name << " was finished by another process" << std::endl;
      return;
    }
    fs::remove(outDir.string() + ".failed");
    const fs::path partial = outDir.string() + ".partial";
    // A partial run with its case resumes (from its checkpoint, or from the start when it was
    // killed before the first one); anything else starts afresh.
    const bool resume = fs::exists(partial / "case.toml");
    if (!resume) fs::remove_all(partial);
    std::vector<std::string> args = {options.binary.string(), "run"};
    if (resume)
      args.insert(args.end(), {"--resume", outDir.string()});
    else
      args.insert(args.end(), {c.caseFile(*r).string(), "--out", outDir.string()});
    args.push_back("--no-progress");
    // The runs share the cores: each gets its share of the threads (results do not depend on it).
    args.push_back("--threads");
    args.push_back(std::to_string(std::max(1, defaultThreadCount() / std::max(1, options.jobs))));
    const std::string log = c.logFile(*r).string();
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error("fork failed");
    if (pid == 0) {
      // The run dies with the campaign (as if the whole job were killed); it resumes later.
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != parent) ::_exit(127);
      const int logFd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (logFd >= 0) {
        ::dup2(logFd, 1);
        ::dup2(logFd, 2);
        ::close(logFd);
      }
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    running[pid] = Child{r, fd, std::chrono::steady_clock::now()};
    out << "[" << stamp() << "] " << r->name << (r->group.empty() ? "" : " " + r->group)
        << (resume ? " resumes" : " starts") << "  (log " << log << ")" << std::endl;
  };

  double nextStatus = options.statusIntervalSeconds;
  while ((!queue.empty() || !running.empty())) {
    if (gStopSignal) break;
    while (!queue.empty() && static_cast<int>(running.size()) < options.jobs) {
      const Run* r = queue.front();
      queue.erase(queue.begin());
      start(r);
    }
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid <= 0) {
      if (running.empty()) continue;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      if (options.statusIntervalSeconds > 0 && elapsed() >= nextStatus) {
        summaryLine();
        nextStatus = elapsed() + options.statusIntervalSeconds;
      }
      continue;
    }
    auto it = running.find(pid);
    if (it == running.end()) continue;
    const Child child = it->second;
    running.erase(it);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - child.start).count();
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    const Run& r = *child.run;
    char buf[256];
    if (runStatus(c, r) == RunStatus::Done || (fs::exists(c.runDir(r) / "summary.json") &&
                                               !fs::exists(c.runDir(r).string() + ".partial"))) {
      ++done;
      double cpb = std::nan("");
      try {
        cpb = c.summary(r).value("contacts_per_bead", std::nan(""));
      } catch (const std::exception&) {
      }
      std::snprintf(buf, sizeof buf, "[%s] %s done in %s%s (contacts_per_bead %.4g)",
                    stamp().c_str(), r.name.c_str(), duration(seconds).c_str(),
                    code == 1 ? ", with warnings: beads lost or NaN, see its log" : "", cpb);
    } else {
      ++failed;
      std::ofstream(c.runDir(r).string() + ".failed") << "exit status " << code << "\n";
      std::snprintf(buf, sizeof buf, "[%s] %s FAILED (exit status %d) after %s: see %s",
                    stamp().c_str(), r.name.c_str(), code, duration(seconds).c_str(),
                    c.logFile(r).c_str());
    }
    ::close(child.lockFd);
    out << buf << std::endl;
    summaryLine();
  }
  int result = failed ? 1 : 0;
  if (gStopSignal) {
    out << "[" << stamp() << "] interrupted (signal " << gStopSignal.load() << "): stopping "
        << running.size() << " runs; they resume on the next discsim doe run" << std::endl;
    for (const auto& [pid, child] : running) ::kill(pid, SIGTERM);
    for (const auto& [pid, child] : running) {
      int status = 0;
      ::waitpid(pid, &status, 0);
      ::close(child.lockFd);
    }
    running.clear();
    result = 130;
  }
  sigaction(SIGINT, &oldInt, nullptr);
  sigaction(SIGTERM, &oldTerm, nullptr);
  const int finished = collectResults(c);
  out << "campaign " << c.dir.string() << ": " << finished << "/" << c.design.runs.size()
      << " runs done; wall time of this call " << duration(elapsed()) << "; results in "
      << (c.dir / "results.csv").string() << std::endl;
  if (result == 0 && elsewhere > 0) result = 1;
  return result;
}

}  // namespace discsim::doe
