// The mechanism library: Froude numbers against the crib sheet's closed-form values, the smooth hinge, each
// mechanism's equation against direct evaluation, applicability rules; the reduced-model hooks.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>

#include "auger/calib/discrepancy_model.hpp"
#include "auger/calib/mechanisms.hpp"
#include "auger/core/error.hpp"
#include "auger/reduced/steady_state.hpp"
#include "test_discrepancy_synthetic.hpp"

using namespace auger;
using namespace auger::calib;

TEST(Mechanisms, FroudeNumberOfTheStudyScrew) {
  // w^2 R / g with R = 0.06 m: 0.24, 0.67, 1.51 at 60, 100, 150 r/min (crib sheet, 2 digits), 1 near 122 r/min.
  EXPECT_NEAR(froude_number_at(60, 0.06), 0.2415, 5e-4);
  EXPECT_NEAR(froude_number_at(100, 0.06), 0.6709, 5e-4);
  EXPECT_NEAR(froude_number_at(150, 0.06), 1.5095, 5e-4);
  EXPECT_NEAR(froude_number_at(122.1, 0.06), 1.0, 2e-3);
}

TEST(Mechanisms, SmoothHingeLimits) {
  EXPECT_NEAR(smooth_positive_part(-1.0, 0.02), 0.0, 1e-4);
  EXPECT_NEAR(smooth_positive_part(1.0, 0.02), 1.0, 1e-4);
  EXPECT_DOUBLE_EQ(smooth_positive_part(0.0, 0.02), 0.01);
}

TEST(Mechanisms, EquationsMatchDirectEvaluation) {
  const auto data = auger::test::synthetic_data({}, 1);
  const auto lib = standard_mechanisms(data);
  // The six families plus the two shaped members (intake_saturation_shaped, centrifugal_rolloff_shaped).
  ASSERT_EQ(lib.size(), standard_mechanism_names().size() + 2);
  const Eigen::VectorXd q = data.baseline_kg_s;
  double h_mean = 0;
  for (double h : data.covariate("hopper_level_m")->values) h_mean += h / static_cast<double>(data.size());
  for (const auto& m : lib) {
    Eigen::VectorXd theta;
    if (m->name() == "clearance_backflow") theta = Eigen::VectorXd::Constant(1, 0.03);
    if (m->name() == "intake_saturation") theta = Eigen::VectorXd::Constant(1, 0.2);
    if (m->name() == "centrifugal_rolloff") theta = Eigen::Vector2d(0.3, 0.8);
    if (m->name() == "intake_saturation_shaped") theta = Eigen::VectorXd::Constant(1, 0.2);
    if (m->name() == "centrifugal_rolloff_shaped") theta = Eigen::Vector2d(0.3, 0.8);
    if (m->name() == "bulk_density_drift") theta = Eigen::VectorXd::Constant(1, 0.1);
    if (m->name() == "moisture_cohesion") {
      EXPECT_FALSE(m->not_applicable_reason(data, BaselineFreedom::none).empty());  // no moisture column
      continue;
    }
    ASSERT_EQ(static_cast<std::size_t>(theta.size()), m->parameters().size()) << m->name();
    const auto out = m->apply(data, q, theta);
    for (Eigen::Index i = 0; i < q.size(); ++i) {
      double expected = q(i);
      const double fr = std::pow(2 * M_PI * data.speed_rpm(i) / 60, 2) * 0.06 / 9.80665;
      if (m->name() == "clearance_backflow") expected = q(i) - 0.03;
      if (m->name() == "intake_saturation") expected = q(i) / (1 + 0.2 * q(i));
      if (m->name() == "centrifugal_rolloff") expected = q(i) * (1 - 0.3 * 0.5 * ((fr - 0.8) + std::hypot(fr - 0.8, 0.02)));
      if (m->name() == "intake_saturation_shaped") expected = 1 / std::sqrt(1 / (q(i) * q(i)) + 0.2 * 0.2);
      if (m->name() == "centrifugal_rolloff_shaped")
        expected = q(i) * (1 - 0.3 * std::pow(0.5 * ((fr - 0.8) + std::hypot(fr - 0.8, 0.02)), 2));
      if (m->name() == "bulk_density_drift")
        expected = q(i) * (1 + 0.1 * (data.covariate("hopper_level_m")->values[static_cast<std::size_t>(i)] - h_mean));
      EXPECT_NEAR(out(i), expected, 1e-14) << m->name() << " row " << i;
    }
    // A shaped member belongs to a family of the library and counts its chosen exponent as a parameter.
    if (m->family() != m->name()) {
      EXPECT_EQ(m->chosen_shape_parameters(), 1) << m->name();
      const auto names = standard_mechanism_names();
      EXPECT_EQ(std::count(names.begin(), names.end(), m->family()), 1);
    }
  }
  EXPECT_FALSE(lib[1]->not_applicable_reason(data, BaselineFreedom::offset).empty());  // leak aliased with offset
  EXPECT_TRUE(lib[1]->not_applicable_reason(data, BaselineFreedom::scale).empty());
}

