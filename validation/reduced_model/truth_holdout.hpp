// Shared helper of the held-out checks on DEM truth (test_dem_truth_holdout.cpp, test_wheat_flour_truth_holdout.cpp):
// loads a calibrated reduced-model card and its truth table (the concatenated DEM run records), and predicts the steady
// mass flow of every row the card's provenance does not list as fitted.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "auger/calib/model_card.hpp"
#include "auger/core/text.hpp"
#include "auger/io/csv.hpp"
#include "auger/reduced/steady_state.hpp"

namespace auger::validation {

// "rows 1,2,3" (a card's provenance fitted_runs) -> {1, 2, 3}; 1-based truth-table rows.
inline std::set<std::size_t> provenance_rows(const std::string& text) {
  std::set<std::size_t> rows;
  const std::string body = text.rfind("rows ", 0) == 0 ? text.substr(5) : text;
  for (const auto& s : split(body, ',')) {
    double v = 0;
    if (parse_finite_double(s, v)) rows.insert(static_cast<std::size_t>(v));
  }
  return rows;
}

struct HeldOutPrediction {
  std::size_t row = 0;  // 1-based row of the truth table
  double speed_rpm = 0;
  std::vector<std::pair<std::string, double>> contacts;  // the card's inputs at this run
  double dem_kg_s = 0, dem_ci_kg_s = 0, reduced_kg_s = 0;
  double relative_error = 0;  // (reduced - DEM) / DEM
};

struct HeldOutCheck {
  calib::ReducedModelCard card;
  io::CsvTable truth;
  std::set<std::size_t> fitted;  // 1-based rows of the fit
  std::vector<HeldOutPrediction> held_out;
  double max_abs_error = 0;    // max |relative_error| over the held-out rows
  double max_relative_ci = 0;  // largest DEM 95 % CI half-width / flow over the held-out rows
};

// Reads CARD and TRUTH and predicts every row of TRUTH outside the card's fitted rows, with the card evaluated at the
// row's values of CONTACT_COLUMNS (run-record column names = the card's contact input names).
inline HeldOutCheck check_held_out_rows(const std::filesystem::path& card_path, const std::filesystem::path& truth_path,
                                        const std::vector<std::string>& contact_columns) {
  HeldOutCheck check{calib::read_reduced_model_card(card_path), io::read_csv(truth_path), {}, {}, 0, 0};
  check.fitted = provenance_rows(check.card.provenance.fitted_runs);
  const auto rpm = check.truth.numeric_column("rpm");
  const auto flow = check.truth.numeric_column("mass_flow_kg_s");
  const auto ci = check.truth.numeric_column("mass_flow_ci_kg_s");
  std::vector<std::vector<double>> x;
  x.reserve(contact_columns.size());
  for (const auto& name : contact_columns) x.push_back(check.truth.numeric_column(name));
  for (std::size_t i = 0; i < check.truth.n_rows(); ++i) {
    if (check.fitted.count(i + 1) != 0) continue;
    HeldOutPrediction p;
    p.row = i + 1;
    p.speed_rpm = rpm[i];
    for (std::size_t k = 0; k < contact_columns.size(); ++k) p.contacts.emplace_back(contact_columns[k], x[k][i]);
    p.dem_kg_s = flow[i];
    p.dem_ci_kg_s = ci[i];
    p.reduced_kg_s = reduced::predict_steady_mass_flow(calib::resolve_card_parameters(check.card, p.contacts), rpm[i]);
    p.relative_error = (p.reduced_kg_s - p.dem_kg_s) / p.dem_kg_s;
    check.max_abs_error = std::max(check.max_abs_error, std::abs(p.relative_error));
    check.max_relative_ci = std::max(check.max_relative_ci, p.dem_ci_kg_s / p.dem_kg_s);
    check.held_out.push_back(std::move(p));
  }
  return check;
}

// One line per held-out run and a summary line, on standard output (the figures the docs quote).
inline void print_held_out_rows(const HeldOutCheck& check) {
  for (const auto& p : check.held_out) {
    std::printf("held-out row %zu: %g r/min", p.row, p.speed_rpm);
    for (const auto& [name, value] : p.contacts) std::printf(" %s %g", name.c_str(), value);
    std::printf(": DEM %.4f +- %.4f kg/s, reduced %.4f (%+.2f %%)\n", p.dem_kg_s, p.dem_ci_kg_s, p.reduced_kg_s,
                100 * p.relative_error);
  }
  std::printf("max |error| %.2f %% over %zu held-out runs; largest DEM 95 %% CI half-width %.1f %% of the flow\n",
              100 * check.max_abs_error, check.held_out.size(), 100 * check.max_relative_ci);
}

}  // namespace auger::validation
