// Issue #5's held-out check on the wheat-flour DEM truth: the committed card models/reduced/wheat_flour_dem.toml
// (fitted by validation/reduced_model/make_truth_wheat_flour.sh on the flood-fed periodic slice
// models/cases/study_flood_slice.toml) predicts the steady mass flow of the DEM runs held out of its fit. The held-out
// points were drawn (seeded, uniformly inside the campaign's allowed box and 60-140 r/min) before any fit
// (validation/reduced_model/wheat_flour_design.csv, role = holdout). The card is the surrogate auger study's campaign
// calibrates through, so it must take all seven of the campaign's contact parameters as inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "auger/calib/model_card.hpp"
#include "auger/core/sha256.hpp"
#include "auger/io/atomic_file.hpp"
#include "auger/io/csv.hpp"
#include "truth_holdout.hpp"

namespace {

const std::filesystem::path kRoot(AUGER_SOURCE_DIR);
const std::filesystem::path kCard = kRoot / "models/reduced/wheat_flour_dem.toml";
const std::filesystem::path kTruth = kRoot / "models/reduced/truth/wheat_flour_flood_slice.csv";
const std::filesystem::path kDesign = kRoot / "validation/reduced_model/wheat_flour_design.csv";

// The run-record columns of the campaign's seven factors (models/campaigns/wheat_flour_study.toml).
const std::vector<std::string> kContacts = {"restitution_pp", "friction_pp", "rolling_friction_pp", "restitution_pw",
                                            "friction_pw",    "rolling_friction_pw", "surface_energy_pp_j_m2"};

}  // namespace

TEST(WheatFlourTruthHoldout, CardRecordsItsTruthTableAndTakesTheCampaignsContactParameters) {
  const auto card = auger::calib::read_reduced_model_card(kCard);
  EXPECT_EQ(card.provenance.truth_sha256, auger::sha256_hex(auger::io::read_file(kTruth)))
      << "the truth table changed after the card was fitted: rerun validation/reduced_model/make_truth_wheat_flour.sh";
  EXPECT_FALSE(card.provenance.code_commit.empty());
  EXPECT_NE(card.provenance.dem_cases.find("study_flood_slice"), std::string::npos);
  std::set<std::string> inputs;
  for (const auto& c : card.contacts) inputs.insert(c.name);
  for (const auto& name : kContacts) EXPECT_TRUE(inputs.count(name)) << name;
}

// The truth table is the design, in design (priority) order — the first rows of it when the extra fitted points at
// its end were not run: the held-out rows of the card are exactly the held-out draws of the latest design stage the
// table reaches (so the held-out points were not picked after the fit). Each stage's draws are held out of that
// stage's card only and are fit rows from the next stage on: stage 1 holdout1-5, stage 2 holdout_b1-5, stage 3
// holdout_c1-6 (the design's role column marks the latest stage's draws).
TEST(WheatFlourTruthHoldout, HeldOutRowsAreTheDesignsPreChosenHoldoutPoints) {
  const auto card = auger::calib::read_reduced_model_card(kCard);
  const auto table = auger::io::read_csv(kTruth);
  const auto design = auger::io::read_csv(kDesign);
  ASSERT_LE(table.n_rows(), design.n_rows());
  const auto fitted = auger::validation::provenance_rows(card.provenance.fitted_runs);
  const std::size_t role_col = design.column_index("role"), name_col = design.column_index("run");
  const auto design_rpm = design.numeric_column("rpm"), truth_rpm = table.numeric_column("rpm");
  const auto design_stage = design.numeric_column("stage");
  const auto design_pw = design.numeric_column("particle_wall.friction"), truth_pw = table.numeric_column("friction_pw");
  const auto design_gamma = design.numeric_column("particle_particle.surface_energy_j_m2"),
             truth_gamma = table.numeric_column("surface_energy_pp_j_m2");
  double card_stage = 0;
  for (std::size_t i = 0; i < table.n_rows(); ++i) card_stage = std::max(card_stage, design_stage[i]);
  const auto stage_draw = [](const std::string& name, int stage) {
    if (stage == 1) return name.size() == 8 && name.rfind("holdout", 0) == 0 && std::isdigit(name[7]) != 0;
    return name.rfind(std::string("holdout_") + static_cast<char>('a' + stage - 1), 0) == 0;
  };
  std::size_t n_held_out = 0;
  for (std::size_t i = 0; i < design.n_rows(); ++i) {  // the role column marks the latest stage's draws
    const std::string& name = design.rows[i][name_col];
    const int latest = static_cast<int>(design_stage.back());
    EXPECT_EQ(design.rows[i][role_col] == "holdout", stage_draw(name, latest)) << "design row " << i + 1 << " (" << name << ")";
  }
  for (std::size_t i = 0; i < table.n_rows(); ++i) {
    const std::string& name = design.rows[i][name_col];
    const bool held_out = stage_draw(name, static_cast<int>(card_stage));
    n_held_out += held_out ? 1 : 0;
    EXPECT_EQ(held_out, fitted.count(i + 1) == 0) << "row " << i + 1 << " (" << name << ")";
    EXPECT_DOUBLE_EQ(design_rpm[i], truth_rpm[i]) << "row " << i + 1;
    EXPECT_NEAR(design_pw[i], truth_pw[i], 1e-9) << "row " << i + 1;
    EXPECT_NEAR(design_gamma[i], truth_gamma[i], 1e-9) << "row " << i + 1;
  }
  EXPECT_GE(n_held_out, 5U) << "stage " << card_stage << " card";
}

// Held-out runs: |predicted - DEM| / DEM of the steady mass flow. The issue asks for 3 %. The stage-3 card (design and
// 21-term closure committed in 371023e before any stage-3 run; 69 fit rows) predicts the six stage-3 held-out runs
// (rows 70-75, 2 s each, DEM 95 % half widths 0.3-1.3 %) with errors -2.88, -1.01, +2.54, +2.47, -0.09, -0.63 %
// (docs/reduced-model.md, "Stage 3"). The margin is small (2.88 % against 3 %): a refit on a changed truth table
// can fail this, and should be looked at, not loosened. Stages 1 and 2 missed it (12.8 %, 5.85 %).
TEST(WheatFlourTruthHoldout, HeldOutRunsArePredictedWithinTheIssuesTolerance) {
  const auto check = auger::validation::check_held_out_rows(kCard, kTruth, kContacts);
  ASSERT_FALSE(check.fitted.empty());
  auger::validation::print_held_out_rows(check);
  ASSERT_GE(check.held_out.size(), 6U);
  EXPECT_LE(check.max_abs_error, 0.03) << "held-out error above the issue's 3 % (see docs/reduced-model.md)";
}
