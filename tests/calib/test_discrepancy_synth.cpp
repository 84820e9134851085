// The synthetic-data generator of the discrepancy analysis (calib::synthesise_measurements) and the study hook
// (calib::judge_reduced_against_truth). The planted equations are checked against closed forms evaluated here
// (noise set to 1e-12 kg/s so the flows are the noise-free planted values to ~1e-11); the random design against its
// documented ranges over 300 seeds; the noise SD against the pooled residual SD (relative error of a pooled SD with
// ~9000 degrees of freedom is ~0.75 %, the bound 3 % is four of those).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>

#include "auger/calib/discrepancy_model.hpp"
#include "auger/calib/discrepancy_synth.hpp"
#include "auger/core/error.hpp"

using namespace auger;
using namespace auger::calib;

namespace {

const std::vector<double>& column(const SyntheticMeasurements& s, const std::string& name) {
  for (const auto& c : s.columns)
    if (c.name == name) return c.values;
  throw std::runtime_error("no column " + name);
}

double mean(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m += x / static_cast<double>(v.size());
  return m;
}

SyntheticMeasurementSpec exact(const std::string& effect, double magnitude) {
  SyntheticMeasurementSpec s;
  s.effect = effect;
  s.magnitude = magnitude;
  s.noise_sd_kg_s = 1e-12;
  s.speeds_rpm = {60, 80, 100, 120, 140};
  s.replicates = 3;
  s.seed = 11;
  return s;
}

}  // namespace

TEST(DiscrepancySynth, PlantedEquationsMatchTheirClosedForms) {
  const double area = std::numbers::pi / 4 * (0.12 * 0.12 - 0.035 * 0.035);
  {
    const auto s = synthesise_measurements(study_conveyor_baseline_kg_s, exact("none", NAN));
    const auto& rpm = column(s, "rpm");
    for (std::size_t i = 0; i < rpm.size(); ++i) {
      EXPECT_NEAR(column(s, "baseline_kg_s")[i], 0.93 * 500.13 * area * 0.1 * rpm[i] / 60, 1e-12);
      EXPECT_NEAR(column(s, "mass_flow_kg_s")[i], column(s, "baseline_kg_s")[i], 1e-10);
    }
    EXPECT_EQ(s.truth.rows, 15u);
    EXPECT_EQ(s.truth.largest_effect_kg_s, 0.0);
  }
  {
    const auto s = synthesise_measurements(study_conveyor_baseline_kg_s, exact("clearance_backflow", 0.03));
    for (std::size_t i = 0; i < s.truth.rows; ++i)
      EXPECT_NEAR(column(s, "mass_flow_kg_s")[i], column(s, "baseline_kg_s")[i] - 0.03, 1e-10);
    EXPECT_NEAR(s.truth.largest_effect_kg_s, 0.03, 1e-15);
  }
  {
    const auto s = synthesise_measurements(study_conveyor_baseline_kg_s, exact("intake_saturation", 6.0));
    for (std::size_t i = 0; i < s.truth.rows; ++i) {
      const double q = column(s, "baseline_kg_s")[i];
      EXPECT_NEAR(column(s, "mass_flow_kg_s")[i], q / (1 + q / 6.0), 1e-10);
    }
    EXPECT_NEAR(s.truth.parameters.at(0).second, 1 / 6.0, 1e-15);
  }
  {
    auto spec = exact("centrifugal_rolloff", 0.25);
    spec.critical_froude = 0.8;
    const auto s = synthesise_measurements(study_conveyor_baseline_kg_s, spec);
    for (std::size_t i = 0; i < s.truth.rows; ++i) {
      const double n = column(s, "rpm")[i], q = column(s, "baseline_kg_s")[i];
      const double w = 2 * std::numbers::pi * n / 60, fr = w * w * 0.06 / 9.80665;
      const double hinge = 0.5 * ((fr - 0.8) + std::sqrt((fr - 0.8) * (fr - 0.8) + 0.02 * 0.02));
      EXPECT_NEAR(column(s, "mass_flow_kg_s")[i], q * (1 - 0.25 * hinge), 1e-10) << n;
    }
  }
  {
    const auto s = synthesise_measurements(study_conveyor_baseline_kg_s, exact("bulk_density_drift", 0.1));
    EXPECT_EQ(s.truth.covariate, "hopper_level_m");
    const auto& h = column(s, "hopper_level_m");
    const double hm = mean(h);
    for (std::size_t i = 0; i < s.truth.rows; ++i) {
      EXPECT_GE(h[i], 0.2);
      EXPECT_LE(h[i], 0.8);
      EXPECT_NEAR(column(s, "mass_flow_kg_s")[i], column(s, "baseline_kg_s")[i] * (1 + 0.1 * (h[i] - hm)), 1e-10);
    }
  }
  {
    auto spec = exact("bulk_density_drift", 1e-4);
    spec.covariates = {"time_s"};  // drift with time when there is no hopper level
    const auto s = synthesise_measurements(study_conveyor_baseline_kg_s, spec);
    EXPECT_EQ(s.truth.covariate, "time_s");
    EXPECT_EQ(s.truth.parameters.at(0).first, "coefficient_per_time_s");
  }
  {
    const auto s = synthesise_measurements(study_conveyor_baseline_kg_s, exact("moisture_cohesion", 0.02));
    const auto& w = column(s, "moisture_percent");
    const double wm = mean(w);
    for (std::size_t i = 0; i < s.truth.rows; ++i)  // moisture lowers the flow: gamma = -0.02
      EXPECT_NEAR(column(s, "mass_flow_kg_s")[i], column(s, "baseline_kg_s")[i] * (1 - 0.02 * (w[i] - wm)), 1e-10);
  }
}

