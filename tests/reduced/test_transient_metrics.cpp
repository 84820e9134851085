// Time scales of reduced-model transients against closed forms: a single well-mixed cell (first-order response),
// tanks in series (Erlang median) and the plug transit time.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "auger/core/error.hpp"
#include "auger/core/units.hpp"
#include "auger/reduced/steady_state.hpp"
#include "auger/reduced/transient_metrics.hpp"
#include "erlang_cdf.hpp"

namespace {

using namespace auger::reduced;

// One cell that is both the feed and the discharge cell: dm/dt = (M_f - m)/tau - r_f m, a first-order system with
// rate lambda = 1/tau + r_f; the outflow r_f m follows it (valid for any speed; the linear model, no back-flow).
ReducedModelParameters single_cell() {
  ReducedModelParameters p;
  p.geometry.screw_length_m = p.geometry.pitch_m;
  p.geometry.feed_length_m = p.geometry.pitch_m;
  p.cells_per_pitch = 1;
  p.intake_time_constant_s = 0.4;
  return p;
}

SimulationOptions fine(double end_s, double interval_s) {
  SimulationOptions o;
  o.end_time_s = end_s;
  o.output_interval_s = interval_s;
  o.integrator.relative_tolerance = 1e-10;
  o.integrator.absolute_tolerance = 1e-14;
  return o;
}

double forward_rate(const ReducedModelParameters& p, double rpm) {
  return p.volumetric_efficiency * auger::units::rpm_to_rev_s(rpm) * p.cells_per_pitch;
}

TEST(TransientTimeScales, PlugTransitTimeIsConveyingLengthOverPitchTimesSpeed) {
  ScrewGeometry g;  // 1.0 m screw, 0.5 m feed, 0.1 m pitch
  EXPECT_DOUBLE_EQ(conveying_length_m(g), 0.5);
  EXPECT_NEAR(plug_transit_time_s(g, 100.0), 0.5 / (0.1 * 100.0 / 60.0), 1e-12);  // 3.0 s
  g.screw_length_m = g.feed_length_m;
  EXPECT_EQ(plug_transit_time_s(g, 100.0), 0.0);
}

TEST(TransientTimeScales, FirstOrderStartUpMatchesClosedForm) {
  // F(t) = F_ss (1 - exp(-lambda t)): half at ln 2 / lambda, 2 % settling at ln 50 / lambda.
  const ReducedModelParameters p = single_cell();
  const double rpm = 100.0;
  const double lambda = 1.0 / p.intake_time_constant_s + forward_rate(p, rpm);
  const auto schedule = SpeedSchedule::constant(rpm);
  const Trajectory tr = simulate(p, schedule, fine(12.0 / lambda, 0.002));
  const auto scales = transient_time_scales(p.geometry, schedule, tr);
  ASSERT_EQ(scales.size(), 1u);
  // Linear interpolation between outputs 0.002 s apart on an exponential of rate ~4.4/s: error < dt^2 lambda / 8
  // ~ 2e-6 s; the run ends at 12/lambda, where F is within 6e-6 of F_ss (shifts the 2 % band by < 1e-3 of it).
  EXPECT_NEAR(scales[0].half_change_time_s, std::log(2.0) / lambda, 1e-4);
  EXPECT_NEAR(scales[0].settling_time_s, std::log(50.0) / lambda, 2e-3);
  EXPECT_NEAR(scales[0].final_outflow_kg_s, predict_steady_mass_flow(p, rpm), 1e-5 * scales[0].final_outflow_kg_s);
  std::printf("first order: half %.5f s (theory %.5f), settling %.5f s (theory %.5f)\n", scales[0].half_change_time_s,
              std::log(2.0) / lambda, scales[0].settling_time_s, std::log(50.0) / lambda);
}

TEST(TransientTimeScales, SpeedStepSettlesAsTheFirstOrderClosedForm) {
  // Step n1 -> n2 at t_s from the n1 steady state: the outflow jumps to r2 m1 at once, then
  // F - F2 = r2 (m1 - m2) exp(-lambda2 (t - t_s)); the band is 2 % of |F2 - F1|.
  const ReducedModelParameters p = single_cell();
  const double n1 = 60.0, n2 = 140.0, t_step = 6.0;
  SpeedSchedule schedule;
  schedule.start_times_s = {0.0, t_step};
  schedule.speeds_rpm = {n1, n2};
  const Trajectory tr = simulate(p, schedule, fine(t_step + 6.0, 0.002));
  const auto scales = transient_time_scales(p.geometry, schedule, tr);
  ASSERT_EQ(scales.size(), 2u);
  const double r1 = forward_rate(p, n1), r2 = forward_rate(p, n2);
  const double lambda1 = 1.0 / p.intake_time_constant_s + r1, lambda2 = 1.0 / p.intake_time_constant_s + r2;
  const double m_full = p.max_fill * p.bulk_density_kg_m3 * p.geometry.flight_area_m2() * p.geometry.pitch_m;
  const double m1 = m_full / p.intake_time_constant_s / lambda1, m2 = m_full / p.intake_time_constant_s / lambda2;
  const double f1 = r1 * m1, f2 = r2 * m2;
  EXPECT_NEAR(scales[1].initial_outflow_kg_s, f1, 1e-6 * f1);  // 6 s = 16 time constants after the start-up
  EXPECT_NEAR(scales[1].final_outflow_kg_s, f2, 1e-6 * f2);
  const double expected = std::log(r2 * std::abs(m1 - m2) / (0.02 * std::abs(f2 - f1))) / lambda2;
  EXPECT_NEAR(scales[1].settling_time_s, expected, 2e-3);
  EXPECT_NEAR(scales[1].start_time_s, t_step, 0.0);
  std::printf("speed step: settling %.5f s (theory %.5f)\n", scales[1].settling_time_s, expected);
}

using auger::test::erlang_cdf;

TEST(TransientTimeScales, TanksInSeriesHalfTimeIsTheErlangMedianAndNotBeforeHalfThePlugTransit) {
  // Conveying section of N_c = k (L - L_f)/p tanks; every feed cell takes its intake directly from the hopper and
  // fills within a few tau_in = 1e-4 s, so the conveying section is fed the constant Q almost from t = 0 and the
  // outflow is Q P(N_c, r_f t): its half time is the Erlang median (found by bisection). The plug-transit bound
  // (half time >= half of N_c/(k n)) is checked, not assumed.
  for (int k : {1, 2, 4, 8}) {
    ReducedModelParameters p;
    p.cells_per_pitch = k;
    p.intake_time_constant_s = 1e-4;
    const double rpm = 100.0;
    const auto schedule = SpeedSchedule::constant(rpm);
    const Trajectory tr = simulate(p, schedule, fine(15.0, 0.005));
    const auto scales = transient_time_scales(p.geometry, schedule, tr);
    ASSERT_EQ(scales.size(), 1u);
    const int tanks = static_cast<int>(std::lround(k * conveying_length_m(p.geometry) / p.geometry.pitch_m));
    const double rf = forward_rate(p, rpm);
    double lo = 0, hi = 10 * tanks / rf;  // bisection for the median of Erlang(N_c, r_f)
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (erlang_cdf(tanks, rf * mid) < 0.5 ? lo : hi) = mid;
    }
    // Tolerance: the feed's delay (~10 tau_in = 1e-3 s) plus the interpolation between outputs 5 ms apart.
    const double median = lo;
    EXPECT_NEAR(scales[0].half_change_time_s, median, 2e-3) << "k = " << k;
    EXPECT_GE(scales[0].half_change_time_s, 0.5 * scales[0].plug_transit_time_s) << "k = " << k;
    std::printf("k = %d: half time %.4f s, Erlang median %.4f s, plug transit %.4f s\n", k, scales[0].half_change_time_s,
                median, scales[0].plug_transit_time_s);
  }
}

TEST(TransientTimeScales, RefusesABadBandAndAnEmptyTrajectory) {
  const ReducedModelParameters p;
  const auto schedule = SpeedSchedule::constant(100.0);
  EXPECT_THROW(transient_time_scales(p.geometry, schedule, Trajectory{}), auger::InputError);
  const Trajectory tr = simulate(p, schedule, fine(1.0, 0.1));
  EXPECT_THROW(transient_time_scales(p.geometry, schedule, tr, 0.0), auger::InputError);
  EXPECT_THROW(transient_time_scales(p.geometry, schedule, tr, 1.0), auger::InputError);
}

}  // namespace
