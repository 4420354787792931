// SPDX-License-Identifier: MIT
#include "doe_cli.h"

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <set>
#include <sstream>

#include "analysis.h"
#include "campaign.h"
#include "case_file.h"
#include "report.h"
#include "slurm.h"

namespace discsim::doe {

namespace fs = std::filesystem;

namespace {

fs::path selfBinary() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the discsim executable (/proc/self/exe)");
  return p;
}

double parseNumber(const std::string& text, const std::string& what) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty() || !std::isfinite(v))
    throw InputError(what + ": '" + text + "' is not a number");
  return v;
}

/// "NAME=KEY:V1,V2[,V3...]" -> the factor and its natural values.
std::pair<Factor, std::vector<double>> parseFactor(const std::string& spec) {
  const std::string usage =
      "--factor " + spec + ": expected NAME=KEY:V1,V2[,...] (e.g. FD=run.fill_degree_percent:2,8)";
  const auto eq = spec.find('='), colon = spec.find(':', eq == std::string::npos ? 0 : eq);
  if (eq == std::string::npos || colon == std::string::npos || eq == 0) throw InputError(usage);
  Factor f;
  f.name = spec.substr(0, eq);
  f.key = spec.substr(eq + 1, colon - eq - 1);
  const CaseKey* key = nullptr;
  for (const auto& k : caseKeys())
    if (f.key == k.name) key = &k;
  if (!key) {
    const std::string hint = suggestKey(f.key);
    throw InputError("--factor " + spec + ": unknown case key '" + f.key + "'" +
                     (hint.empty() ? "" : "; did you mean '" + hint + "'?") +
                     " (discsim run --help lists every key)");
  }
  if (!std::holds_alternative<double>(key->defaultValue))
    throw InputError("--factor " + spec + ": " + f.key + " is not a real-valued key");
  f.unit = key->unit;
  std::vector<double> values;
  std::stringstream list(spec.substr(colon + 1));
  std::string item;
  while (std::getline(list, item, ',')) values.push_back(parseNumber(item, "--factor " + f.name));
  std::set<double> distinct(values.begin(), values.end());
  if (values.size() < 2 || distinct.size() != values.size())
    throw InputError(usage + ": at least two distinct values");
  const double lo = *distinct.begin(), hi = *distinct.rbegin();
  f.centre = 0.5 * (lo + hi);
  f.step = 0.5 * (hi - lo);
  return {f, values};
}

CaseConfig baseCase(const std::string& file, const std::optional<double>& time,
                    const std::optional<double>& window, const std::vector<std::string>& sets) {
  CaseConfig config;
  if (!file.empty()) config.loadFile(file);
  if (time) config.set("run.time_s", CaseValue(*time));
  if (window)
    config.set("run.window_s", CaseValue(*window));
  else if (time && config.number("run.window_s") > *time)  // like discsim run: the last third
    config.set("run.window_s", CaseValue(*time / 3.0));
  for (const std::string& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos) throw InputError("--set " + s + ": expected section.key=value");
    config.setFromText(s.substr(0, eq), s.substr(eq + 1));
  }
  return config;
}

std::string studyHelp() {
  std::string s = "Designs:\n";
  for (const auto& [id, text] : studyDesigns()) s += "  " + id + ": " + text + "\n";
  s += "  ccd: central composite on your --factor NAME=KEY:LOW,HIGH (coded -1/+1), full 2^k (or "
       "--half: 2^(k-1), generator x_k = x_1...x_(k-1)) + 2k axial at +-alpha (--alpha, default "
       "rotatable) + --centre points\n"
       "  factorial: full factorial on your --factor NAME=KEY:V1,V2,... (coded: min -1, max +1)\n";
  return s;
}

}  // namespace

