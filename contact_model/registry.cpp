// SPDX-License-Identifier: MIT
#include "contact_model/registry.h"

#include <stdexcept>

namespace discsim {

const std::vector<RollingModelEntry>& rollingModels() {
  static const std::vector<RollingModelEntry> kRollingModels = {
      {"edem", rolling::Model::Edem,
       "directional constant torque -mu_R F_n R_i w_i/|w_i| per particle (EDEM standard)"},
      {"cdt", rolling::Model::Cdt,
       "constant directional torque on the relative rolling velocity (LIGGGHTS cdt)"},
      {"epsd2", rolling::Model::Epsd2,
       "elastic-plastic spring, k_r = k_t R*^2, capped at mu_R F_n R* (LIGGGHTS epsd2)"},
  };
  return kRollingModels;
}

rolling::Model parseRollingModel(const std::string& keyword) {
  std::string valid;
  for (const auto& e : rollingModels()) {
    if (keyword == e.keyword) return e.model;
    valid += valid.empty() ? e.keyword : std::string(", ") + e.keyword;
  }
  throw std::invalid_argument("rolling model '" + keyword + "' unknown; valid: " + valid);
}

const char* rollingModelKeyword(rolling::Model model) {
  for (const auto& e : rollingModels())
    if (e.model == model) return e.keyword;
  return "?";
}

}  // namespace discsim
