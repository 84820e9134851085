// Validation of the reduced model against (1) the reference study's conveyor figures (section 3.2.1: pitch 0.1 m,
// shaft 0.035 m, flight OD 0.12 m, tube ID 0.13 m, bulk density 500.13 kg/m^3, 0.805 kg/s at 100 r/min) as
// recomputed in the project's shared notes (../shared/notes/physics-and-statistics.md, beside the repository), and (2)
// the continuum limit of the compartment chain: the upwind finite-volume scheme must converge, at first order, to the
// closed-form solution of the 1-D transport equation with first-order intake.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "auger/core/math.hpp"
#include "auger/core/units.hpp"
#include "auger/reduced/compartment_model.hpp"
#include "auger/reduced/steady_state.hpp"

namespace {

using namespace auger::reduced;

TEST(ReferenceConveyor, FlightAreaAndFullFillCapacity) {
  const ReducedModelParameters p;
  // A = pi/4 (0.12^2 - 0.035^2) = 0.010348 m^2; rho_b A p n = 0.8625 kg/s at 100 r/min (crib sheet, 4 digits).
  EXPECT_NEAR(p.geometry.flight_area_m2(), 0.010348, 5e-7);
  EXPECT_NEAR(full_fill_capacity_kg_s(p, 100.0), 0.8625, 5e-5);
  // The measured 0.805 kg/s is efficiency x fill = 0.933 of it (3 digits).
  EXPECT_NEAR(0.805 / full_fill_capacity_kg_s(p, 100.0), 0.933, 5e-4);
  // Clearance annulus pi/4 (0.13^2 - 0.12^2) is 19 % of the flight annulus (crib sheet, 2 digits).
  EXPECT_NEAR(p.geometry.clearance_area_m2() / p.geometry.flight_area_m2(), 0.19, 5e-3);
}

TEST(ReferenceConveyor, FroudeNumberCrossesOneNear122Rpm) {
  const ScrewGeometry g;
  // omega^2 R / g with R = 0.06 m: 0.24, 0.67, 1.51 at 60, 100, 150 r/min (crib sheet, 2 digits).
  EXPECT_NEAR(froude_number(g, 60.0), 0.24, 5e-3);
  EXPECT_NEAR(froude_number(g, 100.0), 0.67, 5e-3);
  EXPECT_NEAR(froude_number(g, 150.0), 1.51, 5e-3);
  const double critical = auger::brent_root([&](double rpm) { return froude_number(g, rpm) - 1.0; }, 60.0, 150.0);
  EXPECT_NEAR(critical, 122.0, 0.5);
}

TEST(ReferenceConveyor, DefaultModelReproducesMeasuredFlowAt100Rpm) {
  EXPECT_NEAR(predict_steady_mass_flow({}, 100.0), 0.805, 0.805e-3);  // hand-set default: 0.1 %
}

TEST(ReferenceConveyor, CentrifugalRollOffGivesAThroughputMaximumAboveCriticalFroude) {
  // Measured trend in comparable rigs (Zareiforoush et al. 2010, via the crib sheet): throughput rises with speed to
  // a maximum, then falls. The linear model rises monotonically; the roll-off extension must bend it over, with the
  // maximum above the critical speed (Fr = 1 at ~122 r/min).
  ReducedModelParameters p;
  p.centrifugal_roll_off = {true, 1.0, 4.0};
  double best_rpm = 0, best_flow = 0;
  for (double rpm = 60; rpm <= 250; rpm += 2) {
    const double q = predict_steady_mass_flow(p, rpm);
    if (q > best_flow) best_flow = q, best_rpm = rpm;
  }
  std::printf("roll-off (Fr_c 1, strength 4): maximum %.3f kg/s at %.0f r/min\n", best_flow, best_rpm);
  EXPECT_GT(best_rpm, 122.0);
  EXPECT_LT(best_rpm, 250.0);
  EXPECT_LT(predict_steady_mass_flow(p, 250.0), best_flow);
  // Below the critical Froude number the option changes nothing.
  EXPECT_DOUBLE_EQ(predict_steady_mass_flow(p, 100.0), predict_steady_mass_flow({}, 100.0));
}

TEST(ContinuumLimit, FeedSectionConvergesAtFirstOrderToTheTransportEquation) {
  // Continuum model of the feed section: v dphi/dx = (phi_max - phi) / tau_in with v = eta0 p n, phi(0) = 0, so
  // phi(L_f) = phi_max (1 - exp(-L_f / (v tau_in))) and Q = rho_b A v phi(L_f). The k-cells-per-pitch chain is its
  // upwind finite-volume discretisation: Q_k -> Q with error O(dx).
  ReducedModelParameters p;
  p.intake_time_constant_s = 2.0;  // slow intake: L_f / (v tau) = 1.6, the feed profile matters
  const double rpm = 100.0;
  const double v = p.volumetric_efficiency * p.geometry.pitch_m * auger::units::rpm_to_rev_s(rpm);
  const double q_continuum = p.bulk_density_kg_m3 * p.geometry.flight_area_m2() * v * p.max_fill *
                             (1 - std::exp(-p.geometry.feed_length_m / (v * p.intake_time_constant_s)));
  std::vector<double> dx, err;
  for (int k : {2, 4, 8, 16, 32}) {
    p.cells_per_pitch = k;
    const double q = predict_steady_mass_flow(p, rpm);
    dx.push_back(p.geometry.pitch_m / k);
    err.push_back(std::abs(q - q_continuum));
    std::printf("k = %2d: Q = %.6f kg/s, continuum %.6f, error %.3g\n", k, q, q_continuum, err.back());
  }
  double order_sum = 0;
  for (std::size_t i = 1; i < dx.size(); ++i) order_sum += std::log(err[i - 1] / err[i]) / std::log(dx[i - 1] / dx[i]);
  const double order = order_sum / static_cast<double>(dx.size() - 1);
  std::printf("measured order %.3f\n", order);
  EXPECT_NEAR(order, 1.0, 0.1);  // upwind scheme: first order
  // Error constant: err ~ 0.04 kg/s / k here (6 % at one cell per pitch); at k = 32 it is 0.2 % of Q.
  EXPECT_LT(err.back(), 2.5e-3 * q_continuum);
}

}  // namespace
