// The conveyor driver on tiny cases: a periodic one-pitch slice with a few hundred coarse spheres conveys in the
// direction the screw's hand and sense predict, below the full-fill plug-flow bound, with a torque that opposes
// the rotation; a short full conveyor keeps inserted = in system + discharged at every output step.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "auger/core/error.hpp"
#include "auger/dem/conveyor.hpp"
#include "soft_conveyor.hpp"

using namespace auger::dem;

namespace {

// Coarse, soft spheres (r = 5 mm, E = 5 MPa) so that a slice runs in seconds; the study screw and tube.
ConveyorCase tiny_periodic(int direction, Handedness hand) {
  ConveyorCase c = auger::test_conveyor::soft_sphere_conveyor();
  c.mode = ConveyorMode::periodic;
  c.screw.handedness = hand;
  c.periodic_pitches = 1;
  c.fill_level = 0.3;
  c.conveying_direction = direction;
  c.duration_s = 0.8;
  c.sample_interval_s = 0.02;
  c.output_interval_s = 0.1;
  c.batches = 5;
  return c;
}

// The slice's spheres and screw as a 0.2 m full conveyor with a 0.1 m feed section under a hopper, empty start.
ConveyorCase tiny_full() {
  ConveyorCase c = tiny_periodic(1, Handedness::Right);
  c.mode = ConveyorMode::full;
  c.screw.flight_start_m = 0.0;
  c.screw.flight_end_m = 0.2;
  c.screw.shaft_start_m = 0.0;
  c.screw.shaft_end_m = 0.2;
  c.tube_start_m = 0.0;
  c.tube_end_m = 0.2;
  c.feed_length_m = 0.1;
  c.hopper.width_m = 0.08;
  c.hopper.height_m = 0.08;
  c.hopper.max_per_feed = 60;
  c.hopper.feed_interval_s = 0.05;
  c.duration_s = 1.2;
  c.output_interval_s = 0.02;
  return c;
}

// run_conveyor refuses the case with an InputError whose message names `key`.
void expect_refused_naming(const ConveyorCase& c, const std::string& key) {
  try {
    run_conveyor(c);
    FAIL() << "expected InputError naming " << key;
  } catch (const auger::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(Conveyor, PeriodicSliceConveysWhereTheHandAndSensePredict) {
  for (const auto& [direction, hand] : {std::pair{1, Handedness::Right}, std::pair{-1, Handedness::Left}}) {
    const ConveyorCase c = tiny_periodic(direction, hand);
    std::size_t outputs = 0;
    ConveyorObserver obs;
    obs.on_output = [&](const ConveyorFrame& f) {
      ++outputs;
      ASSERT_NE(f.screw, nullptr);
    };
    const ConveyorResult r = run_conveyor(c, obs);
    // The driver reports the sense of the screw from the helicoid helper: it must be the one asked for.
    EXPECT_EQ(r.conveying_direction, direction);
    EXPECT_EQ(HelicoidScrew::signed_speed_rpm(hand, 150.0, direction), r.signed_speed_rpm);
    EXPECT_GT(r.particles_total, 200u);
    EXPECT_NEAR(r.achieved_fill_level, 0.3, 0.02);
    // Material moves along the conveying direction: the mean of the second half of the flow samples is positive
    // (the flow and velocity are reported along the conveying direction) ...
    double late_flow = 0.0, late_velocity = 0.0;
    std::size_t n = 0;
    for (std::size_t k = r.samples.size() / 2; k < r.samples.size(); ++k, ++n) {
      late_flow += r.samples[k].mass_flow_kg_s;
      late_velocity += r.samples[k].axial_velocity_m_s;
    }
    late_flow /= static_cast<double>(n);
    late_velocity /= static_cast<double>(n);
    EXPECT_GT(late_flow, 0.0);
    EXPECT_GT(late_velocity, 0.0);
    // ... and below the plug-flow bound ρ_b A p n of a completely full screw moving without slip. (At 30 % fill it
    // must be below 0.3 times the bound too: the bulk cannot move faster than the flight face advances.)
    EXPECT_LT(late_flow, r.plug_flow_bound_kg_s);
    EXPECT_LT(late_flow, 0.35 * r.plug_flow_bound_kg_s);
    // Closed form for this slice: the spheres (10 mm) cannot pass the 5 mm tip clearance, so the material between
    // the flights is carried one lead per revolution and the mean flow is M·pitch·n/L = M·n for L = one lead.
    // Tolerance: the batch-means CI plus 3 % for the start-up inside the truncated record.
    const double kinematic = r.in_system_mass_kg * c.speed_rpm / 60.0 * c.screw.pitch_m / c.screw.pitch_m;
    EXPECT_NEAR(r.mass_flow_kg_s, kinematic, r.mass_flow_ci_kg_s + 0.03 * kinematic);
    EXPECT_NEAR(r.axial_velocity_m_s.mean, c.screw.pitch_m * c.speed_rpm / 60.0,
                r.axial_velocity_m_s.ci_half_width + 0.03 * c.screw.pitch_m * c.speed_rpm / 60.0);
    // Torque of the particles on the screw opposes the rotation: T_load·ω < 0, the drive delivers power.
    EXPECT_LT(r.load_torque_nm * r.signed_speed_rpm, 0.0);
    EXPECT_GT(r.torque_nm.mean, 0.0);
    EXPECT_GT(r.power_w.mean, 0.0);
    // Closed system: nothing discharged, the balance was checked at every output step.
    EXPECT_EQ(r.ledger.discharged_count(), 0);
    EXPECT_EQ(r.in_system_count, r.ledger.inserted_count());
    EXPECT_GE(r.ledger.checks(), 8u);
    EXPECT_EQ(outputs, r.ledger.checks());
  }
}

TEST(Conveyor, FullConveyorMassBalanceIsExactAtEveryOutputStep) {
  const ConveyorCase c = tiny_full();
  const ConveyorResult r = run_conveyor(c);
  // The ledger threw at any output step where inserted != in system + discharged; here the final state.
  EXPECT_EQ(r.ledger.inserted_count(), r.in_system_count + r.ledger.discharged_count());
  EXPECT_NEAR(r.ledger.inserted_mass_kg(), r.in_system_mass_kg + r.ledger.discharged_mass_kg(),
              1e-12 * r.ledger.inserted_mass_kg());
  EXPECT_GE(r.ledger.checks(), 60u);
  EXPECT_GT(r.ledger.inserted_count(), 100);
  // Something reached the discharge and was removed; residence times are then defined and positive.
  EXPECT_GT(r.ledger.discharged_count(), 0);
  EXPECT_GT(r.residence_time_mean_s, 0.0);
  EXPECT_LT(r.residence_time_mean_s, c.duration_s);
  // Net discharge through the sensor equals the removed mass up to the spheres between sensor and removal plane.
  double sensed = 0.0;
  for (const auto& s : r.samples) sensed += (s.forward_kg_s - s.backward_kg_s) * c.sample_interval_s;
  EXPECT_GE(sensed + 1e-12, r.ledger.discharged_mass_kg() - 1e-9);
}

TEST(Conveyor, FullConveyorRunGoesOnUntilItHasTheSteadyRevolutionsAsked) {
  // An empty start of 2 revolutions cannot leave 3 steady ones after its MSER cut (at most half of the
  // revolutions go, and the fill is still rising): the run must go on, by whole revolutions, until the analysis
  // leaves 3 or the cap of 6 is reached.
  ConveyorCase c = tiny_full();
  const double revolution_s = 60.0 / c.speed_rpm;
  c.duration_s = 2 * revolution_s;
  c.min_steady_revolutions = 3;
  c.max_duration_s = 6 * revolution_s;
  const ConveyorResult r = run_conveyor(c);
  EXPECT_GE(r.extensions, 1u);
  const double revolutions = r.simulated_time_s / revolution_s;
  EXPECT_NEAR(revolutions, std::round(revolutions), r.time_step_s / revolution_s + 1e-9);
  EXPECT_LE(revolutions, 6.0 + 1e-6);
  const double steady = static_cast<double>(r.mass_flow.cycles - r.mass_flow.warmup_cycles);
  EXPECT_TRUE(steady >= 3.0 || revolutions >= 6.0 - 1e-6) << steady << " steady of " << revolutions;
  // The extension decides only when the loop stops: a run planned that long from the start is the same run.
  ConveyorCase planned = c;
  planned.duration_s = std::round(revolutions) * revolution_s;
  planned.min_steady_revolutions = 0.0;
  planned.max_duration_s = 0.0;
  const ConveyorResult p = run_conveyor(planned);
  EXPECT_EQ(p.extensions, 0u);
  ASSERT_EQ(p.samples.size(), r.samples.size());
  EXPECT_EQ(p.mass_flow_kg_s, r.mass_flow_kg_s);
  EXPECT_EQ(p.mass_flow.warmup_cycles, r.mass_flow.warmup_cycles);
}

TEST(Conveyor, BadCasesAreRejectedWithTheKey) {
  ConveyorCase c = tiny_periodic(1, Handedness::Right);
  c.tube_inner_diameter_m = 0.1;
  expect_refused_naming(c, "tube.inner_diameter_m");
  c = tiny_periodic(1, Handedness::Right);
  c.min_steady_revolutions = 4;  // the extension counts the full conveyor's revolutions only
  expect_refused_naming(c, "run.min_steady_revolutions");
  c = tiny_full();
  c.max_duration_s = 0.5 * c.duration_s;
  expect_refused_naming(c, "run.max_duration_s");
  c = tiny_periodic(1, Handedness::Right);
  c.fill_level = 1.6;
  EXPECT_THROW(run_conveyor(c), auger::InputError);
  // Inside the range but beyond what settled random placement packs into the pitch (10 mm spheres, 5 mm
  // clearance): refused with the fill that was reached, not run as a silently emptier slice.
  c = tiny_periodic(1, Handedness::Right);
  c.fill_level = 1.5;
  try {
    run_conveyor(c);
    FAIL() << "expected InputError";
  } catch (const auger::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("periodic.fill_level"), std::string::npos) << what;
    EXPECT_NE(what.find("not reached"), std::string::npos) << what;
    EXPECT_NE(what.find("give a fill of at most"), std::string::npos) << what;
  }
}
