// Case files: defaults, every bad-input class with its message, and the resolved round trip.
#include "case_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace discsim {
namespace {

namespace fs = std::filesystem;

fs::path writeTemp(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("discsim-case-test-" + name);
  std::ofstream(p) << text;
  return p;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CaseFile, DefaultsAreTheStudyCentrePointWithMeasuredParameters) {
  const DiscCase c = CaseConfig().toDiscCase();
  EXPECT_DOUBLE_EQ(c.fillFraction, 0.05);
  EXPECT_NEAR(c.disc.inclination, 50.0 * M_PI / 180.0, 1e-15);
  EXPECT_NEAR(c.spinSpeed, 20.0 * 2.0 * M_PI / 60.0, 1e-15);
  EXPECT_DOUBLE_EQ(c.disc.radius, 0.175);
  EXPECT_DOUBLE_EQ(c.materials.particleParticle.restitution, 0.9);
  EXPECT_DOUBLE_EQ(c.materials.particleWall.staticFriction, 0.33);
  EXPECT_DOUBLE_EQ(c.materials.particleWall.rollingFriction, 0.013);
  EXPECT_DOUBLE_EQ(c.materials.particle.shearModulus, 1.0e6);
  EXPECT_DOUBLE_EQ(c.world.timeStep, 4.0e-5);
}

TEST(CaseFile, UnknownKeySuggestsTheNearestOne) {
  const auto p = writeTemp("unknown.toml", "[run]\nsped_rpm = 30\n");
  const std::string msg = errorOf([&] { CaseConfig().loadFile(p); });
  EXPECT_NE(msg.find("unknown key 'run.sped_rpm'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'run.speed_rpm'"), std::string::npos) << msg;
  EXPECT_NE(msg.find(p.string()), std::string::npos) << msg;
  const std::string flagMsg = errorOf([] { CaseConfig().setFromText("pp.restitutoin", "0.5"); });
  EXPECT_NE(flagMsg.find("did you mean 'pp.restitution'"), std::string::npos) << flagMsg;
}

TEST(CaseFile, OutOfRangeValuesNameTheKeyAndTheRange) {
  struct Bad {
    const char* key;
    const char* value;
    const char* range;
  };
  for (const Bad& b :
       {Bad{"run.fill_degree_percent", "0", "(0, 50]"},
        Bad{"run.fill_degree_percent", "50.5", "(0, 50]"},
        Bad{"run.inclination_deg", "0", "(0, 90]"}, Bad{"run.inclination_deg", "91", "(0, 90]"},
        Bad{"pp.restitution", "0", "(0, 1]"}, Bad{"pw.restitution", "1.2", "(0, 1]"},
        Bad{"pp.static_friction", "-0.1", "[0, inf)"},
        Bad{"pw.rolling_friction", "-1e-3", "[0, inf)"}}) {
    const std::string msg = errorOf([&] { CaseConfig().setFromText(b.key, b.value); });
    EXPECT_NE(msg.find(b.key), std::string::npos) << msg;
    EXPECT_NE(msg.find(b.range), std::string::npos) << msg;
  }
  EXPECT_NE(
      errorOf([] { CaseConfig().setFromText("run.speed_rpm", "fast"); }).find("is not a number"),
      std::string::npos);
}

TEST(CaseFile, TimeStepAboveTheStabilityLimitNeedsForce) {
  CaseConfig config;
  config.setFromText("run.time_step_s", "2e-4");
  const std::string msg = errorOf([&] { config.validate(); });
  EXPECT_NE(msg.find("run.time_step_s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("stability limit"), std::string::npos) << msg;
  config.setFromText("run.force_time_step", "true");
  EXPECT_NO_THROW(config.validate());
}

TEST(CaseFile, MalformedOrMissingFilesAreNamed) {
  const auto p = writeTemp("broken.toml", "[run]\nspeed_rpm = = 3\n");
  const std::string msg = errorOf([&] { CaseConfig().loadFile(p); });
  EXPECT_NE(msg.find(p.string() + ":2"), std::string::npos) << msg;
  const std::string missing = errorOf([] { CaseConfig().loadFile("/nonexistent/case.toml"); });
  EXPECT_NE(missing.find("/nonexistent/case.toml"), std::string::npos) << missing;
  const auto wrongType = writeTemp("type.toml", "[run]\nspeed_rpm = \"fast\"\n");
  EXPECT_NE(
      errorOf([&] { CaseConfig().loadFile(wrongType); }).find("run.speed_rpm must be a number"),
      std::string::npos);
}

TEST(CaseFile, ResolvedTomlReadsBackToTheSameCase) {
  CaseConfig a;
  a.setFromText("run.speed_rpm", "33.5");
  a.setFromText("pp.restitution", "0.25");
  a.setFromText("run.rolling_model", "cdt");
  a.setFromText("run.seed", "7");
  const auto p = writeTemp("resolved.toml", a.toToml());
  CaseConfig b;
  b.loadFile(p);
  EXPECT_EQ(a.toToml(), b.toToml());
  EXPECT_DOUBLE_EQ(b.number("run.speed_rpm"), 33.5);
  EXPECT_EQ(b.text("run.rolling_model"), "cdt");
  EXPECT_EQ(b.integer("run.seed"), 7);
  // Every preset shipped in assets/cases reads without error.
  int presets = 0;
  for (const auto& e :
       fs::recursive_directory_iterator(fs::path(DISCSIM_SOURCE_DIR) / "assets/cases"))
    if (e.path().extension() == ".toml") {
      CaseConfig c;
      EXPECT_NO_THROW(c.loadFile(e.path())) << e.path();
      ++presets;
    }
  EXPECT_GE(presets, 1 + 15 + 27 + 12);
}

}  // namespace
}  // namespace discsim
