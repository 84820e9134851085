// Square terms of the reduced model's closures (theta = ... + c_jj x_j^2), used by the wheat-flour card whose truth
// spans the campaign's wide allowed box: the card format carries them (power = 2) and the calibration recovers a
// planted curvature. Independent checks: the closed-form value c0 + c1 u + c2 u^2 at hand-picked u, and the fit of
// noise-free synthetic data (the reduced model's own steady state) returning the planted coefficients.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "auger/calib/model_card.hpp"
#include "auger/calib/reduced_calibration.hpp"
#include "auger/core/error.hpp"
#include "auger/reduced/steady_state.hpp"

namespace {

using auger::calib::CalibratedParameter;
using auger::calib::CalibrationSetup;
using auger::calib::ParameterClosure;

CalibrationSetup quadratic_setup() {
  CalibrationSetup s;
  s.base.geometry.feed_length_m = s.base.geometry.screw_length_m = 0.5;  // every cell a feed cell: flow = eta phi_max rho_b A p n
  s.base.intake_time_constant_s = 0.001;
  ParameterClosure eta;
  eta.parameter = CalibratedParameter::volumetric_efficiency;
  eta.initial_value = 0.7;
  eta.speed_term = true;
  eta.contact_terms = {0};
  eta.square_terms = {0};
  s.closures = {eta};
  s.use_fill = s.use_axial_velocity = s.use_backflow = false;
  s.uncertainty.mass_flow_kg_s = 1e-4;
  return s;
}

// The card written from a one-contact (friction_pw) fit gives the fit's steady flows at each speed and contact value.
void expect_card_reproduces_fit(const auger::calib::CalibrationResult& fit, const std::vector<double>& speeds_rpm,
                                const std::vector<double>& friction_pw) {
  const auto card = auger::calib::card_from_calibration(fit, {"friction_pw"});
  for (double rpm : speeds_rpm) {
    for (double x : friction_pw) {
      const double direct = auger::reduced::predict_steady_mass_flow(fit.parameters_at(rpm, {x}), rpm);
      const auto p = auger::calib::resolve_card_parameters(card, {{"friction_pw", x}});
      EXPECT_NEAR(auger::reduced::predict_steady_mass_flow(p, rpm), direct, 1e-12) << rpm << " " << x;
    }
  }
}

}  // namespace

TEST(SquareClosure, CardCarriesAndResolvesASquareTerm) {
  auger::calib::ReducedModelCard in;
  in.name = "square";
  in.parameters.volumetric_efficiency = 0.8;
  in.contacts = {{"friction_pw", 0.6, 0.4, ""}};
  in.contact_terms = {{"volumetric_efficiency", "friction_pw", -0.1, 1}, {"volumetric_efficiency", "friction_pw", 0.05, 2}};
  const auto out = auger::calib::parse_reduced_model_card(auger::calib::format_reduced_model_card(in), "memory");
  ASSERT_EQ(out.contact_terms.size(), 2u);
  EXPECT_EQ(out.contact_terms[0].power, 1);
  EXPECT_EQ(out.contact_terms[1].power, 2);
  // u = (1.0 - 0.6) / 0.4 = 1: 0.8 - 0.1 + 0.05; u = (0.2 - 0.6) / 0.4 = -1: 0.8 + 0.1 + 0.05; u = 0.5 at 0.8.
  EXPECT_NEAR(auger::calib::resolve_card_parameters(out, {{"friction_pw", 1.0}}).volumetric_efficiency, 0.75, 1e-14);
  EXPECT_NEAR(auger::calib::resolve_card_parameters(out, {{"friction_pw", 0.2}}).volumetric_efficiency, 0.95, 1e-14);
  EXPECT_NEAR(auger::calib::resolve_card_parameters(out, {{"friction_pw", 0.8}}).volumetric_efficiency,
              0.8 - 0.1 * 0.5 + 0.05 * 0.25, 1e-14);
  // A card without power keys (the format before square terms) reads as affine terms.
  auto text = auger::calib::format_reduced_model_card(in);
  EXPECT_NE(text.find("power = 2"), std::string::npos);
  EXPECT_EQ(text.find("power = 1"), std::string::npos);
}

