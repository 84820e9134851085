// Issue #5's held-out check on DEM truth: the committed calibrated card (models/reduced/coarse_spheres_dem.toml,
// fitted by validation/reduced_model/make_truth.sh) predicts the steady mass flow of the DEM runs held out of its
// fit. The truth table is the concatenated run records (models/reduced/truth/coarse_spheres_periodic.csv); the card
// records its SHA-256, the code commit and the case-card hashes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>

#include "auger/calib/model_card.hpp"
#include "auger/core/sha256.hpp"
#include "auger/core/text.hpp"
#include "auger/io/atomic_file.hpp"
#include "auger/io/csv.hpp"
#include "auger/reduced/steady_state.hpp"

namespace {

const std::filesystem::path kRoot(AUGER_SOURCE_DIR);
const std::filesystem::path kCard = kRoot / "models/reduced/coarse_spheres_dem.toml";
const std::filesystem::path kTruth = kRoot / "models/reduced/truth/coarse_spheres_periodic.csv";

// "rows 1,2,3" -> {1, 2, 3}
std::set<std::size_t> fitted_rows(const std::string& text) {
  std::set<std::size_t> rows;
  const std::string body = text.rfind("rows ", 0) == 0 ? text.substr(5) : text;
  for (const auto& s : auger::split(body, ',')) {
    double v = 0;
    if (auger::parse_finite_double(s, v)) rows.insert(static_cast<std::size_t>(v));
  }
  return rows;
}

}  // namespace

TEST(DemTruthHoldout, CardRecordsItsTruthTableAndCode) {
  const auto card = auger::calib::read_reduced_model_card(kCard);
  EXPECT_EQ(card.provenance.truth_sha256, auger::sha256_hex(auger::io::read_file(kTruth)))
      << "the truth table changed after the card was fitted: rerun validation/reduced_model/make_truth.sh";
  EXPECT_FALSE(card.provenance.code_commit.empty());
  EXPECT_NE(card.provenance.dem_cases.find("truth_"), std::string::npos);
  // The card takes the campaign's contact parameters (and the slice's fill) as inputs.
  std::set<std::string> inputs;
  for (const auto& c : card.contacts) inputs.insert(c.name);
  for (const char* name : {"fill_level", "friction_pp", "friction_pw"}) EXPECT_TRUE(inputs.count(name)) << name;
}

// Held-out runs: |predicted - DEM| / DEM of the steady mass flow. The issue asks for 3 %.
TEST(DemTruthHoldout, HeldOutRunsArePredictedWithinTheIssuesTolerance) {
  const auto card = auger::calib::read_reduced_model_card(kCard);
  const auto table = auger::io::read_csv(kTruth);
  const auto fitted = fitted_rows(card.provenance.fitted_runs);
  ASSERT_FALSE(fitted.empty());
  const auto rpm = table.numeric_column("rpm"), flow = table.numeric_column("mass_flow_kg_s"),
             ci = table.numeric_column("mass_flow_ci_kg_s"), fill = table.numeric_column("fill_level"),
             pp = table.numeric_column("friction_pp"), pw = table.numeric_column("friction_pw");
  double worst = 0.0, worst_ci = 0.0;
  int held = 0;
  for (std::size_t i = 0; i < table.n_rows(); ++i) {
    if (fitted.count(i + 1)) continue;
    const auto p = auger::calib::resolve_card_parameters(
        card, {{"fill_level", fill[i]}, {"friction_pp", pp[i]}, {"friction_pw", pw[i]}});
    const double predicted = auger::reduced::predict_steady_mass_flow(p, rpm[i]);
    const double error = (predicted - flow[i]) / flow[i];
    std::printf("held-out row %zu: %g r/min fill %g mu_pp %g mu_pw %g: DEM %.4f +- %.4f kg/s, reduced %.4f (%+.2f %%)\n",
                i + 1, rpm[i], fill[i], pp[i], pw[i], flow[i], ci[i], predicted, 100 * error);
    worst = std::max(worst, std::abs(error));
    worst_ci = std::max(worst_ci, ci[i] / flow[i]);
    ++held;
  }
  ASSERT_GE(held, 3);
  std::printf("max |error| %.2f %% over %d held-out runs; largest DEM 95 %% CI half-width %.1f %% of the flow\n",
              100 * worst, held, 100 * worst_ci);
  EXPECT_LE(worst, 0.03) << "held-out error above the tolerance (see docs/reduced-model.md)";
}
