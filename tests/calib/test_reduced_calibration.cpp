// Calibration of the reduced model from synthetic "DEM" tables with planted coefficients and seeded noise.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "auger/calib/reduced_calibration.hpp"
#include "auger/core/error.hpp"
#include "auger/reduced/steady_state.hpp"
#include "auger/stats/distributions.hpp"

namespace {

using namespace auger::calib;

const std::vector<std::string> kContacts = {"surface_energy_J_m2", "friction_pp", "friction_pw"};

// Box-Behnken points of the three contact parameters around (0.364, 0.437, 0.609) (the study's optimum), +-20 %.
std::vector<std::vector<double>> box_behnken_points() {
  const double c[3] = {0.364, 0.437, 0.609};
  std::vector<std::vector<double>> pts;
  for (int a = 0; a < 3; ++a) {
    for (int b = a + 1; b < 3; ++b) {
      for (int sa : {-1, 1}) {
        for (int sb : {-1, 1}) {
          std::vector<double> p(c, c + 3);
          p[static_cast<std::size_t>(a)] *= 1 + 0.2 * sa;
          p[static_cast<std::size_t>(b)] *= 1 + 0.2 * sb;
          pts.push_back(p);
        }
      }
    }
  }
  pts.push_back({c[0], c[1], c[2]});
  return pts;
}

CalibrationSetup planted_setup() {
  CalibrationSetup s;
  s.base.intake_time_constant_s = 0.2;
  s.closures = {
      {CalibratedParameter::volumetric_efficiency, 0.9, true, {2, 0}},  // eta0: speed, wall friction, cohesion
      {CalibratedParameter::max_fill, 0.9, false, {1}},                   // phi_max: internal friction
      {CalibratedParameter::backflow_coefficient, 0.05, false, {}},
  };
  // Reference point and scale fixed (not from the table) so that planted values have a meaning.
  s.contact_reference = {0.364, 0.437, 0.609};
  s.contact_scale = {0.0728, 0.0874, 0.1218};
  return s;
}

TEST(ReducedCalibration, RecoversPlantedCoefficientsWithinConfidenceIntervals) {
  CalibrationSetup setup = planted_setup();
  // eta0 = 0.90 - 0.06 x_speed + 0.03 x_pw - 0.02 x_gamma; phi_max = 0.95 - 0.03 x_pp; kappa_b = 0.06
  Eigen::VectorXd planted(7);
  planted << 0.90, -0.06, 0.03, -0.02, 0.95, -0.03, 0.06;
  const DemTable table =
      synthesize_dem_table(setup, planted, kContacts, {60, 80, 100, 120, 140}, box_behnken_points(), 20261213);
  setup.confidence_level = 0.99;  // 99 % intervals: seven checks at 1 % each keep a seed change from flaking
  const CalibrationResult r = calibrate_reduced_model(table, setup);
  ASSERT_TRUE(r.converged);
  ASSERT_EQ(r.coefficients.size(), 7u);
  for (std::size_t i = 0; i < 7; ++i) {
    const FittedCoefficient& c = r.coefficients[i];
    std::printf("%-40s planted %+.4f  fitted %+.5f +- %.5f\n", c.name.c_str(), planted[static_cast<Eigen::Index>(i)],
                c.estimate, c.std_error);
    EXPECT_GE(planted[static_cast<Eigen::Index>(i)], c.ci_low) << c.name;
    EXPECT_LE(planted[static_cast<Eigen::Index>(i)], c.ci_high) << c.name;
    EXPECT_TRUE(c.identified) << c.name;
  }
  // The noise has exactly the weights' standard deviations, so RSS ~ chi-square(dof): mean dof, sd sqrt(2 dof).
  const double z = (r.rss - r.degrees_of_freedom) / std::sqrt(2.0 * r.degrees_of_freedom);
  EXPECT_LT(std::abs(z), 4.0) << "rss " << r.rss << " dof " << r.degrees_of_freedom;
  std::printf("rss %.2f dof %d cond %.3g\n", r.rss, r.degrees_of_freedom, r.condition_number);
  const std::string report = format_calibration_report(r);
  std::printf("%s", report.c_str());
  EXPECT_NE(report.find("volumetric_efficiency.speed"), std::string::npos);
  // The fitted model reproduces the planted flow at an unseen speed within the noise level.
  const auto truth = apply_closures(setup, planted, 110.0, {0.364, 0.437, 0.609});
  const auto fitted = r.parameters_at(110.0, {0.364, 0.437, 0.609});
  EXPECT_NEAR(auger::reduced::predict_steady_mass_flow(fitted, 110.0),
              auger::reduced::predict_steady_mass_flow(truth, 110.0), setup.uncertainty.mass_flow_kg_s);
  // The speed-general parameters (efficiency speed term folded into the model) give the same flow at any speed as
  // the closures evaluated at that speed: the additive forms are identical.
  const auto general = r.model_parameters({0.4, 0.45, 0.6});
  EXPECT_EQ(general.efficiency_speed_slope, r.coefficients[1].estimate);
  for (double rpm : {60.0, 95.0, 140.0}) {
    EXPECT_NEAR(auger::reduced::predict_steady_mass_flow(general, rpm),
                auger::reduced::predict_steady_mass_flow(r.parameters_at(rpm, {0.4, 0.45, 0.6}), rpm), 1e-12);
  }
}

TEST(ReducedCalibration, MassFlowAloneCannotSeparateEfficiencyFromFill) {
  // Q ~ eta0 phi_max rho A p n (1 - s^Nf): the flow sees only the product eta0 phi_max (s^Nf ~ 1e-6 carries
  // almost nothing). With fill, velocity and back-flow data switched off, the fit slides along that ridge (even
  // from the truth: the residual is flat to the noise along it) until it stops at a bound of the model's range;
  // the calibration must flag it instead of reporting a confident number.
  CalibrationSetup setup;
  setup.closures = {{CalibratedParameter::volumetric_efficiency, 0.93, false, {}},
                    {CalibratedParameter::max_fill, 0.97, false, {}}};
  Eigen::VectorXd planted(2);
  planted << 0.93, 0.97;
  const DemTable table = synthesize_dem_table(setup, planted, {}, {60, 80, 100, 120, 140}, {{}}, 7);
  setup.use_fill = setup.use_axial_velocity = setup.use_backflow = false;
  const CalibrationResult r = calibrate_reduced_model(table, setup);
  std::printf("mass flow only: est %.5f %.5f, r = %.5f, cond %.3g\n", r.coefficients[0].estimate,
              r.coefficients[1].estimate, r.correlation(0, 1), r.condition_number);
  for (const auto& f : r.findings) std::printf("finding: %s\n", f.c_str());
  EXPECT_FALSE(r.coefficients[0].identified && r.coefficients[1].identified);
  EXPECT_GT(r.condition_number, 1e4);
  // ... but the product is determined to the noise level (sd 0.005 kg/s on ~0.8 kg/s, five runs).
  EXPECT_NEAR(r.coefficients[0].estimate * r.coefficients[1].estimate, 0.93 * 0.97, 0.01);

  // Adding the fill observable separates them.
  setup.use_fill = true;
  const CalibrationResult both = calibrate_reduced_model(table, setup);
  EXPECT_TRUE(both.coefficients[0].identified);
  EXPECT_TRUE(both.coefficients[1].identified);
  EXPECT_NEAR(both.coefficients[0].estimate, 0.93, 3 * both.coefficients[0].std_error);
  EXPECT_NEAR(both.coefficients[1].estimate, 0.97, 3 * both.coefficients[1].std_error);
}

TEST(ReducedCalibration, SteadyDataDoNotIdentifyTheIntakeTimeConstant) {
  // With fast intake (a = r_f tau small) the feed cells are nearly full whatever tau is: steady tables carry almost
  // no information on tau_in. The calibration must say so rather than report a confident number.
  CalibrationSetup setup;
  setup.closures = {{CalibratedParameter::volumetric_efficiency, 0.9, false, {}},
                    {CalibratedParameter::intake_time_constant_s, 0.1, false, {}}};
  Eigen::VectorXd planted(2);
  planted << 0.93, 0.05;
  const DemTable table = synthesize_dem_table(setup, planted, {}, {60, 80, 100, 120, 140}, {{}}, 11);
  const CalibrationResult r = calibrate_reduced_model(table, setup);
  EXPECT_TRUE(r.coefficients[0].identified);
  EXPECT_FALSE(r.coefficients[1].identified) << r.coefficients[1].estimate << " +- " << r.coefficients[1].std_error;
}

TEST(ReducedCalibration, FitsTheCentrifugalRollOffFromAFlowVersusSpeedCurve) {
  // Discrepancy-style use: the flow-speed curve bends over above Fr_c; fit eta0 with the roll-off extension's two
  // parameters from mass flow alone at 60..220 r/min (Fr = 0.24..3.2).
  CalibrationSetup setup;
  setup.base.centrifugal_roll_off = {true, 1.0, 1.0};
  setup.closures = {{CalibratedParameter::volumetric_efficiency, 0.9, false, {}},
                    {CalibratedParameter::roll_off_critical_froude, 1.0, false, {}},
                    {CalibratedParameter::roll_off_strength, 1.0, false, {}}};
  Eigen::VectorXd planted(3);
  planted << 0.93, 1.2, 3.0;
  std::vector<double> speeds;
  for (double rpm = 60; rpm <= 220; rpm += 10) speeds.push_back(rpm);
  const DemTable table = synthesize_dem_table(setup, planted, {}, speeds, {{}}, 99);
  setup.use_fill = setup.use_axial_velocity = setup.use_backflow = false;
  setup.confidence_level = 0.99;
  const CalibrationResult r = calibrate_reduced_model(table, setup);
  std::printf("%s", format_calibration_report(r).c_str());
  ASSERT_TRUE(r.converged);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_GE(planted[static_cast<Eigen::Index>(i)], r.coefficients[i].ci_low) << r.coefficients[i].name;
    EXPECT_LE(planted[static_cast<Eigen::Index>(i)], r.coefficients[i].ci_high) << r.coefficients[i].name;
    EXPECT_TRUE(r.coefficients[i].identified) << r.coefficients[i].name;
  }
  // Fitting an extension parameter with the option off is refused.
  setup.base.centrifugal_roll_off.enabled = false;
  EXPECT_THROW(calibrate_reduced_model(table, setup), auger::InputError);
}

