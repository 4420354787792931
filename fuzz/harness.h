// SPDX-License-Identifier: MIT
// What each fuzz target does with one input, shared by the libFuzzer targets (fuzz/fuzz_*.cpp)
// and the regression test that replays found inputs in the normal build
// (tests/app/fuzz_regression_test.cpp). Each returns whether the input was accepted or refused
// with the reader's documented exception; any other exception propagates and a crash is a crash.
#pragma once

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "case_file.h"
#include "case_options.h"
#include "physics/disc_setup.h"
#include "render/png_io.h"

namespace discsim::fuzz {

enum class Outcome { Accepted, Refused };

/// TOML case text -> CaseConfig -> validate() -> toDiscCase() -> toToml(); refusal: InputError.
inline Outcome caseFile(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  CaseConfig config;
  try {
    config.loadText(text, "fuzz.toml");
    config.validate();
    (void)config.toDiscCase();
  } catch (const InputError&) {
    return Outcome::Refused;
  }
  // The resolved case as written back (a run's case.toml, which --resume reads) must read back
  // as the same, valid case.
  CaseConfig again;
  try {
    again.loadText(config.toToml(), "resolved.toml");
    again.validate();
  } catch (const InputError& e) {
    throw std::logic_error(std::string("the resolved case does not read back: ") + e.what());
  }
  if (!(again == config)) throw std::logic_error("the resolved case reads back as another case");
  return Outcome::Accepted;
}

/// The command line's values. The first byte picks the mode:
///   even  CaseConfig::setFromText(key, rest) with key = caseKeys()[byte / 2] (one past the last:
///         the text itself as an unknown key), then validate() and toDiscCase();
///   odd   the case options of `discsim run` (CaseOptions, as main registers them): the rest split
///         at '\n' into argv, parsed by CLI11, resolved and turned into a DiscCase.
/// Refusal: CLI::ParseError (CLI11) or InputError.
inline Outcome cliValues(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return Outcome::Refused;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    if (data[0] % 2 == 0) {
      const auto& keys = caseKeys();
      const std::size_t k = (data[0] / 2) % (keys.size() + 1);
      CaseConfig config;
      config.setFromText(k < keys.size() ? keys[k].name : text, text);
      config.validate();
      (void)config.toDiscCase();
      return Outcome::Accepted;
    }
    std::vector<std::string> args = {"discsim", "run"};
    for (std::size_t start = 0; start <= text.size() && args.size() < 64;) {
      const std::size_t end = std::min(text.find('\n', start), text.size());
      args.push_back(text.substr(start, end - start));
      start = end + 1;
    }
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    CLI::App app{"discsim"};
    CaseOptions options;
    options.add(app.add_subcommand("run", ""), true);
    app.parse(static_cast<int>(argv.size()), argv.data());
    options.file.clear();  // no file system access from fuzzed input
    (void)options.resolve().toDiscCase();
    return Outcome::Accepted;
  } catch (const CLI::ParseError&) {
    return Outcome::Refused;
  } catch (const InputError&) {
    return Outcome::Refused;
  }
}

/// PNG bytes -> render::readPngBytes with its text chunks; refusal: std::runtime_error. An
/// accepted image's pixel buffer must match its size.
inline Outcome png(const std::uint8_t* data, std::size_t size) {
  std::vector<render::TextChunk> text;
  try {
    const render::Image image = render::readPngBytes(data, size, &text);
    if (image.width <= 0 || image.height <= 0 ||
        image.rgba.size() != static_cast<std::size_t>(image.width) * image.height * 4)
      throw std::logic_error("readPngBytes returned an image of the wrong size");
    return Outcome::Accepted;
  } catch (const std::runtime_error&) {
    return Outcome::Refused;
  }
}

/// World::loadState on a fresh world of the default disc case (its materials, settings and pan,
/// as makeDiscWorld builds it but without filling it: the state replaces the beads), the bulk of
/// a `discsim run` checkpoint; refusal: std::runtime_error. A state that is accepted must take a
/// few steps without a memory error or UB.
inline Outcome checkpoint(const std::uint8_t* data, std::size_t size) {
  const DiscCase c;
  World world(c.materials, c.world);
  DiscSpec spec = c.disc;
  spec.angularSpeed = 0.0;
  world.setDisc(spec);
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    world.loadState(in);
  } catch (const std::runtime_error&) {
    return Outcome::Refused;
  }
  for (int s = 0; s < 3; ++s) world.step();
  (void)world.contactCounts();
  return Outcome::Accepted;
}

}  // namespace discsim::fuzz
