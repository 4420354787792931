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
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "case_file.h"
#include "case_options.h"
#include "checkpoint.h"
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

/// A fresh world of the default disc case (its materials, settings and pan, as makeDiscWorld
/// builds it but without filling it: a loaded state replaces the beads).
inline std::unique_ptr<World> unfilledDiscWorld() {
  const DiscCase c;
  auto world = std::make_unique<World>(c.materials, c.world);
  DiscSpec spec = c.disc;
  spec.angularSpeed = 0.0;
  world->setDisc(spec);
  return world;
}

/// World::loadState on unfilledDiscWorld(), the bulk of a `discsim run` checkpoint; refusal:
/// std::runtime_error. A state that is accepted must take a few steps without a memory error or
/// UB.
inline Outcome checkpoint(const std::uint8_t* data, std::size_t size) {
  const std::unique_ptr<World> world = unfilledDiscWorld();
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    world->loadState(in);
  } catch (const std::runtime_error&) {
    return Outcome::Refused;
  }
  for (int s = 0; s < 3; ++s) world->step();
  (void)world->contactCounts();
  return Outcome::Accepted;
}

/// One whole checkpoint through readCheckpoint into an unfilled world (as checkpoint() builds
/// it); refusal: CheckpointError, the only exception readCheckpoint documents (it rethrows the
/// World's errors as one). An accepted checkpoint, written again by writeCheckpoint, must read
/// back and then write the very same bytes. A container that readCheckpointPayload (the first
/// thing readCheckpoint does, before it touches the world) refuses is refused without building a
/// world, the slow part under the sanitizers (this raised the rate from 15 to 25 inputs/s).
inline Outcome readWholeCheckpoint(const std::string& bytes) {
  try {
    std::istringstream container(bytes, std::ios::binary);
    (void)readCheckpointPayload(container);
  } catch (const CheckpointError&) {
    return Outcome::Refused;
  }
  RunState state;
  const std::unique_ptr<World> world = unfilledDiscWorld();
  std::istringstream in(bytes, std::ios::binary);
  try {
    readCheckpoint(in, state, *world);
  } catch (const CheckpointError&) {
    return Outcome::Refused;
  }
  std::ostringstream out(std::ios::binary);
  writeCheckpoint(out, state, *world);
  const std::string written = std::move(out).str();
  RunState again;
  const std::unique_ptr<World> other = unfilledDiscWorld();
  std::istringstream back(written, std::ios::binary);
  try {
    readCheckpoint(back, again, *other);
  } catch (const CheckpointError& e) {
    throw std::logic_error(std::string("a written checkpoint does not read back: ") + e.what());
  }
  std::ostringstream rewritten(std::ios::binary);
  writeCheckpoint(rewritten, again, *other);
  if (std::move(rewritten).str() != written)
    throw std::logic_error("a written checkpoint reads back as another checkpoint");
  return Outcome::Accepted;
}

/// The whole checkpoint reader of `discsim run --resume`, readCheckpoint (container header and
/// CRC-32s, RunState, World::loadState), on the bytes twice: as they are, and re-sealed - the
/// bytes after the 32-byte header taken as the payload and given a correct header by the
/// writer's own writeCheckpointPayload - so that mutated payloads get past the checksums to
/// loadRunState and World::loadState. Each must be accepted or refused as readWholeCheckpoint
/// says; the outcome returned is that of the bytes as they are.
inline Outcome runCheckpoint(const std::uint8_t* data, std::size_t size) {
  const std::string raw(reinterpret_cast<const char*>(data), size);
  const Outcome outcome = readWholeCheckpoint(raw);
  const std::size_t header = std::min(size, kCheckpointHeaderSize);
  std::ostringstream sealed(std::ios::binary);
  writeCheckpointPayload(sealed, std::string_view(raw).substr(header));
  const std::string resealed = std::move(sealed).str();
  if (resealed != raw) (void)readWholeCheckpoint(resealed);
  return outcome;
}

}  // namespace discsim::fuzz
