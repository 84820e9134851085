// The main job's surrogate, models/reduced/wheat_flour_full.toml (validation/reduced_model/make_wheat_flour_full_card.sh):
// the compartment model of the hopper-fed full conveyor models/cases/study_full.toml, its efficiency a closure over
// speed and the campaign's seven contact parameters fitted on full-conveyor DEM runs
// (models/reduced/truth/full_conveyor_contact.csv). Checked here against what the reduced-model issue asks of it:
// the card is the full conveyor's (geometry, >= 2 cells per pitch), it knows where it came from, its held-out rows are
// the ones the script named before the fit, their steady flows are within 3 % (the target; the DEM's own 95 %
// half widths on these 3-revolution runs are 2-5 %, so the check allows the DEM interval on top: |error| <= 3 % +
// CI/flow), and an empty start takes at least half the plug transit time to deliver half its final flow.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "auger/calib/model_card.hpp"
#include "auger/core/sha256.hpp"
#include "auger/io/atomic_file.hpp"
#include "auger/io/csv.hpp"
#include "auger/reduced/simulation.hpp"
#include "auger/reduced/transient_metrics.hpp"
#include "truth_holdout.hpp"

namespace {

const std::filesystem::path kRoot(AUGER_SOURCE_DIR);
const std::filesystem::path kCard = kRoot / "models/reduced/wheat_flour_full.toml";
const std::filesystem::path kTruth = kRoot / "models/reduced/truth/full_conveyor_contact.csv";

const std::vector<std::string> kContacts = {"restitution_pp", "friction_pp", "rolling_friction_pp", "restitution_pw",
                                            "friction_pw",    "rolling_friction_pw", "surface_energy_pp_j_m2"};

}  // namespace

TEST(WheatFlourFullCard, IsTheFullConveyorsModelAndRecordsItsTruth) {
  const auto card = auger::calib::read_reduced_model_card(kCard);
  EXPECT_EQ(card.provenance.truth_sha256, auger::sha256_hex(auger::io::read_file(kTruth)))
      << "the truth table changed after the card was fitted: rerun validation/reduced_model/make_wheat_flour_full_card.sh";
  EXPECT_NE(card.provenance.dem_cases.find("study_full"), std::string::npos);
  // study_full: 0.3 m screw, 0.1 m feed section under the hopper; at least two cells per pitch
  EXPECT_DOUBLE_EQ(card.parameters.geometry.screw_length_m, 0.3);
  EXPECT_DOUBLE_EQ(card.parameters.geometry.feed_length_m, 0.1);
  EXPECT_GE(card.parameters.cells_per_pitch, 2);
  std::set<std::string> inputs;
  for (const auto& c : card.contacts) inputs.insert(c.name);
  for (const auto& name : kContacts) EXPECT_TRUE(inputs.count(name)) << name;
  EXPECT_FALSE(card.uncertainty.empty());  // the main job's prediction interval comes from it
}

TEST(WheatFlourFullCard, HeldOutRowsAreThePreNamedPointsAndWithinThreePercent) {
  const auto check = auger::validation::check_held_out_rows(kCard, kTruth, kContacts);
  const std::size_t point_col = check.truth.column_index("point");
  std::vector<std::string> point;
  for (const auto& row : check.truth.rows) point.push_back(row[point_col]);
  std::set<std::string> held;
  for (const auto& p : check.held_out) held.insert(point[p.row - 1]);
  EXPECT_EQ(held, (std::set<std::string>{"c3", "c5", "s60", "s120"}));
  auger::validation::print_held_out_rows(check);
  for (const auto& p : check.held_out)
    EXPECT_LE(std::abs(p.relative_error), 0.03 + p.dem_ci_kg_s / p.dem_kg_s) << "row " << p.row << " (" << point[p.row - 1] << ")";
}

TEST(WheatFlourFullCard, EmptyStartDeliversHalfItsFlowNoEarlierThanHalfThePlugTransit) {
  const auto card = auger::calib::read_reduced_model_card(kCard);
  const auto schedule = auger::reduced::SpeedSchedule::constant(100);
  auger::reduced::SimulationOptions options;
  options.end_time_s = 30;
  options.output_interval_s = 0.01;
  const auto trajectory = auger::reduced::simulate(card.parameters, schedule, options);
  const auto scales = auger::reduced::transient_time_scales(card.parameters.geometry, schedule, trajectory);
  ASSERT_EQ(scales.size(), 1u);
  const double transit = auger::reduced::plug_transit_time_s(card.parameters.geometry, 100);
  EXPECT_NEAR(transit, 0.2 / (0.1 * 100 / 60.0), 1e-12);  // (L - L_f) / (p n)
  EXPECT_GE(scales[0].half_change_time_s, 0.5 * transit);
  std::printf("half of the final outflow %.4f kg/s after %.3f s; plug transit %.3f s\n", scales[0].final_outflow_kg_s,
              scales[0].half_change_time_s, transit);
}
