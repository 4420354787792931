// SPDX-License-Identifier: MIT
#include "case_options.h"

namespace discsim {

void CaseOptions::add(CLI::App* app, bool withFile) {
  if (withFile)
    app->add_option("case", file,
                    "case file (TOML); without one the study's centre point "
                    "(FD 5 %, AI 50 deg, RS 20 rpm, measured parameters)");
  app->add_option("--fd", fd, "filling degree, % of the pan volume (run.fill_degree_percent)");
  app->add_option("--ai", ai, "inclination of the base, degrees (run.inclination_deg)");
  app->add_option("--rs", rs, "rotational speed, rpm (run.speed_rpm)");
  app->add_option("--time", time, "simulated time with the pan spinning, s (run.time_s)");
  app->add_option("--window", window, "averaging window at the end of the run, s (run.window_s)");
  app->add_option("--dt", dt, "time step, s (run.time_step_s)");
  app->add_option("--seed", seed, "insertion seed (run.seed)");
  app->add_option("--rolling", rolling,
                  "rolling friction model: edem, cdt or epsd2 (run.rolling_model)");
  app->add_flag("--force", force, "run even if the time step fails the stability check");
  app->add_option("--set", sets, "set any case key: --set pp.restitution=0.5 (repeatable)");
}

CaseConfig CaseOptions::resolve() const {
  CaseConfig config;
  if (!file.empty()) config.loadFile(file);
  auto setNumber = [&](const char* key, const std::optional<double>& v) {
    if (v) config.set(key, CaseValue(*v));
  };
  setNumber("run.fill_degree_percent", fd);
  setNumber("run.inclination_deg", ai);
  setNumber("run.speed_rpm", rs);
  setNumber("run.time_s", time);
  setNumber("run.time_step_s", dt);
  if (window)
    config.set("run.window_s", CaseValue(*window));
  else if (time && config.number("run.window_s") > *time)  // a short run averages its last third
    config.set("run.window_s", CaseValue(*time / 3.0));
  if (seed) config.set("run.seed", CaseValue(*seed));
  if (rolling) config.set("run.rolling_model", CaseValue(*rolling));
  if (force) config.set("run.force_time_step", CaseValue(true));
  for (const std::string& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos) throw InputError("--set " + s + ": expected section.key=value");
    config.setFromText(s.substr(0, eq), s.substr(eq + 1));
  }
  config.validate();
  return config;
}

}  // namespace discsim
