// SPDX-License-Identifier: MIT
// Keyword <-> sub-model table. To add a rolling model: add it to rolling::Model, give it a row in
// kRollingModels (registry.cpp) and a branch in evaluateContact (contact_law.h); the pair loop is
// instantiated for every row by World.
#pragma once

#include <string>
#include <vector>

#include "contact_model/rolling_friction.h"

namespace discsim {

struct RollingModelEntry {
  const char* keyword;
  rolling::Model model;
  const char* description;
};

const std::vector<RollingModelEntry>& rollingModels();

/// Parses a keyword ("edem", "cdt", "epsd2"); throws std::invalid_argument listing valid ones.
rolling::Model parseRollingModel(const std::string& keyword);
const char* rollingModelKeyword(rolling::Model model);

}  // namespace discsim
