// SPDX-License-Identifier: MIT
// `discsim doe fit`: a response of a campaign's finished runs fitted by a second-order model in
// the coded variables (optionally with cubic terms), reduced by backward elimination, written to
// CAMPAIGN/fit/RESPONSE/ (one sub-directory per group when the design has groups):
//   fit.json          everything below, machine-readable
//   coefficients.csv  term, estimate, standard error, t, p of the reduced model
//   anova.csv         the reduced model's ANOVA
//   equation.txt      the fitted equation in coded form, R^2 and adjusted R^2
//   pareto.csv/.png   standardised effects |t| of the full model's terms, with the critical t
//   contour-A-B.csv/.png  the reduced model over two factors (the others at their centre)
#pragma once

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "campaign.h"
#include "regression.h"

namespace discsim::doe {

struct FitRequest {
  std::string response = "contacts_per_bead";  ///< a numeric field of summary.json
  bool cubic = false;                          ///< add the cubic terms (3-level designs)
  /// "quadratic" (second order), "interaction" (linear + two-factor interactions) or "linear".
  std::string model = "quadratic";
  double alpha = 0.05;        ///< significance level of the elimination
  bool eliminate = true;      ///< false: keep every term
  bool allowMissing = false;  ///< fit the finished runs only (else every run must be done)
  bool plots = true;          ///< write the PNG plots (the CSV data are always written)
};

struct CampaignFit {
  std::string response, group;
  std::string model = "quadratic";  ///< the terms before elimination (FitRequest::model)
  bool cubic = false;
  std::vector<std::string> runs;  ///< names of the runs fitted
  std::vector<double> y;          ///< their responses
  Eigen::MatrixXd x;              ///< their coded values
  Fit full, reduced;
  /// Terms of the model the fitted runs cannot estimate (only with allowMissing).
  std::vector<Term> notEstimable;
  double alpha = 0.05, tCritical = 0.0;       ///< of the full model's residual degrees of freedom
  std::filesystem::path dir;                  ///< where the outputs were written
  std::vector<std::filesystem::path> images;  ///< PNGs written
};

/// Fits every group of the campaign (one fit when it has none) and writes the outputs.
/// InputError: unknown response (with the valid fields), unfinished runs, a non-numeric value.
std::vector<CampaignFit> fitCampaign(const Campaign& c, const FitRequest& request);

/// Text summary: equation, R^2, coefficients table, eliminated terms, ANOVA.
void printFit(const CampaignFit& f, std::ostream& out);

/// The factor pairs plotted as contours: those of the reduced model's terms, at most `limit`.
std::vector<std::pair<int, int>> contourPairs(const CampaignFit& f, std::size_t limit = 6);

}  // namespace discsim::doe
