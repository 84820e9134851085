// Issue #5's held-out check on DEM truth: the committed calibrated card (models/reduced/coarse_spheres_dem.toml,
// fitted by validation/reduced_model/make_truth.sh) predicts the steady mass flow of the DEM runs held out of its
// fit. The truth table is the concatenated run records (models/reduced/truth/coarse_spheres_periodic.csv); the card
// records its SHA-256, the code commit and the case-card hashes.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

#include "auger/calib/model_card.hpp"
#include "auger/core/sha256.hpp"
#include "auger/io/atomic_file.hpp"
#include "truth_holdout.hpp"

namespace {

const std::filesystem::path kRoot(AUGER_SOURCE_DIR);
const std::filesystem::path kCard = kRoot / "models/reduced/coarse_spheres_dem.toml";
const std::filesystem::path kTruth = kRoot / "models/reduced/truth/coarse_spheres_periodic.csv";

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
  const auto check = auger::validation::check_held_out_rows(kCard, kTruth, {"fill_level", "friction_pp", "friction_pw"});
  ASSERT_FALSE(check.fitted.empty());
  auger::validation::print_held_out_rows(check);
  ASSERT_GE(check.held_out.size(), 3U);
  EXPECT_LE(check.max_abs_error, 0.03) << "held-out error above the tolerance (see docs/reduced-model.md)";
}
