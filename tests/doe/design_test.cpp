// The planned designs against the study's level tables (rotating-disc-study.md s. 5): run counts,
// coded levels, natural values; the half fraction's generator and resolution; the presets in
// assets/cases/ (written by scripts/make_presets.py) agree with the C++ planner; a planned
// campaign's case files hold the design's values.
#include "doe/design.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "../app/app_test_util.h"
#include "case_file.h"
#include "doe/campaign.h"

namespace {

using namespace discsim::doe;
namespace fs = std::filesystem;

std::map<std::string, int> kindCounts(const Design& d, const std::string& group = "*") {
  std::map<std::string, int> counts;
  for (const auto& r : d.runs)
    if (group == "*" || r.group == group) ++counts[r.kind];
  return counts;
}

/// Natural value at each coded level of factor i, checking that each level has one value.
std::map<double, double> levelTable(const Design& d, std::size_t i) {
  std::map<double, double> table;
  for (const auto& r : d.runs) {
    const auto [it, fresh] = table.emplace(r.coded[i], r.natural[i]);
    EXPECT_TRUE(fresh || it->second == r.natural[i]) << d.factors[i].name << " " << r.coded[i];
  }
  return table;
}

TEST(StudyDesigns, DesignBIsTheStudysFifteenRunCcdWithItsLevelTable) {
  const Design d = studyDesign("operating-ccd");
  ASSERT_EQ(d.runs.size(), 15u);
  EXPECT_EQ(kindCounts(d),
            (std::map<std::string, int>{{"factorial", 8}, {"axial", 6}, {"centre", 1}}));
  ASSERT_EQ(d.factors.size(), 3u);
  EXPECT_EQ(d.factors[0].key, "run.fill_degree_percent");
  EXPECT_EQ(d.factors[1].key, "run.inclination_deg");
  EXPECT_EQ(d.factors[2].key, "run.speed_rpm");
  // The study's table: coded -1.47 / -1 / 0 / +1 / +1.47.
  const std::map<double, double> fd = {{-1.47, 0.59}, {-1, 2}, {0, 5}, {1, 8}, {1.47, 9.41}};
  const std::map<double, double> ai = {{-1.47, 35.29}, {-1, 40}, {0, 50}, {1, 60}, {1.47, 64.71}};
  const std::map<double, double> rs = {{-1.47, 5.29}, {-1, 10}, {0, 20}, {1, 30}, {1.47, 34.71}};
  EXPECT_EQ(levelTable(d, 0), fd);
  EXPECT_EQ(levelTable(d, 1), ai);
  EXPECT_EQ(levelTable(d, 2), rs);
  // Cube: all 8 sign combinations once; axial: one factor at +-1.47, the others 0.
  std::set<std::vector<double>> cube;
  for (const auto& r : d.runs) {
    int nonzero = 0;
    for (double c : r.coded) nonzero += c != 0.0;
    if (r.kind == "factorial") {
      cube.insert(r.coded);
      for (double c : r.coded) EXPECT_EQ(std::fabs(c), 1.0);
    } else if (r.kind == "axial") {
      EXPECT_EQ(nonzero, 1);
    } else {
      EXPECT_EQ(nonzero, 0);
    }
  }
  EXPECT_EQ(cube.size(), 8u);
}

TEST(StudyDesigns, DesignCIsTheFullThreeCubedFactorialWithTheStudysCoding) {
  const Design d = studyDesign("force-3k");
  ASSERT_EQ(d.runs.size(), 27u);
  EXPECT_TRUE(d.cubicTerms);
  EXPECT_EQ(levelTable(d, 0), (std::map<double, double>{{-1, 2}, {0, 5}, {1, 8}}));
  EXPECT_EQ(levelTable(d, 1), (std::map<double, double>{{-1, 40}, {0, 50}, {1, 60}}));
  EXPECT_EQ(levelTable(d, 2), (std::map<double, double>{{-1, 10}, {0, 30}, {1, 50}}));
  std::set<std::vector<double>> points;
  for (const auto& r : d.runs) {
    points.insert(r.coded);
    // x = (FD - 5)/3, (AI - 50)/10, (RS - 30)/20
    EXPECT_DOUBLE_EQ(r.coded[0], (r.natural[0] - 5) / 3);
    EXPECT_DOUBLE_EQ(r.coded[1], (r.natural[1] - 50) / 10);
    EXPECT_DOUBLE_EQ(r.coded[2], (r.natural[2] - 30) / 20);
  }
  EXPECT_EQ(points.size(), 27u);
  EXPECT_EQ(kindCounts(d)["centre"], 1);
}

TEST(StudyDesigns, DesignAIsTheHalfFractionCcdAtThreeInclinations) {
  const Design d = studyDesign("dem-ccd");
  ASSERT_EQ(d.runs.size(), 135u);
  ASSERT_EQ(d.factors.size(), 6u);
  const std::vector<std::string> keys = {"pp.restitution",      "pw.restitution",
                                         "pp.static_friction",  "pw.static_friction",
                                         "pp.rolling_friction", "pw.rolling_friction"};
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(d.factors[i].key, keys[i]);
  for (const char* g : {"AI40", "AI50", "AI60"})
    EXPECT_EQ(kindCounts(d, g),
              (std::map<std::string, int>{{"factorial", 32}, {"axial", 12}, {"centre", 1}}))
        << g;
  // Level tables: e and mu_s 0.054 / 0.25 / 0.5 / 0.75 / 0.946; mu_R 0.005 / ... / 0.095.
  const std::map<double, double> em = {
      {-1.78, 0.054}, {-1, 0.25}, {0, 0.5}, {1, 0.75}, {1.78, 0.946}};
  const std::map<double, double> mr = {
      {-1.78, 0.005}, {-1, 0.025}, {0, 0.05}, {1, 0.075}, {1.78, 0.095}};
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(levelTable(d, i), i < 4 ? em : mr) << i;
  // Fixed settings of each group: AI of the group, FD 2 %, RS 10 rpm.
  for (const auto& r : d.runs) {
    std::map<std::string, double> fixed(r.fixed.begin(), r.fixed.end());
    EXPECT_EQ(fixed.at("run.inclination_deg"), std::stod(r.group.substr(2)));
    EXPECT_EQ(fixed.at("run.fill_degree_percent"), 2.0);
    EXPECT_EQ(fixed.at("run.speed_rpm"), 10.0);
  }
  // The half fraction: generator F = ABCDE on every cube point, 32 distinct points, and
  // resolution VI: every main-effect and two-factor-interaction column orthogonal to every other.
  std::vector<std::vector<double>> cube;
  for (const auto& r : d.runs)
    if (r.group == "AI50" && r.kind == "factorial") cube.push_back(r.coded);
  ASSERT_EQ(cube.size(), 32u);
  EXPECT_EQ(std::set<std::vector<double>>(cube.begin(), cube.end()).size(), 32u);
  for (const auto& p : cube) EXPECT_EQ(p[5], p[0] * p[1] * p[2] * p[3] * p[4]);
  std::vector<std::vector<double>> columns;
  for (int i = 0; i < 6; ++i) {
    std::vector<double> c;
    for (const auto& p : cube) c.push_back(p[i]);
    columns.push_back(c);
  }
  for (int i = 0; i < 6; ++i)
    for (int j = i + 1; j < 6; ++j) {
      std::vector<double> c;
      for (const auto& p : cube) c.push_back(p[i] * p[j]);
      columns.push_back(c);
    }
  ASSERT_EQ(columns.size(), 21u);
  for (std::size_t a = 0; a < columns.size(); ++a)
    for (std::size_t b = a + 1; b < columns.size(); ++b) {
      double dot = 0;
      for (std::size_t r = 0; r < 32; ++r) dot += columns[a][r] * columns[b][r];
      EXPECT_EQ(dot, 0.0) << a << " " << b;
    }
  // A single inclination gives the 45 runs.
  EXPECT_EQ(studyDesign("dem-ccd", {50.0}).runs.size(), 45u);
}

TEST(StudyDesigns, ProfilesAreTheTwelveRollingRegimeConditions) {
  const Design d = studyDesign("profiles");
  ASSERT_EQ(d.runs.size(), 12u);
  std::set<std::vector<double>> points;
  for (const auto& r : d.runs) points.insert(r.natural);
  std::set<std::vector<double>> expected;
  for (double ai : {50.0, 60.0})
    for (double fd : {2.0, 5.0})
      for (double rs : {10.0, 15.0, 20.0}) expected.insert({ai, fd, rs});
  EXPECT_EQ(points, expected);
}

// The presets in assets/cases/ were written by scripts/make_presets.py: the planner must give the
// same runs, in the same order for the numbered designs.
TEST(StudyDesigns, PlannerAgreesWithThePresetFiles) {
  const fs::path cases = fs::path(DISCSIM_SOURCE_DIR) / "assets" / "cases";
  const std::vector<std::string> keys = {"run.fill_degree_percent", "run.inclination_deg",
                                         "run.speed_rpm"};
  for (const char* id : {"operating-ccd", "force-3k"}) {
    const Design d = studyDesign(id);
    const fs::path dir = cases / (std::string(id) == "operating-ccd" ? "design-b" : "design-c");
    for (const auto& r : d.runs) {
      discsim::CaseConfig preset;
      preset.loadFile(dir / (r.name + ".toml"));
      for (std::size_t i = 0; i < 3; ++i) {
        const auto k = static_cast<std::size_t>(
            std::find(keys.begin(), keys.end(), d.factors[i].key) - keys.begin());
        ASSERT_LT(k, keys.size());
        EXPECT_DOUBLE_EQ(preset.number(keys[k]), r.natural[i]) << id << " " << r.name;
      }
    }
  }
  const Design p = studyDesign("profiles");
  for (const auto& r : p.runs) {
    char name[64];
    std::snprintf(name, sizeof name, "ai%g-fd%g-rs%g.toml", r.natural[0], r.natural[1],
                  r.natural[2]);
    EXPECT_TRUE(fs::exists(cases / "velocity-profile" / name)) << name;
  }
}

TEST(GenericDesigns, CentralCompositeAndFactorialCounts) {
  std::vector<Factor> f = {{"A", "run.speed_rpm", "rpm", 20, 10, {}},
                           {"B", "run.inclination_deg", "deg", 50, 10, {}}};
  const Design ccd = centralComposite(f, twoLevelFactorial(2), rotatableAlpha(4), 3);
  ASSERT_EQ(ccd.runs.size(), 4u + 4u + 3u);
  EXPECT_NEAR(rotatableAlpha(4), std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(ccd.runs[4].natural[0], 20 - 10 * std::sqrt(2.0), 1e-12);
  EXPECT_EQ(halfFraction(5).size(), 16u);
  const Design full = fullFactorial(f, {{10, 20, 30}, {40, 60}});
  ASSERT_EQ(full.runs.size(), 6u);
  EXPECT_EQ(full.runs[1].natural, (std::vector<double>{10, 60}));  // the last factor fastest
  EXPECT_EQ(full.runs[2].coded, (std::vector<double>{0, -1}));
}

TEST(Campaign, PlannedCaseFilesHoldTheDesignValuesAndBaseSettings) {
  discsim::testutil::TempDir tmp("doe-plan");
  discsim::CaseConfig base;
  base.set("run.time_s", discsim::CaseValue(3.0));
  base.set("run.window_s", discsim::CaseValue(1.0));
  const Campaign c = planCampaign(tmp.path() / "b", studyDesign("operating-ccd"), base);
  const Campaign loaded = loadCampaign(tmp.path() / "b");
  ASSERT_EQ(loaded.design.runs.size(), 15u);
  for (std::size_t i = 0; i < 15; ++i) {
    const discsim::doe::Run& r = loaded.design.runs[i];
    EXPECT_EQ(r.coded, c.design.runs[i].coded);
    discsim::CaseConfig k;
    k.loadFile(loaded.caseFile(r));
    for (std::size_t f = 0; f < 3; ++f)
      EXPECT_DOUBLE_EQ(k.number(loaded.design.factors[f].key), r.natural[f]);
    EXPECT_EQ(k.number("run.time_s"), 3.0);
    EXPECT_EQ(k.number("run.window_s"), 1.0);
    EXPECT_EQ(runStatus(loaded, r), RunStatus::Pending);
  }
  const std::string csv = discsim::testutil::slurp(tmp.path() / "b" / "design.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "run,group,kind,FD_coded,AI_coded,RS_coded,FD_%,AI_deg,RS_rpm");
  EXPECT_NE(csv.find("run-09,,axial,-1.47,0,0,0.59,50,20\n"), std::string::npos) << csv;
  // An existing directory is refused; so is a design with an out-of-range run, naming it.
  EXPECT_THROW(planCampaign(tmp.path() / "b", studyDesign("operating-ccd"), base),
               discsim::InputError);
  std::vector<Factor> bad = {{"e", "pp.restitution", "", 0.9, 0.1, {}}};
  try {
    planCampaign(tmp.path() / "bad", centralComposite(bad, twoLevelFactorial(1), 1.5, 0), base);
    FAIL() << "restitution 1.05 accepted";
  } catch (const discsim::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pp.restitution"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("run-"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(tmp.path() / "bad"));
  // Design A's runs carry their group's fixed keys through campaign.json and into the cases.
  const Campaign a = planCampaign(tmp.path() / "a", studyDesign("dem-ccd", {60.0}), base);
  const Campaign aLoaded = loadCampaign(tmp.path() / "a");
  ASSERT_EQ(aLoaded.design.runs.size(), 45u);
  for (std::size_t i = 0; i < 45; ++i) {
    using Fixed = std::map<std::string, double>;  // campaign.json keeps keys sorted
    EXPECT_EQ(Fixed(aLoaded.design.runs[i].fixed.begin(), aLoaded.design.runs[i].fixed.end()),
              Fixed(a.design.runs[i].fixed.begin(), a.design.runs[i].fixed.end()));
    EXPECT_EQ(aLoaded.design.runs[i].group, "AI60");
  }
  discsim::CaseConfig axial;
  axial.loadFile(aLoaded.caseFile(aLoaded.design.runs[32]));  // e_pp at -1.78
  EXPECT_EQ(axial.number("pp.restitution"), 0.054);
  EXPECT_EQ(axial.number("pw.rolling_friction"), 0.05);
  EXPECT_EQ(axial.number("run.inclination_deg"), 60.0);
  EXPECT_EQ(axial.number("run.fill_degree_percent"), 2.0);
  EXPECT_EQ(axial.number("run.speed_rpm"), 10.0);
}

}  // namespace