TEST(DiscrepancySynth, MagnitudeInNoiseSdsIsTheLargestEffect) {
  for (const char* effect : {"clearance_backflow", "intake_saturation", "centrifugal_rolloff", "bulk_density_drift", "moisture_cohesion"}) {
    SyntheticMeasurementSpec spec;
    spec.effect = effect;
    spec.magnitude_sigma = 4.0;
    spec.seed = 3;
    const auto s = synthesise_measurements(study_conveyor_baseline_kg_s, spec);
    EXPECT_NEAR(s.truth.largest_effect_sigma, 4.0, 1e-9) << effect;
    EXPECT_NEAR(s.truth.largest_effect_kg_s, 4.0 * s.truth.noise_sd_kg_s, 1e-12) << effect;
  }
}

TEST(DiscrepancySynth, SameSeedSameDataAndTheRandomDesignStaysInItsRanges) {
  SyntheticMeasurementSpec spec;
  spec.effect = "centrifugal_rolloff";
  spec.seed = 42;
  const auto a = synthesise_measurements(study_conveyor_baseline_kg_s, spec);
  const auto b = synthesise_measurements(study_conveyor_baseline_kg_s, spec);
  EXPECT_EQ(column(a, "mass_flow_kg_s"), column(b, "mass_flow_kg_s"));
  std::set<std::size_t> level_counts;
  std::set<int> replicate_counts;
  double pooled = 0, dof = 0;
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    spec.seed = seed;
    spec.effect = seed % 2 ? "none" : "centrifugal_rolloff";
    const auto s = synthesise_measurements(study_conveyor_baseline_kg_s, spec);
    const auto& t = s.truth;
    level_counts.insert(t.speed_levels_rpm.size());
    replicate_counts.insert(t.replicates);
    EXPECT_GE(t.speed_levels_rpm.front(), 40);
    EXPECT_LE(t.speed_levels_rpm.front(), 70);
    EXPECT_GE(t.speed_levels_rpm.back(), 120);
    EXPECT_LE(t.speed_levels_rpm.back(), 160);
    EXPECT_EQ(t.rows, t.speed_levels_rpm.size() * static_cast<std::size_t>(t.replicates));
    const double mean_q = mean(column(s, "baseline_kg_s"));
    EXPECT_GE(t.noise_sd_kg_s, 0.004 * mean_q * (1 - 1e-12));
    EXPECT_LE(t.noise_sd_kg_s, 0.015 * mean_q * (1 + 1e-12));
    if (spec.effect == "none") {
      for (std::size_t i = 0; i < t.rows; ++i) {
        const double z = (column(s, "mass_flow_kg_s")[i] - column(s, "baseline_kg_s")[i]) / t.noise_sd_kg_s;
        pooled += z * z;
        dof += 1;
      }
    } else {
      EXPECT_GE(t.largest_effect_sigma, 1.0 - 1e-9);
      EXPECT_LE(t.largest_effect_sigma, 8.0 + 1e-9);
      // The critical speed lies inside the measured range.
      const double fr_c = t.parameters.at(1).second;
      EXPECT_GT(fr_c, froude_number_at(t.speed_levels_rpm.front(), 0.06));
      EXPECT_LT(fr_c, froude_number_at(t.speed_levels_rpm.back(), 0.06));
    }
  }
  EXPECT_EQ(level_counts, (std::set<std::size_t>{5, 6, 7, 8, 9}));
  EXPECT_EQ(replicate_counts, (std::set<int>{2, 3, 4, 5}));
  EXPECT_NEAR(std::sqrt(pooled / dof), 1.0, 0.03);
}