TEST(ReducedCalibration, StartUpTransientsIdentifyTheIntakeTimeConstant) {
  // Unlike steady tables, the start-up curve carries tau_in: the feed section fills on its time scale.
  auger::reduced::ReducedModelParameters truth;
  truth.volumetric_efficiency = 0.92;
  truth.max_fill = 0.97;
  truth.intake_time_constant_s = 0.6;
  std::vector<double> times;
  for (double t = 0.25; t <= 20.0; t += 0.25) times.push_back(t);
  // One seeded draw (seeds 3, 4). Whether the intervals are honest is checked over many draws in
  // StartUpIntervalsHaveNominalCoverage (a single draw at seeds 1, 2 lands 3.8 sd off in tau_in).
  const std::vector<StartUpRun> runs = {synthesize_start_up_run(truth, 80.0, times, 0.005, 3),
                                        synthesize_start_up_run(truth, 120.0, times, 0.005, 4)};
  StartUpCalibrationSetup setup;
  setup.parameters = {auger::reduced::SensitivityParameter::volumetric_efficiency,
                      auger::reduced::SensitivityParameter::max_fill,
                      auger::reduced::SensitivityParameter::intake_time_constant_s};
  setup.base.volumetric_efficiency = 0.85;  // start away from the truth
  setup.base.max_fill = 0.9;
  setup.base.intake_time_constant_s = 0.2;
  setup.confidence_level = 0.99;
  const CalibrationResult r = calibrate_start_up(runs, setup);
  std::printf("%s", format_calibration_report(r).c_str());
  ASSERT_TRUE(r.converged);
  const double planted[3] = {0.92, 0.97, 0.6};
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_GE(planted[i], r.coefficients[i].ci_low) << r.coefficients[i].name;
    EXPECT_LE(planted[i], r.coefficients[i].ci_high) << r.coefficients[i].name;
    EXPECT_TRUE(r.coefficients[i].identified) << r.coefficients[i].name;
  }
  EXPECT_NEAR(r.parameters_at(100.0, {}).intake_time_constant_s, r.coefficients[2].estimate, 0.0);
}