DoeCli::DoeCli(CLI::App& app) {
  doe_ = app.add_subcommand(
      "doe", "Designs of experiments: plan a campaign, run it here or on Slurm, fit and report");
  doe_->require_subcommand(1);
  doe_->footer(
      "\nA campaign is a directory: campaign.json, design.csv, cases/, runs/, results.csv, "
      "slurm/, fit/, report.html.\nExample:\n  discsim doe plan --design operating-ccd --out "
      "campaigns/b --time 3 --window 1\n  discsim doe run campaigns/b -j 2\n  discsim doe fit "
      "campaigns/b --response contacts_per_bead\n  discsim doe report campaigns/b\n");

  plan_ = doe_->add_subcommand("plan", "Write a campaign: one case file per run and design.csv");
  plan_
      ->add_option("--design", design_,
                   "dem-ccd, operating-ccd, force-3k, profiles, ccd, factorial")
      ->required()
      ->check(
          CLI::IsMember({"dem-ccd", "operating-ccd", "force-3k", "profiles", "ccd", "factorial"}));
  plan_->add_option("--out", out_, "campaign directory to create (must not exist)")->required();
  plan_->add_option("--factor", factors_,
                    "ccd/factorial: NAME=KEY:V1,V2[,...] (repeatable), e.g. "
                    "FD=run.fill_degree_percent:2,8");
  plan_->add_option("--alpha", alpha_, "ccd: axial distance in coded units (default rotatable)");
  plan_->add_option("--centre", centres_, "ccd: number of centre points")
      ->capture_default_str()
      ->check(CLI::Range(0, 100));
  plan_->add_flag("--half", half_, "ccd: half fraction 2^(k-1) of the cube (k >= 3)");
  plan_->add_option("--ai", ais_, "dem-ccd: the inclinations it is repeated at, deg")
      ->delimiter(',')
      ->capture_default_str();
  plan_->add_option("--case", caseFile_,
                    "base case file for every run (default: the study's centre point)");
  plan_->add_option("--time", time_, "simulated spinning time of every run, s (run.time_s)");
  plan_->add_option("--window", window_, "averaging window of every run, s (run.window_s)");
  plan_->add_option("--set", sets_, "set any case key of every run: --set run.settle_max_s=0.5");
  plan_->footer("\n" + studyHelp() +
                "\nThe study's designs use its level tables (rotating-disc-study.md s. 5). Case "
                "keys: discsim run --help.\nExamples:\n  discsim doe plan --design operating-ccd "
                "--out campaigns/design-b\n  discsim doe plan --design ccd --factor "
                "FD=run.fill_degree_percent:2,8 --factor RS=run.speed_rpm:10,30 --out c1\n");

  run_ =
      doe_->add_subcommand("run", "Run a campaign's unfinished runs here, N at a time (resumable)");
  run_->add_option("campaign", campaign_, "campaign directory")->required();
  run_->add_option("-j,--jobs", jobs_, "runs at the same time")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  run_->add_option("--only", only_, "only these runs: 1-based indices or names, comma-separated")
      ->delimiter(',');
  run_->add_option("--status-interval", statusInterval_,
                   "seconds between progress summaries (0 = only on events)")
      ->capture_default_str();
  run_->footer(
      "\nEach run is a child process `discsim run CASE --out CAMPAIGN/runs/NAME` with its output "
      "in runs/NAME.log. Finished runs are skipped; a run that was killed resumes from its "
      "checkpoint (discsim run --resume). SIGINT/SIGTERM stop the runs, which resume on the next "
      "call. results.csv is written at the end.\n");

  status_ = doe_->add_subcommand("status", "Print where each run of a campaign stands");
  status_->add_option("campaign", campaign_, "campaign directory")->required();

  slurm_ = doe_->add_subcommand("slurm",
                                "Write a Slurm job array (one task per run) and a collect step");
  slurm_->add_option("campaign", campaign_, "campaign directory")->required();
  slurm_->add_option("--time-per-run", timePerRun_,
                     "time limit of each task, [D-]HH:MM:SS (default: 2 x the estimate + 10 min)");
  slurm_->add_option("--rate", rate_, "particle-steps per second assumed by the estimate")
      ->capture_default_str();
  slurm_->add_option("--cpus-per-task", cpus_, "CPUs per task")->capture_default_str();
  slurm_->add_option("--mem", mem_, "memory per task (sbatch --mem)")->capture_default_str();
  slurm_->add_option("--partition", partition_, "partition (default: the cluster's)");
  slurm_
      ->add_option("--max-parallel", maxParallel_, "at most this many tasks at once (0 = no limit)")
      ->capture_default_str();
  slurm_->add_option("--nice", nice_, "sbatch --nice value");
  slurm_->add_flag("--submit", submit_, "submit at once (bash CAMPAIGN/slurm/submit.sh)");
  slurm_->footer(
      "\nWrites CAMPAIGN/slurm/run-array.sbatch (task i runs `discsim doe run CAMPAIGN --only i`: "
      "resume-safe, requeueable), collect.sbatch (discsim doe collect, after the array) and "
      "submit.sh. Logs in CAMPAIGN/slurm/logs/.\n");

  collect_ = doe_->add_subcommand("collect", "Write results.csv: the design with every response");
  collect_->add_option("campaign", campaign_, "campaign directory")->required();

  fit_ =
      doe_->add_subcommand("fit", "Fit a response by a second-order model in the coded variables");
  fit_->add_option("campaign", campaign_, "campaign directory")->required();
  fit_->add_option("--response", response_, "a numeric field of the runs' summary.json")
      ->capture_default_str();
  fit_->add_option("--model", model_,
                   "terms before elimination: quadratic (second order), interaction (linear + "
                   "two-factor interactions) or linear")
      ->capture_default_str()
      ->check(CLI::IsMember({"quadratic", "interaction", "linear"}));
  fit_->add_flag("--cubic", cubic_, "add cubic terms x_i^2 x_j and x_i x_j x_l (3-level designs)");
  fit_->add_option("--alpha", level_, "significance level of the backward elimination")
      ->capture_default_str();
  fit_->add_flag("--no-elimination", noElimination_, "keep every term");
  fit_->add_flag("--allow-missing", allowMissing_, "fit the finished runs only");
  fit_->add_flag("--no-plots", noPlots_, "CSV plot data only, no PNG");
  fit_->footer(
      "\nLeast squares (QR) on intercept, linear, square and two-factor interaction terms; "
      "t-tests of each coefficient; the term with the largest p above --alpha is removed and the "
      "model refitted until all remaining terms are significant. Outputs in "
      "CAMPAIGN/fit/RESPONSE/ (per group for dem-ccd): fit.json, coefficients.csv, anova.csv, "
      "equation.txt, pareto.png, contour-*.png and their CSV data.\n");

  report_ = doe_->add_subcommand("report", "Write CAMPAIGN/report.html (self-contained)");
  report_->add_option("campaign", campaign_, "campaign directory")->required();
  report_->add_option("--fit", reportFits_, "fit these responses first (repeatable)");
}

