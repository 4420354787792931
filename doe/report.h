// SPDX-License-Identifier: MIT
// `discsim doe report`: one self-contained HTML page per campaign (CAMPAIGN/report.html): the
// design and its notes, the design table with each run's status and main responses, and every fit
// found under CAMPAIGN/fit/ (equation in coded form, R^2, coefficients, eliminated terms, ANOVA,
// observed against fitted, the plots embedded as base64 PNG). No network resources.
#pragma once

#include <filesystem>
#include <string>

#include "campaign.h"

namespace discsim::doe {

/// Writes the report; returns its path.
std::filesystem::path writeReport(const Campaign& c);

/// Standard base64 (RFC 4648) of `bytes`.
std::string base64(const std::string& bytes);
/// Text with &, <, >, " escaped for HTML.
std::string htmlEscape(const std::string& text);

}  // namespace discsim::doe