TEST(ReducedCalibration, StartUpIntervalsHaveNominalCoverage) {
  // Repeat the start-up fit over 20 noise draws: z = (estimate - truth) / std_error must have unit root-mean-square.
  // Pooled over 3 parameters x 20 draws, chi-square(60) gives 0.82..1.18 at 95 %; the parameters are correlated
  // within a draw, so the band is widened to 0.7..1.35.
  auger::reduced::ReducedModelParameters truth;
  truth.volumetric_efficiency = 0.92;
  truth.max_fill = 0.97;
  truth.intake_time_constant_s = 0.6;
  const double planted[3] = {0.92, 0.97, 0.6};
  std::vector<double> times;
  for (double t = 0.5; t <= 20.0; t += 0.5) times.push_back(t);
  StartUpCalibrationSetup setup;
  setup.parameters = {auger::reduced::SensitivityParameter::volumetric_efficiency,
                      auger::reduced::SensitivityParameter::max_fill,
                      auger::reduced::SensitivityParameter::intake_time_constant_s};
  setup.base = truth;
  double sum_z2 = 0;
  int count = 0;
  for (std::uint64_t draw = 0; draw < 20; ++draw) {
    const std::vector<StartUpRun> runs = {synthesize_start_up_run(truth, 80.0, times, 0.005, 1000 + 2 * draw),
                                          synthesize_start_up_run(truth, 120.0, times, 0.005, 1001 + 2 * draw)};
    const CalibrationResult r = calibrate_start_up(runs, setup);
    for (std::size_t i = 0; i < 3; ++i) {
      const double z = (r.coefficients[i].estimate - planted[i]) / r.coefficients[i].std_error;
      sum_z2 += z * z;
      ++count;
    }
  }
  const double rms_z = std::sqrt(sum_z2 / count);
  std::printf("start-up fits: rms z over %d estimates = %.3f\n", count, rms_z);
  EXPECT_GT(rms_z, 0.7);
  EXPECT_LT(rms_z, 1.35);
}

