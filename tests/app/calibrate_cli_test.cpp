// `discsim calibrate`: each virtual experiment prints the recovered parameter beside its input.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>

namespace {

std::string capture(const std::string& args, int& code) {
  const std::string cmd = std::string(DISCSIM_BINARY) + " " + args + " 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  std::string out;
  char buf[512];
  while (fgets(buf, sizeof buf, pipe.get())) out += buf;
  const int status = pclose(pipe.release());
  code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

TEST(CalibrateCli, EachExperimentRecoversItsInput) {
  for (const char* args :
       {"drop --pair pw", "drop --pair pp", "incline --pair pw", "incline --pair pp",
        "roll --pair pw", "roll --pair pp", "incline --pair pw --set pw.static_friction=0.5"}) {
    int code = -1;
    const std::string out = capture(std::string("calibrate ") + args, code);
    ASSERT_EQ(code, 0) << out;
    // "  recovered e = V1/V0 = 0.6880   input e_pw = 0.6900   (...)"
    const auto at = out.find("recovered ");
    ASSERT_NE(at, std::string::npos) << out;
    const std::string rest = out.substr(at);
    const auto firstEq = rest.find(" = ", rest.find(" = ") + 3);
    const auto input = rest.find("input ");
    ASSERT_NE(firstEq, std::string::npos) << out;
    ASSERT_NE(input, std::string::npos) << out;
    const double recovered = std::stod(rest.substr(firstEq + 3));
    const double given = std::stod(rest.substr(rest.find(" = ", input) + 3));
    EXPECT_NEAR(recovered / given, 1.0, 0.02) << args << "\n" << out;
  }
  int code = -1;
  capture("calibrate bounce", code);
  EXPECT_EQ(code, 2);
  capture("calibrate drop --set pw.restitution=2", code);
  EXPECT_EQ(code, 2);
}

}  // namespace

namespace {

TEST(ExportCli, LiggghtsDeckAndPanAreWrittenForACaseFile) {
  const std::filesystem::path out =
      std::filesystem::temp_directory_path() / ("discsim-export-cli-" + std::to_string(getpid()));
  std::filesystem::remove_all(out);
  int code = -1;
  const std::string text = capture("export liggghts " + std::string(DISCSIM_SOURCE_DIR) +
                                       "/assets/cases/design-b/run-01.toml --out " + out.string(),
                                   code);
  EXPECT_EQ(code, 0) << text;
  EXPECT_TRUE(std::filesystem::exists(out / "in.discsim"));
  EXPECT_TRUE(std::filesystem::exists(out / "pan.stl"));
  std::ifstream deck(out / "in.discsim");
  const std::string content((std::istreambuf_iterator<char>(deck)), {});
  EXPECT_NE(content.find("rolling_friction cdt"), std::string::npos);
  std::filesystem::remove_all(out);
  capture("export liggghts --fd 70 --out " + out.string(), code);
  EXPECT_EQ(code, 2);
  EXPECT_FALSE(std::filesystem::exists(out / "in.discsim"));
}

}  // namespace
