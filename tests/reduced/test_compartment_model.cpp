// Compartment model: analytic Jacobian, steady state against closed forms, mass conservation, start-up transient
// against tanks-in-series theory, steady-state detection and speed steps.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "auger/core/error.hpp"
#include "auger/core/units.hpp"
#include "auger/reduced/compartment_model.hpp"
#include "auger/reduced/simulation.hpp"
#include "auger/reduced/steady_state.hpp"
#include "erlang_cdf.hpp"

namespace {

using namespace auger::reduced;

ReducedModelParameters everything_on() {
  ReducedModelParameters p;
  p.cells_per_pitch = 2;
  p.fill_efficiency_slope = 0.2;
  p.backflow_coefficient = 0.08;
  p.clearance_leak = {true, 0.01, 0.05};
  p.intake_saturation = {true, 1.5};
  p.centrifugal_roll_off = {true, 0.5, 2.0};
  p.bulk_density_drift = {true, 0.1};
  p.intake_speed_exponent = 1.0;
  p.reference_speed_rpm = 90.0;
  return p;
}

TEST(CompartmentModel, LayoutFollowsGeometry) {
  ReducedModelParameters p;  // 1.0 m screw, 0.5 m feed, pitch 0.1 m
  p.cells_per_pitch = 2;
  const CompartmentModel m(p, SpeedSchedule::constant(100));
  EXPECT_EQ(m.cell_count(), 20);
  EXPECT_EQ(m.feed_cell_count(), 10);
  EXPECT_EQ(m.size(), 22);
  EXPECT_DOUBLE_EQ(m.cell_length_m(), 0.05);
  EXPECT_EQ(m.bandwidth().lower, 1);
  EXPECT_EQ(m.bandwidth().upper, 10);
}

TEST(CompartmentModel, AnalyticJacobianMatchesCentralDifferences) {
  // Every option on, at a speed above the critical Froude number, at an uneven state.
  const CompartmentModel model(everything_on(), SpeedSchedule::constant(140));
  Eigen::VectorXd y = model.empty_state();
  const double cap = model.cell_capacity_kg(140);
  for (Eigen::Index i = 0; i < model.cell_count(); ++i) y[1 + i] = cap * (0.2 + 0.7 * std::sin(0.7 * i) * std::sin(0.7 * i));
  Eigen::MatrixXd analytic = Eigen::MatrixXd::Zero(model.size(), model.size());
  DenseJacobianSink sink(analytic);
  model.jacobian(0.0, y, sink);
  Eigen::MatrixXd numeric(model.size(), model.size());
  Eigen::VectorXd fp(model.size()), fm(model.size());
  for (Eigen::Index j = 0; j < model.size(); ++j) {
    const double h = 1e-6 * cap;
    Eigen::VectorXd yp = y, ym = y;
    yp[j] += h;
    ym[j] -= h;
    model.rhs(0.0, yp, fp);
    model.rhs(0.0, ym, fm);
    numeric.col(j) = (fp - fm) / (2 * h);
  }
  // Central differences: truncation ~h^2 f''' and round-off ~eps |f| / h; both far below 1e-6 of the scale.
  const double scale = analytic.cwiseAbs().maxCoeff();
  EXPECT_LT((analytic - numeric).cwiseAbs().maxCoeff(), 1e-6 * scale);
  // Nothing outside the declared band.
  const JacobianBandwidth b = model.bandwidth();
  for (Eigen::Index i = 0; i < model.size(); ++i) {
    for (Eigen::Index j = 0; j < model.size(); ++j) {
      if (j < i - b.lower || j > i + b.upper) {
        EXPECT_EQ(numeric(i, j), 0.0) << i << "," << j;
      }
    }
  }
}

// Closed form, linear efficiency, no back-flow (derivation in docs/reduced-model.md):
// with a = r_f tau and s = a / (1 + a), the feed cells hold m_i = M_f (1 - s^i), i = 1..N_f, every conveying cell
// holds m_Nf and the throughput is Q = r_f M_f (1 - s^Nf), r_f = eta0 n k, M_f = phi_max rho_b A dx.
TEST(CompartmentModel, SteadyStateMatchesClosedFormWithoutBackflow) {
  for (const double rpm : {60.0, 100.0, 150.0}) {
    ReducedModelParameters p;
    p.intake_time_constant_s = 0.4;  // slow intake: s^Nf is not negligible, the test sees the feed profile
    const CompartmentModel model(p, SpeedSchedule::constant(rpm));
    const double rf = p.volumetric_efficiency * auger::units::rpm_to_rev_s(rpm) * p.cells_per_pitch;
    const double mf = p.max_fill * p.bulk_density_kg_m3 * p.geometry.flight_area_m2() * model.cell_length_m();
    const double a = rf * p.intake_time_constant_s, s = a / (1 + a);
    const auto nf = model.feed_cell_count();
    const double q_exact = rf * mf * (1 - std::pow(s, static_cast<double>(nf)));
    const SteadyState ss = solve_steady_state(p, rpm);
    EXPECT_NEAR(ss.mass_flow_kg_s, q_exact, 1e-12 * q_exact) << rpm;  // direct linear solve: round-off only
    for (Eigen::Index i = 0; i < model.cell_count(); ++i) {
      const double expected = mf * (1 - std::pow(s, static_cast<double>(std::min(i + 1, nf))));
      EXPECT_NEAR(ss.cell_holdup_kg[i], expected, 1e-12 * mf) << "cell " << i;
    }
    EXPECT_DOUBLE_EQ(predict_steady_mass_flow(p, rpm), ss.mass_flow_kg_s);
  }
}

// The same closed form with a speed-driven intake, tau_in(n) = tau_in (n_ref / n)^beta: a = r_f tau_in(n). For
// beta = 1, a = eta0 k tau_in n_ref / 60 does not depend on the speed, so Q / (rho_b A p n) is the same at every
// speed (the intake fills a feed cell in a fixed number of revolutions); beta = 0 is the test above.
TEST(CompartmentModel, SpeedDrivenIntakeMatchesClosedForm) {
  for (const double beta : {0.5, 1.0, 2.0}) {
    double ratio_at_60 = 0.0;
    for (const double rpm : {60.0, 100.0, 150.0}) {
      ReducedModelParameters p;
      p.intake_time_constant_s = 0.4;
      p.intake_speed_exponent = beta;
      p.reference_speed_rpm = 100.0;
      const CompartmentModel model(p, SpeedSchedule::constant(rpm));
      const double tau = 0.4 * std::pow(100.0 / rpm, beta);
      const double rf = p.volumetric_efficiency * auger::units::rpm_to_rev_s(rpm) * p.cells_per_pitch;
      const double mf = p.max_fill * p.bulk_density_kg_m3 * p.geometry.flight_area_m2() * model.cell_length_m();
      const double a = rf * tau, s = a / (1 + a);
      const double q_exact = rf * mf * (1 - std::pow(s, static_cast<double>(model.feed_cell_count())));
      const double q = predict_steady_mass_flow(p, rpm);
      EXPECT_NEAR(q, q_exact, 1e-12 * q_exact) << "beta " << beta << ", " << rpm << " r/min";
      const double ratio = q / full_fill_capacity_kg_s(p, rpm);
      if (rpm == 60.0) ratio_at_60 = ratio;
      if (beta == 1.0) {
        EXPECT_NEAR(ratio, ratio_at_60, 1e-12) << rpm;
      }
      if (beta == 2.0 && rpm > 60.0) {
        EXPECT_GT(ratio, ratio_at_60 + 1e-3) << rpm;  // the intake outpaces the screw
      }
    }
  }
  ReducedModelParameters bad;
  bad.intake_speed_exponent = 2.5;
  EXPECT_THROW(validate(bad), auger::InputError);
  // A speed-driven intake stops with the screw.
  ReducedModelParameters p;
  p.intake_speed_exponent = 1.0;
  const CompartmentModel model(p, SpeedSchedule::constant(0.0));
  double derivative = 1.0;
  EXPECT_EQ(model.intake_flux(model.rates_at(0.0), 0.0, &derivative), 0.0);
}

// Closed form with back-flow (r_b = kappa_b n k, rho = r_b / r_f). Conveying cells j = Nf+1..N carry the constant
// net flux Q, so m_j = (Q / r_f) S_{N-j}, S_k = sum_{i<=k} rho^i. Feed cells solve
// r_f m_{i-1} - (r_f + r_b + 1/tau) m_i + r_b m_{i+1} = -M_f/tau: m_i = M_f + A l1^i + B l2^i with l1,2 the roots
// of r_b l^2 - (r_f + r_b + 1/tau) l + r_f = 0. Cell 1's balance, continuity into cell Nf+1 and the flux Q across
// the last feed boundary fix A, B and Q (a 3x3 system).
TEST(CompartmentModel, SteadyStateMatchesClosedFormWithBackflow) {
  ReducedModelParameters p;
  p.backflow_coefficient = 0.15;
  p.intake_time_constant_s = 0.3;
  const double rpm = 80.0;
  const CompartmentModel model(p, SpeedSchedule::constant(rpm));
  const double n = auger::units::rpm_to_rev_s(rpm);
  const double rf = p.volumetric_efficiency * n, rb = p.backflow_coefficient * n, tau = p.intake_time_constant_s;
  const double mf = p.max_fill * p.bulk_density_kg_m3 * p.geometry.flight_area_m2() * model.cell_length_m();
  const int N = static_cast<int>(model.cell_count()), Nf = static_cast<int>(model.feed_cell_count());
  const double b = rf + rb + 1 / tau, disc = std::sqrt(b * b - 4 * rb * rf);
  const double l1 = (b + disc) / (2 * rb), l2 = (b - disc) / (2 * rb);
  auto S = [&](int k) {
    double sum = 0;
    for (int i = 0; i <= k; ++i) sum += std::pow(rb / rf, i);
    return sum;
  };
  const double s_next = S(N - Nf - 1);
  Eigen::Matrix3d M;
  Eigen::Vector3d rhs;
  // (i) cell 1: -(r_f + 1/tau) m_1 + r_b m_2 = -M_f / tau
  M.row(0) << -(rf + 1 / tau) * l1 + rb * l1 * l1, -(rf + 1 / tau) * l2 + rb * l2 * l2, 0;
  rhs[0] = -mf / tau + (rf + 1 / tau) * mf - rb * mf;
  // (ii) m_{Nf+1} from the feed solution equals (Q / r_f) S_{N-Nf-1}
  M.row(1) << std::pow(l1, Nf + 1), std::pow(l2, Nf + 1), -s_next / rf;
  rhs[1] = -mf;
  // (iii) net flux across the last feed boundary: r_f m_Nf - r_b m_{Nf+1} = Q
  M.row(2) << rf * std::pow(l1, Nf), rf * std::pow(l2, Nf), -1 - rb * s_next / rf;
  rhs[2] = -rf * mf;
  const Eigen::Vector3d abq = M.fullPivLu().solve(rhs);
  const double q_exact = abq[2];
  const SteadyState ss = solve_steady_state(p, rpm);
  EXPECT_NEAR(ss.mass_flow_kg_s, q_exact, 1e-10 * q_exact);  // 3x3 vs N x N solves: round-off (l1^Nf ~ 1e3)
  for (int i = 1; i <= N; ++i) {
    const double expected = i <= Nf ? mf + abq[0] * std::pow(l1, i) + abq[1] * std::pow(l2, i) : q_exact / rf * S(N - i);
    EXPECT_NEAR(ss.cell_holdup_kg[i - 1], expected, 1e-10 * mf) << "cell " << i;
  }
  // Back-flow makes the holdup rise towards the feed end.
  EXPECT_GT(ss.cell_holdup_kg[Nf], ss.cell_holdup_kg[N - 1]);
  std::printf("back-flow 0.15: Q = %.6f kg/s (closed form %.6f), residence %.3f s\n", ss.mass_flow_kg_s, q_exact,
              ss.mean_residence_time_s);
}

TEST(CompartmentModel, MassIsConservedToRoundOff) {
  // Start-up of an empty screw with every option on and two speed steps.
  SpeedSchedule schedule;
  schedule.start_times_s = {0.0, 8.0, 16.0};
  schedule.speeds_rpm = {100.0, 140.0, 60.0};
  SimulationOptions o;
  o.end_time_s = 25.0;
  o.output_interval_s = 0.25;
  const Trajectory tr = simulate(everything_on(), schedule, o);
  const CompartmentModel model(everything_on(), schedule);
  double worst = 0;
  for (std::size_t k = 0; k < tr.time_s.size(); ++k) {
    const double defect = std::abs(model.mass_balance_defect_kg(tr.states[k]));
    worst = std::max(worst, defect / std::max(1.0, tr.inserted_kg[k]));
  }
  std::printf("worst relative mass-balance defect %.3g over %zu outputs\n", worst, tr.time_s.size());
  // BDF + Newton preserve linear invariants exactly; what remains is summation round-off, ~1e-16 per operation
  // accumulated over ~1e3 steps.
  EXPECT_LT(worst, 1e-12);
  EXPECT_GT(tr.discharged_kg.back(), 1.0);  // something was actually conveyed
}

using auger::test::erlang_cdf;

TEST(CompartmentModel, StartUpOfConveyingSectionIsTanksInSeries) {
  // Linear model without back-flow: with the feed cells at their steady holdup and the conveying section empty, the
  // feed section delivers the constant flux Q into N - Nf equal tanks (rate r_f each), so
  // F_out(t) = Q P(N - Nf, r_f t) (Erlang CDF) with mean residence time (N - Nf) / r_f.
  ReducedModelParameters p;
  const double rpm = 100.0;
  const SteadyState ss = solve_steady_state(p, rpm);
  const CompartmentModel model(p, SpeedSchedule::constant(rpm));
  Eigen::VectorXd y0 = model.empty_state();
  for (Eigen::Index i = 0; i < model.feed_cell_count(); ++i) y0[1 + i] = ss.cell_holdup_kg[i];
  SimulationOptions o;
  o.end_time_s = 20.0;
  o.output_interval_s = 0.05;
  o.initial_state = y0;
  o.integrator.relative_tolerance = 1e-10;
  o.integrator.absolute_tolerance = 1e-14;
  const Trajectory tr = simulate(p, SpeedSchedule::constant(rpm), o);
  const int tanks = static_cast<int>(model.cell_count() - model.feed_cell_count());
  const double rf = p.volumetric_efficiency * auger::units::rpm_to_rev_s(rpm) * p.cells_per_pitch;
  double worst = 0, lag_integral = 0;
  for (std::size_t k = 0; k < tr.time_s.size(); ++k) {
    const double expected = ss.mass_flow_kg_s * erlang_cdf(tanks, rf * tr.time_s[k]);
    worst = std::max(worst, std::abs(tr.outflow_kg_s[k] - expected));
    if (k > 0) {  // trapezoid of 1 - F/Q: the mean residence time of the tanks
      const double dt = tr.time_s[k] - tr.time_s[k - 1];
      lag_integral += 0.5 * dt * (2 - (tr.outflow_kg_s[k] + tr.outflow_kg_s[k - 1]) / ss.mass_flow_kg_s);
    }
  }
  // Error bounded by the tolerance 1e-10 times the largest state over the run (accumulated): 1e-7 of Q is ample.
  EXPECT_LT(worst, 1e-7 * ss.mass_flow_kg_s);
  // Trapezoid with dt = 0.05 s on a smooth curve: O(dt^2 F'') ~ 1e-3 s; the tail beyond 20 s is ~1e-8 s.
  EXPECT_NEAR(lag_integral, tanks / rf, 2e-3);
  std::printf("tanks-in-series: %d tanks, mean residence %.4f s (theory %.4f s), max |F - F_theory| %.2g kg/s\n", tanks,
              lag_integral, tanks / rf, worst);
}

TEST(CompartmentModel, StartUpReachesPredictedSteadyStateAndIsDetected) {
  const ReducedModelParameters p = everything_on();
  const double rpm = 100.0;
  SimulationOptions o;
  o.end_time_s = 120.0;
  o.output_interval_s = 0.5;
  o.stop_at_steady_state = true;
  o.steady_state_relative_rate = 1e-4;
  const Trajectory tr = simulate(p, SpeedSchedule::constant(rpm), o);
  ASSERT_EQ(tr.steady_state_time_s.size(), 1u);
  const double t_ss = tr.steady_state_time_s[0];
  ASSERT_FALSE(std::isnan(t_ss)) << "steady state not detected";
  const SteadyState ss = solve_steady_state(p, rpm);
  EXPECT_GT(t_ss, ss.mean_residence_time_s);  // cannot be steady before the screw has been filled once
  EXPECT_LT(tr.time_s.back(), o.end_time_s);  // stopped at steady state
  // At detection sum|dm/dt| <= 1e-4 F: the remaining transient is a few e-folds of the slowest mode, well
  // within 1 % of the steady flow.
  EXPECT_NEAR(tr.outflow_kg_s.back(), ss.mass_flow_kg_s, 1e-2 * ss.mass_flow_kg_s);
  std::printf("steady state detected at %.2f s (mean residence %.2f s), F = %.5f vs %.5f kg/s\n", t_ss,
              ss.mean_residence_time_s, tr.outflow_kg_s.back(), ss.mass_flow_kg_s);
}

TEST(CompartmentModel, NonlinearSteadyStateAgreesWithLongTransient) {
  const ReducedModelParameters p = everything_on();
  for (const double rpm : {60.0, 140.0}) {
    SimulationOptions o;
    o.end_time_s = 200.0;
    o.output_interval_s = 10.0;
    o.integrator.relative_tolerance = 1e-10;
    o.integrator.absolute_tolerance = 1e-14;
    const Trajectory tr = simulate(p, SpeedSchedule::constant(rpm), o);
    const SteadyState ss = solve_steady_state(p, rpm);
    // After ~50 residence times the transient is gone; the difference is the integration tolerance.
    EXPECT_NEAR(tr.outflow_kg_s.back(), ss.mass_flow_kg_s, 1e-7 * ss.mass_flow_kg_s) << rpm;
    EXPECT_NEAR(tr.holdup_kg.back(), ss.total_holdup_kg, 1e-7 * ss.total_holdup_kg) << rpm;
  }
}

TEST(CompartmentModel, SpeedStepsReachEachSegmentsSteadyState) {
  ReducedModelParameters p;
  p.backflow_coefficient = 0.05;
  SpeedSchedule schedule;
  schedule.start_times_s = {0.0, 40.0};
  schedule.speeds_rpm = {100.0, 140.0};
  SimulationOptions o;
  o.end_time_s = 80.0;
  o.output_interval_s = 0.5;
  const Trajectory tr = simulate(p, schedule, o);
  ASSERT_EQ(tr.steady_state_time_s.size(), 2u);
  EXPECT_GT(tr.steady_state_time_s[0], 0.0);
  EXPECT_GT(tr.steady_state_time_s[1], 40.0);
  EXPECT_LT(tr.steady_state_time_s[1], 80.0);
  // Just before the step: steady at 100 r/min; at the end: steady at 140 r/min.
  std::size_t before = 0;
  while (tr.time_s[before + 1] <= 40.0 - 1e-9) ++before;
  EXPECT_NEAR(tr.outflow_kg_s[before], predict_steady_mass_flow(p, 100.0), 1e-5);
  EXPECT_NEAR(tr.outflow_kg_s.back(), predict_steady_mass_flow(p, 140.0), 1e-5);
  EXPECT_DOUBLE_EQ(tr.speed_rpm.back(), 140.0);
}

TEST(CompartmentModel, UserEventsAreLocatedByTheRootFinder) {
  const ReducedModelParameters p;
  const CompartmentModel model(p, SpeedSchedule::constant(100));
  const Eigen::Index discharged = model.discharged_index();
  const double q = predict_steady_mass_flow(p, 100);
  SimulationOptions o;
  o.end_time_s = 30.0;
  o.output_interval_s = 1.0;
  o.events = {{"discharged 5 kg", [discharged](double, const ConstVectorRef& y) { return y[discharged] - 5.0; }, +1},
              {"outflow at 90 %", [&model, q](double t, const ConstVectorRef& y) { return model.outflow_kg_s(t, y) - 0.9 * q; },
               +1}};
  const Trajectory tr = simulate(p, SpeedSchedule::constant(100), o);
  ASSERT_EQ(tr.events.size(), 2u);
  EXPECT_EQ(tr.events[0].name, "outflow at 90 %");  // time order: the flow is up long before 5 kg are out
  EXPECT_EQ(tr.events[1].name, "discharged 5 kg");
  for (std::size_t k = 0; k < tr.time_s.size(); ++k) {
    if (tr.time_s[k] == tr.events[1].time_s) {
      EXPECT_NEAR(tr.discharged_kg[k], 5.0, 1e-6);  // root located to the integration tolerance
    }
    if (tr.time_s[k] == tr.events[0].time_s) {
      EXPECT_NEAR(tr.outflow_kg_s[k], 0.9 * q, 1e-6);
    }
  }
  // After the flow is steady, 5 kg take 5 / Q seconds more than the holdup lag: a loose consistency check.
  EXPECT_GT(tr.events[1].time_s, 5.0 / q);
}

TEST(CompartmentModel, DefaultParametersGiveTheStudysFlowAt100Rpm) {
  // Defaults are hand-set: eta0 phi_max = 0.933 = 0.805 / 0.8625 (the study's measured flow over full-fill capacity).
  const ReducedModelParameters p;
  EXPECT_NEAR(full_fill_capacity_kg_s(p, 100.0), 0.8625, 5e-5);  // rounding of the study's 0.8625
  EXPECT_NEAR(predict_steady_mass_flow(p, 100.0), 0.805, 0.001);
}

TEST(CompartmentModel, RejectsUnusableParameters) {
  ReducedModelParameters p;
  p.max_fill = 0;
  EXPECT_THROW(CompartmentModel(p, SpeedSchedule::constant(100)), auger::InputError);
  p = {};
  p.geometry.flight_diameter_m = 0.2;  // larger than the tube
  EXPECT_THROW(validate(p), auger::InputError);
  SpeedSchedule bad;
  bad.start_times_s = {0.0, 0.0};
  bad.speeds_rpm = {100.0, 120.0};
  EXPECT_THROW(bad.validate(), auger::InputError);
  EXPECT_THROW(solve_steady_state({}, 0.0), auger::InputError);
}

TEST(CompartmentModel, EfficiencySpeedSlopeIsAdditiveAndGuarded) {
  ReducedModelParameters p;
  p.fill_efficiency_slope = 0.0;
  p.efficiency_speed_slope = -0.1;
  p.reference_speed_rpm = 100.0;
  const CompartmentModel model(p, SpeedSchedule::constant(150));
  // eta0(150) = 0.933 - 0.1 * 0.5: the forward rate is eta0(n) n k.
  EXPECT_NEAR(model.rates_at(150).forward_rate_per_s, (0.933 - 0.05) * 2.5, 1e-14);
  EXPECT_NEAR(model.rates_at(100).forward_rate_per_s, 0.933 * 100.0 / 60.0, 1e-14);
  p.efficiency_speed_slope = -1.0;  // eta0(n) <= 0 above 193 r/min
  EXPECT_THROW(solve_steady_state(p, 200.0), auger::InputError);
  EXPECT_NO_THROW(solve_steady_state(p, 150.0));
}

TEST(Roberts, EfficiencyFollowsHelixAngle) {
  // tan(alpha) = p / (2 pi r); at lambda = 45 deg, eta = 1 / (1 + tan alpha).
  const double p = 0.1, r = 0.06;
  const double tan_alpha = p / (2 * auger::units::pi * r);
  EXPECT_NEAR(roberts_volumetric_efficiency(p, r, auger::units::pi / 4), 1 / (1 + tan_alpha), 1e-15);
  // lambda = alpha gives eta = 1/2 exactly.
  EXPECT_NEAR(roberts_volumetric_efficiency(p, r, std::atan(tan_alpha)), 0.5, 1e-15);
  EXPECT_THROW(roberts_volumetric_efficiency(p, r, 2.0), auger::InputError);
}

}  // namespace
