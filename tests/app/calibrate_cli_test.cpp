// `discsim calibrate`: each virtual experiment prints the recovered parameter beside its input.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <memory>
#include <regex>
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
  const std::regex line(R"(recovered (\S+) = \S+ = ([0-9.]+)\s+input \S+ = ([0-9.]+))");
  for (const char* args :
       {"drop --pair pw", "drop --pair pp", "incline --pair pw", "incline --pair pp",
        "roll --pair pw", "roll --pair pp", "incline --pair pw --set pw.static_friction=0.5"}) {
    int code = -1;
    const std::string out = capture(std::string("calibrate ") + args, code);
    ASSERT_EQ(code, 0) << out;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(out, m, line)) << out;
    const double recovered = std::stod(m[2]), input = std::stod(m[3]);
    EXPECT_NEAR(recovered / input, 1.0, 0.02) << args << "\n" << out;
  }
  int code = -1;
  capture("calibrate bounce", code);
  EXPECT_EQ(code, 2);
  capture("calibrate drop --set pw.restitution=2", code);
  EXPECT_EQ(code, 2);
}

}  // namespace
