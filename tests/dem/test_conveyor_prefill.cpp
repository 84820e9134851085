// The pre-filled start of the full conveyor: at t = 0 the conveying pitches hold the requested fill ratio (to
// within half a sphere per pitch, the discretisation of the bottom-up lattice fill), no two spheres overlap, no
// sphere touches the screw or the tube, every sphere lies inside the tube or the hopper column, and the feed
// section and the hopper are charged. Bad requests are refused with the key.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "auger/core/error.hpp"
#include "auger/dem/conveyor.hpp"
#include "soft_conveyor.hpp"

using namespace auger::dem;

namespace {

// Soft 5 mm spheres in the study's screw and tube, 0.2 m long with a 0.1 m feed section (as test_conveyor.cpp).
ConveyorCase tiny_full(double prefill) {
  ConveyorCase c = auger::test_conveyor::soft_sphere_conveyor();
  c.name = "tiny_full_prefill";
  c.mode = ConveyorMode::full;
  c.particles.radius_min_m = 0.0045;
  c.screw.flight_start_m = c.screw.shaft_start_m = c.tube_start_m = 0.0;
  c.screw.flight_end_m = c.screw.shaft_end_m = c.tube_end_m = 0.25;  // conveying section 0.15 m: 1.5 pitches
  c.feed_length_m = 0.1;
  c.hopper.width_m = 0.08;
  c.hopper.height_m = 0.08;
  c.hopper.max_per_feed = 60;
  c.hopper.feed_interval_s = 0.05;
  c.prefill_fill_level = prefill;
  c.duration_s = 0.01;
  c.sample_interval_s = 0.01;
  c.output_interval_s = 0.01;
  return c;
}

struct Start {
  ParticleArrays particles;
  std::vector<unsigned char> active;
  ConveyorResult result;
};

Start start_of(const ConveyorCase& c) {
  Start s;
  bool first = true;
  ConveyorObserver obs;
  obs.on_output = [&](const ConveyorFrame& f) {
    if (!first) return;
    first = false;
    s.particles = *f.particles;
    s.active = *f.active_by_id;
  };
  ConveyorRunControl control;
  control.threads = 1;
  s.result = run_conveyor(c, obs, control);
  return s;
}

}  // namespace