TEST(DiscrepancySynth, BadSpecificationsAreInputErrors) {
  const auto throws_with = [](SyntheticMeasurementSpec spec, const std::string& text) {
    try {
      (void)synthesise_measurements(study_conveyor_baseline_kg_s, spec);
      ADD_FAILURE() << "no error for " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  SyntheticMeasurementSpec s;
  s.effect = "clearance_backflw";
  throws_with(s, "clearance_backflow");  // did you mean
  s = {};
  s.covariates = {"torque_Nm"};
  throws_with(s, "torque_Nm");
  s = {};
  s.speeds_rpm = {100, 100};
  throws_with(s, "distinct speed");
  s = {};
  s.speeds_rpm = {60, 100, 140};
  s.effect = "centrifugal_rolloff";
  throws_with(s, "at least 4 speed levels");
  s = {};
  s.noise_sd_kg_s = -0.01;
  throws_with(s, "not positive");
  s = {};
  s.effect = "clearance_backflow";
  s.magnitude = 5.0;  // more than the whole flow
  throws_with(s, "positive flow");
  s = {};
  s.speeds_rpm = {-60, 100};
  throws_with(s, "not positive");
}

TEST(DiscrepancyStudyHook, JudgesTheReducedModelOnHeldOutDemRuns) {
  // Synthetic DEM truth: the card's own steady state with a roll-off planted above Fr_c = 0.8 (8 noise SDs at the top
  // speed) at nine held-out speeds, one run each (DEM runs are not replicated). The hook must select the roll-off,
  // lower the leave-one-run-out RMSE by more than half and refit it inside the model; with nothing planted it must
  // select none.
  const auto card = read_reduced_model_card(std::string(AUGER_SOURCE_DIR) + "/models/reduced/wheat_flour_default.toml");
  const BaselineFlow model = [&](double rpm) { return reduced_model_baseline(card.parameters, Eigen::VectorXd::Constant(1, rpm))(0); };
  for (const std::string effect : {"centrifugal_rolloff", "none"}) {
    SyntheticMeasurementSpec spec;
    spec.effect = effect;
    spec.magnitude_sigma = 8.0;
    spec.critical_froude = 0.8;
    spec.noise_sd_kg_s = 0.004;
    spec.speeds_rpm = {55, 65, 75, 85, 95, 105, 115, 125, 135, 145};
    spec.replicates = 1;
    spec.seed = 7;
    const auto truth = synthesise_measurements(model, spec);
    std::vector<DemObservation> runs;
    for (std::size_t i = 0; i < truth.truth.rows; ++i) {
      DemObservation o;
      o.speed_rpm = column(truth, "rpm")[i];
      o.mass_flow_kg_s = column(truth, "mass_flow_kg_s")[i];
      runs.push_back(o);
    }
    const auto j = judge_reduced_against_truth(card, runs);
    EXPECT_EQ(j.selected, effect);
    EXPECT_EQ(j.verdict, effect == "none" ? "none" : "explained");
    EXPECT_EQ(j.report.loo_scheme, "leave one row out");
    if (effect == "none") {
      EXPECT_FALSE(j.embedded.available);
      EXPECT_NEAR(j.loo_rmse_reduction_percent, 0.0, 1e-12);
    } else {
      EXPECT_GT(j.loo_rmse_reduction_percent, 50.0);
      EXPECT_LT(j.extended_loo_rmse, j.base_loo_rmse);
      EXPECT_TRUE(j.embedded.available) << j.embedded.note;
      EXPECT_LT(j.embedded.rmse, 0.5 * j.base_rmse);
    }
  }
  EXPECT_THROW((void)judge_reduced_against_truth(card, {{100, {}, 0.8, 0, 0, 0}, {100, {}, 0.81, 0, 0, 0}, {100, {}, 0.79, 0, 0, 0}}),
               InputError);  // a single speed
}