bool DoeCli::parsed() const { return doe_ && doe_->parsed(); }

int DoeCli::run(std::ostream& out) const {
  if (plan_->parsed()) {
    Design d;
    if (design_ == "ccd" || design_ == "factorial") {
      if (factors_.empty())
        throw InputError("--design " + design_ + " needs --factor NAME=KEY:V1,V2[,...]");
      std::vector<Factor> fs;
      std::vector<std::vector<double>> levels;
      std::set<std::string> names, keys;
      for (const auto& spec : factors_) {
        auto [f, v] = parseFactor(spec);
        if (!names.insert(f.name).second || !keys.insert(f.key).second)
          throw InputError("--factor " + spec + ": a factor name or key given twice");
        fs.push_back(f);
        levels.push_back(v);
      }
      if (design_ == "ccd") {
        for (std::size_t i = 0; i < levels.size(); ++i)
          if (levels[i].size() != 2)
            throw InputError("--factor " + factors_[i] + ": a ccd factor takes LOW,HIGH");
        const int k = static_cast<int>(fs.size());
        if (half_ && k < 3) throw InputError("--half needs at least 3 factors");
        const auto cube = half_ ? halfFraction(k) : twoLevelFactorial(k);
        const double alpha = alpha_ ? *alpha_ : rotatableAlpha(static_cast<int>(cube.size()));
        if (!(alpha > 0)) throw InputError("--alpha must be positive");
        d = centralComposite(fs, cube, alpha, centres_);
        d.id = "ccd";
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      "central composite design, %s + %d axial (+-%.4g) + %d centre = %zu runs",
                      half_ ? ("2^(" + std::to_string(k) + "-1)").c_str()
                            : ("2^" + std::to_string(k)).c_str(),
                      2 * k, alpha, centres_, d.runs.size());
        d.description = buf;
        d.notes = half_ ? "Half fraction with generator " + fs.back().name +
                              " = product of the other factors."
                        : "";
      } else {
        d = fullFactorial(fs, levels);
        d.id = "factorial";
        d.description = "full factorial, " + std::to_string(d.runs.size()) + " runs";
        bool three = true;
        for (const auto& l : levels) three = three && l.size() >= 3;
        d.cubicTerms = three;
      }
      std::string coding;
      for (const auto& f : d.factors)
        coding += (coding.empty() ? " Coding: " : ", ") + f.name + " = (" + f.key + " - " +
                  std::to_string(f.centre) + ")/" + std::to_string(f.step);
      d.notes += coding + ".";
    } else {
      if (!factors_.empty()) throw InputError("--factor is for --design ccd or factorial");
      for (double ai : ais_)
        if (!(ai > 0 && ai <= 90))
          throw InputError("--ai " + std::to_string(ai) + ": valid (0, 90] deg");
      d = studyDesign(design_, ais_);
    }
    const CaseConfig base = baseCase(caseFile_, time_, window_, sets_);
    const Campaign c = planCampaign(out_, d, base);
    out << "planned " << d.id << ": " << d.description << "\n  " << d.runs.size()
        << " case files in " << (c.dir / "cases").string() << "/, design table "
        << (c.dir / "design.csv").string() << "\n  next: discsim doe run " << c.dir.string()
        << " -j 2   (or discsim doe slurm " << c.dir.string() << ")\n";
    return 0;
  }
  const Campaign c = loadCampaign(campaign_);
  if (run_->parsed()) {
    LocalRunOptions o;
    o.jobs = jobs_;
    o.only = only_;
    o.binary = selfBinary();
    o.statusIntervalSeconds = statusInterval_;
    return runLocal(c, o, out);
  }
  if (status_->parsed()) {
    printStatus(c, out);
    return 0;
  }
  if (collect_->parsed()) {
    const int done = collectResults(c);
    out << done << "/" << c.design.runs.size() << " runs done; wrote "
        << (c.dir / "results.csv").string() << "\n";
    printStatus(c, out);
    return done == static_cast<int>(c.design.runs.size()) ? 0 : 1;
  }
  if (slurm_->parsed()) {
    SlurmOptions o;
    o.binary = selfBinary();
    o.timePerRun = timePerRun_;
    o.particleStepsPerSecond = rate_;
    o.cpusPerTask = cpus_;
    o.memPerTask = mem_;
    o.partition = partition_;
    o.maxParallel = maxParallel_;
    o.niceness = nice_;
    const fs::path submit = writeSlurm(c, o);
    out << "wrote " << (submit.parent_path() / "run-array.sbatch").string() << " ("
        << c.design.runs.size() << " array tasks), collect.sbatch and " << submit.string() << "\n";
    if (!submit_) {
      out << "submit with: bash " << submit.string() << "\n";
      return 0;
    }
    const std::string cmd = "bash '" + submit.string() + "'";
    const int status = std::system(cmd.c_str());
    return status == 0 ? 0 : 1;
  }
  if (fit_->parsed()) {
    FitRequest r;
    r.response = response_;
    r.cubic = cubic_;
    r.model = model_;
    r.alpha = level_;
    r.eliminate = !noElimination_;
    r.allowMissing = allowMissing_;
    r.plots = !noPlots_;
    for (const auto& f : fitCampaign(c, r)) printFit(f, out);
    return 0;
  }
  if (report_->parsed()) {
    for (const auto& response : reportFits_) {
      FitRequest r;
      r.response = response;
      fitCampaign(c, r);
    }
    const fs::path p = writeReport(c);
    out << "wrote " << p.string() << "\n";
    return 0;
  }
  return 0;
}

}  // namespace discsim::doe
