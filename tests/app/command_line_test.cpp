// SPDX-License-Identifier: MIT
// parseCommandLine: the exit codes every discsim program gives for its command line.
#include "command_line.h"

#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct Parsed {
  std::optional<int> code;
  int threads = 1;
  std::string out, err;
};

Parsed parse(std::vector<const char*> args) {
  CLI::App app{"test program"};
  Parsed r;
  app.add_option("--threads", r.threads, "thread count")->check(CLI::Range(1, 256));
  std::ostringstream out, err;
  // CLI11 prints help to std::cout and errors to std::cerr: capture both.
  std::streambuf* oldOut = std::cout.rdbuf(out.rdbuf());
  std::streambuf* oldErr = std::cerr.rdbuf(err.rdbuf());
  args.insert(args.begin(), "prog");
  r.code = discsim::parseCommandLine(app, static_cast<int>(args.size()), args.data());
  std::cout.rdbuf(oldOut);
  std::cerr.rdbuf(oldErr);
  r.out = out.str();
  r.err = err.str();
  return r;
}

TEST(CommandLine, GoodValuesGoOn) {
  const Parsed r = parse({"--threads", "2"});
  EXPECT_FALSE(r.code.has_value());
  EXPECT_EQ(r.threads, 2);
}

TEST(CommandLine, HelpExitsWithZeroAndPrintsTheOptions) {
  const Parsed r = parse({"--help"});
  ASSERT_TRUE(r.code.has_value());
  EXPECT_EQ(*r.code, 0);
  EXPECT_NE(r.out.find("--threads"), std::string::npos);
}

TEST(CommandLine, ValueOutOfRangeExitsWithTwoNamingTheOptionAndRange) {
  const Parsed r = parse({"--threads", "0"});
  ASSERT_TRUE(r.code.has_value());
  EXPECT_EQ(*r.code, 2);
  EXPECT_NE(r.err.find("--threads"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("1 to 256"), std::string::npos) << r.err;
}

TEST(CommandLine, UnknownOptionExitsWithTwo) {
  const Parsed r = parse({"--bogus"});
  ASSERT_TRUE(r.code.has_value());
  EXPECT_EQ(*r.code, 2);
  EXPECT_NE(r.err.find("--bogus"), std::string::npos) << r.err;
}

}  // namespace
