// The reduced model against full-conveyor transients: reading DEM samples into revolution windows, the window
// means against a closed form, and the fit of the dynamic parameters (recovery with intervals; a parameter the
// data cannot see is reported as not identified).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <unistd.h>

#include "auger/calib/transient_calibration.hpp"
#include "auger/core/error.hpp"
#include "auger/core/units.hpp"

namespace {

using namespace auger;
using calib::TransientObservation;

std::filesystem::path scratch(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("auger_transient_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::create_directories(d);
  return d;
}

// A single cell that is both feed and discharge cell: F(t) = Q (1 - exp(-lambda t)), lambda = 1/tau + r_f,
// Q = r_f M_f / (tau lambda) (linear model, no back-flow).
reduced::ReducedModelParameters single_cell() {
  reduced::ReducedModelParameters p;
  p.geometry.screw_length_m = p.geometry.pitch_m;
  p.geometry.feed_length_m = p.geometry.pitch_m;
  p.intake_time_constant_s = 0.3;
  return p;
}

TEST(TransientCalibration, WindowMeansOfTheModelMatchTheFirstOrderIntegral) {
  const reduced::ReducedModelParameters p = single_cell();
  const double rpm = 80.0;
  TransientObservation o;
  o.name = "closed form";
  o.schedule = reduced::SpeedSchedule::constant(rpm);
  o.window_s = 60.0 / rpm;
  o.mass_flow_kg_s.assign(6, 1.0);
  o.conveying_holdup_kg.assign(6, std::nan(""));
  const auto pr = calib::predict_transient(p, o);
  const double rf = p.volumetric_efficiency * units::rpm_to_rev_s(rpm);
  const double lambda = 1.0 / p.intake_time_constant_s + rf;
  const double m_full = p.max_fill * p.bulk_density_kg_m3 * p.geometry.flight_area_m2() * p.geometry.pitch_m;
  const double q = rf * m_full / (p.intake_time_constant_s * lambda);
  for (std::size_t j = 0; j < 6; ++j) {
    const double a = static_cast<double>(j) * o.window_s, b = a + o.window_s;
    const double expected = q * (1.0 - (std::exp(-lambda * a) - std::exp(-lambda * b)) / (lambda * o.window_s));
    // CVODE's default tolerances (relative 1e-6) on the discharged mass: 1e-5 of Q is ample.
    EXPECT_NEAR(pr.mass_flow_kg_s[j], expected, 1e-5 * q) << "window " << j;
    EXPECT_EQ(pr.conveying_holdup_kg[j], 0.0);  // no conveying section
  }
}

// Writes a samples.csv like a DEM run's: sample windows of `interval` s, flow and holdup per sample.
void write_samples(const std::filesystem::path& path, double interval, int count, double flow, double holdup) {
  std::ofstream f(path);
  f << "time_s,mass_flow_kg_s,forward_kg_s,holdup_kg\n";
  for (int i = 1; i <= count; ++i) f << i * interval << "," << flow * (i % 2 ? 0.5 : 1.5) << ",0," << holdup * i << "\n";
}

TEST(TransientCalibration, DemSamplesAreAveragedIntoRevolutionWindows) {
  const auto d = scratch("read");
  const double rpm = 100.0, revolution = 0.6;
  write_samples(d / "samples.csv", revolution / 6.0, 18, 0.8, 0.01);
  const TransientObservation o = calib::read_dem_transient(d / "samples.csv", rpm);
  ASSERT_EQ(o.mass_flow_kg_s.size(), 3u);
  EXPECT_NEAR(o.window_s, revolution, 1e-12);
  for (double f : o.mass_flow_kg_s) EXPECT_NEAR(f, 0.8, 1e-12);  // the 0.5 / 1.5 pulsation cancels per revolution
  EXPECT_NEAR(o.conveying_holdup_kg[0], 0.06, 1e-12);           // the holdup at the window's last sample
  EXPECT_NEAR(o.conveying_holdup_kg[2], 0.18, 1e-12);
  // Two revolutions per window: one window (the 18 samples hold 3 revolutions; the incomplete one is dropped).
  EXPECT_THROW(calib::read_dem_transient(d / "samples.csv", rpm, 2), InputError);  // a single window is refused
  std::filesystem::remove_all(d);
}

TEST(TransientCalibration, SamplesThatDoNotDivideARevolutionAreRefusedWithTheLine) {
  const auto d = scratch("bad");
  write_samples(d / "samples.csv", 0.07, 30, 0.8, 0.01);
  try {
    calib::read_dem_transient(d / "samples.csv", 100.0);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("samples.csv"), std::string::npos) << what;
    EXPECT_NE(what.find("time_s"), std::string::npos) << what;
    EXPECT_NE(what.find("does not divide"), std::string::npos) << what;
  }
  std::filesystem::remove_all(d);
}

// Synthetic start-up of the 1 m screw (0.5 m feed, 2 cells per pitch) at known parameters, with seeded Gaussian
// noise of 2 % of the flow on each revolution mean and 1 % of the holdup: the fit starts 30-50 % away.
TransientObservation synthetic_start_up(const reduced::ReducedModelParameters& truth, unsigned seed, int windows) {
  TransientObservation o;
  o.name = "synthetic seed " + std::to_string(seed);
  o.schedule = reduced::SpeedSchedule::constant(100.0);
  o.window_s = 0.6;
  o.mass_flow_kg_s.assign(static_cast<std::size_t>(windows), 0.0);
  o.conveying_holdup_kg.assign(static_cast<std::size_t>(windows), 0.0);
  const auto clean = calib::predict_transient(truth, o);
  std::mt19937 rng(seed);
  std::normal_distribution<double> z(0.0, 1.0);
  const double q = clean.mass_flow_kg_s.back(), h = clean.conveying_holdup_kg.back();
  for (std::size_t j = 0; j < o.mass_flow_kg_s.size(); ++j) {
    o.mass_flow_kg_s[j] = clean.mass_flow_kg_s[j] + 0.02 * q * z(rng);
    o.conveying_holdup_kg[j] = clean.conveying_holdup_kg[j] + 0.01 * h * z(rng);
  }
  return o;
}

reduced::ReducedModelParameters start_up_truth() {
  reduced::ReducedModelParameters p;
  p.cells_per_pitch = 2;
  p.volumetric_efficiency = 0.8;
  p.max_fill = 1.1;
  p.intake_time_constant_s = 0.25;
  return p;
}

TEST(TransientCalibration, FitRecoversPlantedDynamicParametersInsideTheirIntervals) {
  const reduced::ReducedModelParameters truth = start_up_truth();
  const std::vector<std::string> names{"volumetric_efficiency", "max_fill", "intake_time_constant_s"};
  const double planted[] = {truth.volumetric_efficiency, truth.max_fill, truth.intake_time_constant_s};
  int covered = 0, total = 0;
  for (unsigned seed : {11u, 12u, 13u}) {
    reduced::ReducedModelParameters start = truth;
    start.volumetric_efficiency = 0.55;
    start.max_fill = 0.8;
    start.intake_time_constant_s = 0.5;
    const auto fit = calib::fit_transient(start, names, {synthetic_start_up(truth, seed, 20)});
    ASSERT_TRUE(fit.converged) << fit.status;
    for (std::size_t i = 0; i < names.size(); ++i) {
      const auto& f = fit.fitted[i];
      EXPECT_TRUE(f.identified) << f.name;
      // Each estimate within 4 of its standard errors of the planted value (P < 1e-4 per estimate for a correct
      // linearised error), and the 95 % intervals cover it in most seeds (checked below).
      EXPECT_NEAR(f.value, planted[i], 4.0 * f.std_error) << f.name << " seed " << seed;
      covered += f.ci_low <= planted[i] && planted[i] <= f.ci_high;
      ++total;
    }
    std::printf("seed %u: eta0 %.4f [%.4f, %.4f], phi_max %.4f [%.4f, %.4f], tau_in %.4f [%.4f, %.4f] s\n", seed,
                fit.fitted[0].value, fit.fitted[0].ci_low, fit.fitted[0].ci_high, fit.fitted[1].value,
                fit.fitted[1].ci_low, fit.fitted[1].ci_high, fit.fitted[2].value, fit.fitted[2].ci_low,
                fit.fitted[2].ci_high);
  }
  // 9 intervals of nominal 95 % coverage: at least 7 cover (P(X <= 6) = 0.8 % for Binomial(9, 0.95)).
  EXPECT_GE(covered, 7) << covered << " of " << total;
}

TEST(TransientCalibration, AParameterTheRunCannotSeeIsNotIdentified) {
  // With an intake 1000x faster than a cell passage the start-up does not depend on tau_in (only through
  // 1 - s^N_f, s ~ r_f tau ~ 1e-3): its interval must include zero.
  reduced::ReducedModelParameters truth = start_up_truth();
  truth.intake_time_constant_s = 2e-4;
  const auto fit = calib::fit_transient(truth, {"volumetric_efficiency", "intake_time_constant_s"},
                                        {synthetic_start_up(truth, 21u, 20)});
  ASSERT_EQ(fit.fitted.size(), 2u);
  EXPECT_TRUE(fit.fitted[0].identified);
  EXPECT_FALSE(fit.fitted[1].identified) << fit.fitted[1].value << " +- " << fit.fitted[1].std_error;
  bool noted = false;
  for (const auto& n : fit.notes) noted |= n.find("intake_time_constant_s is not identified") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(TransientCalibration, AFitPressedAgainstAParameterBoundIsNotIdentified) {
  // Data of phi_max = 2 (the model's upper limit) scaled by 1.2 in flow and holdup: the best fit wants phi_max
  // = 2.4, outside the model; the fit stops at the bound and must say so rather than print its tiny interval.
  reduced::ReducedModelParameters truth = start_up_truth();
  truth.max_fill = 2.0;
  TransientObservation o = synthetic_start_up(truth, 51u, 20);
  for (double& f : o.mass_flow_kg_s) f *= 1.2;
  for (double& h : o.conveying_holdup_kg) h *= 1.2;
  reduced::ReducedModelParameters start = truth;
  start.max_fill = 1.6;
  const auto fit = calib::fit_transient(start, {"max_fill"}, {o});
  ASSERT_EQ(fit.fitted.size(), 1u);
  EXPECT_NEAR(fit.fitted[0].value, 2.0, 1e-3);
  EXPECT_FALSE(fit.fitted[0].identified);
  bool noted = false;
  for (const auto& n : fit.notes) noted |= n.find("edge of its valid range") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(TransientCalibration, ComparisonReportsStartUpAndSteadyErrors) {
  const reduced::ReducedModelParameters truth = start_up_truth();
  TransientObservation o = synthetic_start_up(truth, 31u, 20);
  const auto same = calib::compare_transient(truth, o);
  EXPECT_LT(std::abs(same.steady_flow_relative_error), 0.02);  // 2 % noise averaged over 10 windows
  EXPECT_LT(same.start_up_flow_rms_relative, 0.04);            // the noise itself, 2 % per window
  reduced::ReducedModelParameters slow = truth;
  slow.volumetric_efficiency *= 0.5;  // half the transport speed: twice the delay, and less flow
  const auto off = calib::compare_transient(slow, o);
  EXPECT_GT(off.start_up_flow_rms_relative, 0.1);
  EXPECT_LT(off.steady_flow_relative_error, -0.05);
}

TEST(TransientCalibration, UnknownOrNonPositiveParametersAreRefused) {
  const reduced::ReducedModelParameters truth = start_up_truth();
  const TransientObservation o = synthetic_start_up(truth, 41u, 6);
  EXPECT_THROW(calib::fit_transient(truth, {"max_fil"}, {o}), InputError);
  EXPECT_THROW(calib::fit_transient(truth, {"backflow_coefficient"}, {o}), InputError);  // 0: no log
  EXPECT_THROW(calib::fit_transient(truth, {}, {o}), ModelError);
}

}  // namespace