TEST(ConveyorPrefill, PlacesNonOverlappingSpheresInsideAtTheRequestedFill) {
  // 10 mm spheres in a 0.13 m tube: the wall layers leave the lattice room for about 0.75 (the error message of
  // the last test reports it); ask for 0.65 (solid fraction 0.39 of the free volume).
  const double fill = 0.65;
  const ConveyorCase c = tiny_full(fill);
  const Start s = start_of(c);
  const ParticleArrays& p = s.particles;
  ASSERT_GT(s.result.prefill_count, 100u);
  // The first frame is taken after the pre-fill and the factory's first top-up (at most max_per_feed more).
  EXPECT_GE(p.size(), s.result.prefill_count);
  EXPECT_LE(p.size(), s.result.prefill_count + c.hopper.max_per_feed);

  // No two spheres overlap (brute force over all pairs, independent of the lattice construction).
  std::size_t overlapping = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      if (norm(p.position_m[i] - p.position_m[j]) < p.radius_m[i] + p.radius_m[j]) ++overlapping;
    }
  }
  EXPECT_EQ(overlapping, 0u);

  // Inside the domain: in the tube (clear of its wall) or in the hopper column over the feed section, within
  // the tube's axial range, and clear of the screw (its exact closest point) and the tube shell.
  const double R = 0.5 * c.tube_inner_diameter_m, w = 0.5 * c.hopper.width_m;
  const HelicoidScrew screw(conveyor_screw_geometry(c), conveyor_signed_speed_rpm(c), 0.0, 1);
  std::size_t outside = 0, touching_screw = 0, in_hopper = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3& x = p.position_m[i];
    const double r = p.radius_m[i], rho = std::hypot(x.y, x.z);
    const bool tube = rho <= R - r && x.x >= c.tube_start_m + r && x.x <= c.tube_end_m - r;
    const bool hopper = x.z > 0.0 && std::abs(x.y) <= w - r && x.x >= c.tube_start_m + r &&
                        x.x <= c.tube_start_m + c.feed_length_m - r;
    if (!tube && !hopper) ++outside;
    if (rho > R + r) ++in_hopper;  // wholly above the tube: in the hopper
    if (screw.closest_point(x).signed_distance < r) ++touching_screw;
  }
  EXPECT_EQ(outside, 0u);
  EXPECT_EQ(touching_screw, 0u);
  // The run's own overlap statistic agrees (spheres and screw; the tube is covered by the domain test above,
  // which also knows the window the statistic ignores).
  const OverlapStatistics o = conveyor_overlaps(p, s.active, screw, 0.0, c.tube_start_m, c.tube_end_m, 0.0);
  EXPECT_EQ(o.contacts, 0u) << "largest overlap " << o.max_ratio << " r";
  EXPECT_GT(in_hopper, 50u) << "the hopper is charged";

  // The requested fill ratio in each conveying pitch (one lead from the end of the feed section; the last bin
  // half a lead) within half a sphere's mass: holdup / (ρ_b · free volume of the bin).
  const double lead = c.screw.pitch_m, x_feed = c.tube_start_m + c.feed_length_m;
  const double free_volume = screw.free_volume_per_pitch_m3();
  const double sphere_max = c.particles.material.density_kg_m3 * 4.0 / 3.0 * std::numbers::pi *
                            std::pow(c.particles.radius_max_m, 3);
  const std::vector<double> bins = axial_holdup_kg(p, {0, 0, 0}, {1, 0, 0}, x_feed, lead, 2, &s.active);
  const double length[2] = {lead, c.tube_end_m - x_feed - lead};
  for (int k = 0; k < 2; ++k) {
    const double capacity = c.bulk_density_kg_m3 * free_volume * length[k] / lead;
    SCOPED_TRACE("pitch " + std::to_string(k));
    EXPECT_NEAR(bins[k] / capacity, fill, 0.5 * sphere_max / capacity + 1e-12);
  }
  const double section = c.bulk_density_kg_m3 * free_volume * (c.tube_end_m - x_feed) / lead;
  EXPECT_NEAR(s.result.prefill_fill_ratio, (bins[0] + bins[1]) / section, 1e-12);
  EXPECT_GT(s.result.prefill_gap_ratio, 0.0);
}

TEST(ConveyorPrefill, BottomUpFillLeavesTheTopOfAHalfFullPitchEmpty) {
  // At fill 0.4 the lowest sites are taken: the centre of mass of the conveying section's spheres lies well
  // below the axis (a settled bed), not at it (a uniformly scattered one would be at z ≈ 0).
  const ConveyorCase c = tiny_full(0.4);
  const Start s = start_of(c);
  double mz = 0.0, m = 0.0;
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    if (s.particles.position_m[i].x < c.tube_start_m + c.feed_length_m) continue;
    mz += s.particles.mass_kg[i] * s.particles.position_m[i].z;
    m += s.particles.mass_kg[i];
  }
  ASSERT_GT(m, 0.0);
  EXPECT_LT(mz / m, -0.2 * 0.5 * c.tube_inner_diameter_m);
}

TEST(ConveyorPrefill, FillsThatCannotBePlacedOrDoNotApplyAreRefusedWithTheKey) {
  // Above what the densest lattice holds (solid fraction 0.72 at most; ρ_p/ρ_b = 1.67 → fill 1.2 at the very
  // most, less with the wall layers).
  ConveyorCase c = tiny_full(1.9);
  try {
    run_conveyor(c);
    FAIL() << "expected InputError";
  } catch (const auger::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("prefill.fill_level"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("at most"), std::string::npos) << e.what();
  }
  c.prefill_fill_level = 2.5;  // outside the range
  EXPECT_THROW(run_conveyor(c), auger::InputError);
  c.prefill_fill_level = -0.1;
  EXPECT_THROW(run_conveyor(c), auger::InputError);
  // The periodic slice has its own fill.
  c = tiny_full(0.5);
  c.mode = ConveyorMode::periodic;
  try {
    run_conveyor(c);
    FAIL() << "expected InputError";
  } catch (const auger::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("prefill.fill_level"), std::string::npos) << e.what();
  }
}