TEST(SquareClosure, CalibrationRecoversAPlantedCurvatureAndTheCardReproducesIt) {
  const CalibrationSetup truth = quadratic_setup();
  Eigen::VectorXd planted(4);
  planted << 0.75, 0.02, -0.12, 0.04;  // base, speed, linear, square
  const std::vector<std::vector<double>> points = {{-1.0}, {-0.5}, {0.0}, {0.5}, {1.0}};
  const auto table = auger::calib::synthesize_dem_table(truth, planted, {"friction_pw"}, {60, 100, 140}, points, 7);
  // With sd 1e-4 kg/s on flows of ~0.6 kg/s the coefficients are fixed to ~1e-3 of their size; 5e-3 absolute is
  // well above that and far below the planted curvature 0.04.
  const auto fit = auger::calib::calibrate_reduced_model(table, truth);
  ASSERT_TRUE(fit.converged);
  ASSERT_EQ(fit.coefficients.size(), 4u);
  EXPECT_EQ(fit.coefficients[3].name, "volumetric_efficiency.friction_pw^2");
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(fit.coefficients[static_cast<std::size_t>(i)].estimate, planted[i], 5e-3) << i;
  // The card written from the fit gives the fit's flows at every speed and contact point.
  expect_card_reproduces_fit(fit, {60.0, 110.0}, {-0.8, 0.3});
  // An affine closure cannot carry the curvature: its weighted residual is far above the quadratic one's.
  CalibrationSetup affine = truth;
  affine.closures[0].square_terms.clear();
  const auto linear_fit = auger::calib::calibrate_reduced_model(table, affine);
  EXPECT_GT(linear_fit.rss, 100 * std::max(fit.rss, 1.0));
}

// Interaction terms (contact2): coefficient * u * u2, the wall friction x wall rolling friction term of the
// wheat-flour card. Closed form at hand-picked points; an undeclared second contact is refused.
TEST(SquareClosure, CardCarriesAndResolvesAnInteractionTerm) {
  auger::calib::ReducedModelCard in;
  in.name = "interaction";
  in.parameters.volumetric_efficiency = 0.7;
  in.contacts = {{"friction_pw", 0.6, 0.4, ""}, {"rolling_friction_pw", 0.45, 0.35, ""}};
  in.contact_terms = {{"volumetric_efficiency", "friction_pw", -0.03, 1, "rolling_friction_pw"}};
  const auto text = auger::calib::format_reduced_model_card(in);
  const auto out = auger::calib::parse_reduced_model_card(text, "memory");
  ASSERT_EQ(out.contact_terms.size(), 1u);
  EXPECT_EQ(out.contact_terms[0].contact2, "rolling_friction_pw");
  // u = 1, u2 = 1: 0.7 - 0.03; u = 1, u2 = -1: 0.7 + 0.03; u2 = 0 (at its reference): 0.7.
  EXPECT_NEAR(auger::calib::resolve_card_parameters(out, {{"friction_pw", 1.0}, {"rolling_friction_pw", 0.8}}).volumetric_efficiency,
              0.67, 1e-14);
  EXPECT_NEAR(auger::calib::resolve_card_parameters(out, {{"friction_pw", 1.0}, {"rolling_friction_pw", 0.1}}).volumetric_efficiency,
              0.73, 1e-14);
  EXPECT_NEAR(auger::calib::resolve_card_parameters(out, {{"friction_pw", 0.2}}).volumetric_efficiency, 0.7, 1e-14);
  std::string bad = text;
  bad.replace(bad.find("contact2 = 'rolling_friction_pw'"), std::string("contact2 = 'rolling_friction_pw'").size(),
              "contact2 = 'rolling_friction_pv'");
  EXPECT_THROW(auger::calib::parse_reduced_model_card(bad, "memory"), auger::InputError);
}