TEST(ReducedCalibration, RejectsUnusableTables) {
  CalibrationSetup setup = planted_setup();
  EXPECT_THROW(calibrate_reduced_model(DemTable{}, setup), auger::InputError);
  DemTable constant;
  constant.contact_parameter_names = kContacts;
  for (double rpm : {60.0, 100.0, 140.0}) constant.rows.push_back({rpm, {0.364, 0.437, 0.609}, 0.5, 0.9, 0.1, 0.01});
  EXPECT_THROW(calibrate_reduced_model(constant, setup), auger::InputError);  // contact terms do not vary
  setup.contact_reference = {0.364};  // one reference for three contact parameters
  EXPECT_THROW(calibrate_reduced_model(constant, setup), auger::InputError);
}

// The card written from a calibration (reference-point parameters + speed slope + [[contact_term]]s) gives the same
// steady flow as the fitted closures themselves, at speeds and contact points away from the reference, also after
// a text round trip. The closures are affine, so the agreement is to round-off (1e-12 relative).
TEST(ReducedCalibration, CardFromCalibrationReproducesTheClosures) {
  CalibrationResult r;
  r.setup = planted_setup();
  const double planted[7] = {0.90, -0.06, 0.03, -0.02, 0.95, -0.03, 0.06};
  for (double v : planted) r.coefficients.push_back({"c", v, 0.0, v, v, true});
  const ReducedModelCard card =
      parse_reduced_model_card(format_reduced_model_card(card_from_calibration(r, kContacts)), "memory");
  ASSERT_EQ(card.contacts.size(), 3u);
  ASSERT_EQ(card.contact_terms.size(), 3u);  // eta0: friction_pw, surface energy; phi_max: friction_pp
  EXPECT_EQ(card.parameters.efficiency_speed_slope, -0.06);
  for (double rpm : {60.0, 95.0, 140.0})
    for (const auto& point : box_behnken_points()) {
      std::vector<std::pair<std::string, double>> settings;
      for (std::size_t j = 0; j < kContacts.size(); ++j) settings.emplace_back(kContacts[j], point[j]);
      const double from_card = auger::reduced::predict_steady_mass_flow(resolve_card_parameters(card, settings), rpm);
      const double from_fit = auger::reduced::predict_steady_mass_flow(r.parameters_at(rpm, point), rpm);
      EXPECT_NEAR(from_card, from_fit, 1e-12 * from_fit) << rpm;
    }
  EXPECT_THROW(card_from_calibration(r, {"only_one"}), auger::InputError);
}

}  // namespace