TEST(Mechanisms, FreedomNames) {
  EXPECT_EQ(parse_baseline_freedom("scale+offset"), BaselineFreedom::scale_and_offset);
  EXPECT_EQ(to_string(parse_baseline_freedom("offset")), "offset");
  EXPECT_EQ(freedom_parameter_count(BaselineFreedom::scale_and_offset), 2);
}

// A roll-off planted inside the reduced model (its own centrifugal_roll_off option) must be recovered by refitting
// the option inside the model: both parameters within their reported 95 % CIs.
TEST(DiscrepancyModel, RollOffPlantedInTheReducedModelIsRecoveredInsideIt) {
  reduced::ReducedModelParameters card;  // the hand-set wheat-flour defaults
  auto truth = card;
  truth.centrifugal_roll_off.enabled = true;
  truth.centrifugal_roll_off.critical_froude = 0.7;
  truth.centrifugal_roll_off.strength = 1.5;
  auger::test::Normal noise(99);
  std::vector<double> rpm, flow;
  for (int r = 0; r < 3; ++r)
    for (int n = 60; n <= 140; n += 10) {
      rpm.push_back(n);
      flow.push_back(reduced::predict_steady_mass_flow(truth, n) + 0.004 * noise());
    }
  auto data = make_measured_data({{"rpm", rpm}, {"mass_flow_kg_s", flow}}, "", "planted-in-model");
  data.baseline_kg_s = reduced_model_baseline(card, data.speed_rpm);
  data.baseline_name = "model:defaults";
  EXPECT_NEAR(data.baseline_kg_s(0), reduced::predict_steady_mass_flow(card, 60), 1e-15);
  const auto rep = analyse_discrepancy(data);
  ASSERT_NE(rep.chosen_candidate().name, "none") << rep.summary.back();
  // Refit the roll-off inside the model whatever the output-level choice was (the shapes differ: hinge vs quadratic).
  const CandidateResult* rolloff = nullptr;
  for (const auto& c : rep.candidates)
    if (c.name == "centrifugal_rolloff") rolloff = &c;
  ASSERT_NE(rolloff, nullptr);
  const auto fit = fit_mechanism_in_reduced_model(data, card, *rolloff, BaselineFreedom::none);
  ASSERT_TRUE(fit.available) << fit.note;
  ASSERT_EQ(fit.estimates.size(), 2u);
  EXPECT_LE(fit.estimates[0].ci_low, 0.7);
  EXPECT_GE(fit.estimates[0].ci_high, 0.7);
  EXPECT_LE(fit.estimates[1].ci_low, 1.5);
  EXPECT_GE(fit.estimates[1].ci_high, 1.5);
  EXPECT_LT(fit.rmse, 0.006);  // noise 0.004 kg/s
  // Held-out speeds are predicted by the in-model refit far better than by the card without the roll-off.
  EXPECT_LT(fit.loo_rmse, 0.5 * rep.baseline.loo_rmse);
  EXPECT_LT(fit.loo_rmse, 0.01);
  const auto none_fit = fit_mechanism_in_reduced_model(data, card, rep.candidates.front(), BaselineFreedom::none);
  EXPECT_FALSE(none_fit.available);
}