// Cube terms (power 3) and speed x contact terms (contact terms of efficiency_speed_slope), the stage-3 closure of
// the wheat-flour card: closed form c0 + c1 u + c3 u^3 + (s0 + s1 u)(n/n_ref - 1) at hand-picked points, the fit of
// noise-free-ish synthetic data returning the planted coefficients, and the card reproducing the fit's flows.
TEST(SquareClosure, CardCarriesACubeTermAndASpeedSlopeThatDependsOnAContact) {
  auger::calib::ReducedModelCard in;
  in.name = "cube";
  in.parameters.volumetric_efficiency = 0.7;
  in.parameters.efficiency_speed_slope = 0.01;
  in.contacts = {{"friction_pw", 0.6, 0.4, ""}};
  in.contact_terms = {{"volumetric_efficiency", "friction_pw", -0.1, 3}, {"efficiency_speed_slope", "friction_pw", 0.05, 1}};
  const auto text = auger::calib::format_reduced_model_card(in);
  EXPECT_NE(text.find("power = 3"), std::string::npos);
  const auto out = auger::calib::parse_reduced_model_card(text, "memory");
  ASSERT_EQ(out.contact_terms.size(), 2u);
  EXPECT_EQ(out.contact_terms[0].power, 3);
  // u = 0.5 (friction 0.8): eta0 = 0.7 - 0.1 / 8, slope 0.01 + 0.025; u = -1 (0.2): 0.8, slope -0.04.
  const auto p = auger::calib::resolve_card_parameters(out, {{"friction_pw", 0.8}});
  EXPECT_NEAR(p.volumetric_efficiency, 0.7 - 0.0125, 1e-14);
  EXPECT_NEAR(p.efficiency_speed_slope, 0.035, 1e-14);
  const auto q = auger::calib::resolve_card_parameters(out, {{"friction_pw", 0.2}});
  EXPECT_NEAR(q.volumetric_efficiency, 0.8, 1e-14);
  EXPECT_NEAR(q.efficiency_speed_slope, -0.04, 1e-14);
  std::string bad = text;
  bad.replace(bad.find("power = 3"), 9, "power = 4");
  EXPECT_THROW(auger::calib::parse_reduced_model_card(bad, "memory"), auger::InputError);
}

TEST(SquareClosure, CalibrationRecoversAPlantedCubeAndSpeedInteractionAndTheCardReproducesThem) {
  CalibrationSetup truth = quadratic_setup();
  truth.closures[0].cube_terms = {0};
  truth.closures[0].speed_contact_terms = {0};
  Eigen::VectorXd planted(6);
  planted << 0.75, 0.02, -0.12, 0.04, 0.03, 0.05;  // base, speed, linear, square, cube, speed x friction
  const std::vector<std::vector<double>> points = {{-1.0}, {-0.5}, {0.0}, {0.5}, {1.0}};
  const auto table = auger::calib::synthesize_dem_table(truth, planted, {"friction_pw"}, {60, 100, 140}, points, 11);
  const auto fit = auger::calib::calibrate_reduced_model(table, truth);
  ASSERT_TRUE(fit.converged);
  ASSERT_EQ(fit.coefficients.size(), 6u);
  EXPECT_EQ(fit.coefficients[4].name, "volumetric_efficiency.friction_pw^3");
  EXPECT_EQ(fit.coefficients[5].name, "volumetric_efficiency.speed*friction_pw");
  // sd 1e-4 kg/s on ~0.6 kg/s: coefficients to ~1e-3 of their size (as above); 5e-3 is far below every planted term.
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(fit.coefficients[static_cast<std::size_t>(i)].estimate, planted[i], 5e-3) << i;
  expect_card_reproduces_fit(fit, {60.0, 125.0}, {-0.8, 0.3, 0.9});
  // Without the speed x contact term the planted interaction is left in the residuals.
  CalibrationSetup without = truth;
  without.closures[0].speed_contact_terms.clear();
  EXPECT_GT(auger::calib::calibrate_reduced_model(table, without).rss, 100 * std::max(fit.rss, 1.0));
  // A speed x contact term needs the speed term.
  CalibrationSetup no_speed = truth;
  no_speed.closures[0].speed_term = false;
  EXPECT_THROW(auger::calib::calibrate_reduced_model(table, no_speed), auger::InputError);
}
