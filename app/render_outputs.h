// SPDX-License-Identifier: MIT
// The images and plots of runs: scenes from a World or from a finished run's snapshots, the
// images and plots `discsim run` writes at its end, `discsim render`, `discsim plot` and
// `discsim sheet`.
//
// Times: `time` of a scene, --time of `discsim render` and the time in captions are simulated
// time since the pan started spinning (as summary.json's sim_time_s and fc_max_time_s); the
// world time (settling included) goes to the PNG's discsim.world_time_s chunk.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "case_file.h"
#include "physics/world.h"
#include "render/renderer.h"

namespace discsim {

/// A run directory's JSON file (summary.json); InputError naming the file when it is missing or
/// malformed.
nlohmann::json readJson(const std::filesystem::path& path);
/// j[key] as a number; InputError naming the file and the key otherwise.
double numberIn(const nlohmann::json& j, const char* key, const std::filesystem::path& path);
/// The resolved case of a run directory (its case.toml); InputError when there is none.
CaseConfig caseOfRun(const std::filesystem::path& run);

/// The scene of the world's state: beads not lost, the pan's pose, a caption (time, FD, AI,
/// RS) and the case as PNG text chunks (the resolved case file, FD, AI, RS).
render::Scene sceneOf(const World& world, const CaseConfig& config, double spinStart);

/// The scene of a finished run directory (summary.json, case.toml, snapshots.pvd) at the
/// snapshot nearest to `time` (since spinning started; default: the last). Throws InputError
/// naming what is missing.
render::Scene sceneOfRun(const std::filesystem::path& run, std::optional<double> time);

/// The images `discsim run` ends with: front-photo.png and front-speed.png (size x size px) in
/// `dir`. Returns the file names written.
std::vector<std::string> writeRunImages(render::Renderer& renderer, const render::Scene& scene,
                                        const std::filesystem::path& dir, int size);

/// velocity_profile.png (the window-averaged profile from summary.json, the passive/active
/// interface and the free surface marked) and timeseries.png (contacts per bead, kinetic
/// energy and bed centroid height over time, the start of spinning and of the averaging window
/// marked) from the run files in `dir`. The profile plot is left out when summary.json has no
/// profile. Returns the file names written; throws InputError for missing or bad files.
std::vector<std::string> writeRunPlots(const std::filesystem::path& dir);

/// `discsim sheet`: the runs' front views (coloring), rows by inclination and speeds side by
/// side, under each tile the speed, the departure angle (or "centrifuging"), RS and the regime
/// when summary.json has one. Throws InputError for a run that is not a finished run.
void writeSheet(const std::vector<std::filesystem::path>& runs, const std::filesystem::path& out,
                render::Coloring coloring, int tileSize);

}  // namespace discsim
