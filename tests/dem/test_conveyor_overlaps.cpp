// conveyor_overlaps: the overlap statistic of the run record (docs/conveyor.md, "mean_overlap_ratio"). The tube is a
// two-sided shell: a sphere overlaps it by r − |ρ − R| (ρ its distance from the axis), from inside or from outside;
// spheres in the hopper above the tube (ρ ≫ R) do not touch it.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "auger/dem/conveyor.hpp"
#include "auger/dem/conveyor_walls.hpp"
#include "auger/dem/helicoid.hpp"
#include "auger/dem/particles.hpp"

using namespace auger::dem;

TEST(ConveyorOverlaps, TubeShellCountsOnlySpheresTouchingIt) {
  HelicoidGeometry g;  // study cross-section; the screw stops at x = 0.1 m, the spheres sit at x = 0.2 m
  g.flight_start_m = 0.0;
  g.flight_end_m = 0.1;
  g.shaft_start_m = 0.0;
  g.shaft_end_m = 0.1;
  const HelicoidScrew screw(g, 100.0);
  const double tube_radius = 0.065, r = 0.002;
  ParticleArrays p;
  // Inside, 1.5 mm into the wall (δ/r = 0.75); outside, 1 mm into it (δ/r = 0.5); in the hopper 25 mm above the
  // tube (no contact; the former one-sided formula ρ + r − R counted δ/r = 13.5); mid-tube, free.
  p.push_back({0.2, 0.0, tube_radius - r + 0.0015}, {}, {}, r, 1000.0, 0, 0);
  p.push_back({0.2, tube_radius + r - 0.001, 0.0}, {}, {}, r, 1000.0, 0, 1);
  p.push_back({0.2, 0.0, 0.09}, {}, {}, r, 1000.0, 0, 2);
  p.push_back({0.2, 0.0, -0.03}, {}, {}, r, 1000.0, 0, 3);
  const std::vector<unsigned char> active(4, 1);
  const OverlapStatistics s = conveyor_overlaps(p, active, screw, tube_radius, 0.0, 0.3, 0.0);
  EXPECT_EQ(s.contacts, 2u);
  EXPECT_NEAR(s.max_ratio, 0.75, 1e-9);
  EXPECT_NEAR(s.mean_ratio, 0.625, 1e-9);
  // Outside the tube's axial extent nothing touches it.
  const OverlapStatistics beyond = conveyor_overlaps(p, active, screw, tube_radius, 0.0, 0.15, 0.0);
  EXPECT_EQ(beyond.contacts, 0u);
}

TEST(ConveyorOverlaps, SpheresPassingThroughTheInletWindowTouchNoTube) {
  // The full conveyor's tube has a window under the hopper (no surface there). A sphere crossing ρ = R inside the
  // window touches nothing; the radius formula alone counted it as δ/r ≈ 1 (seen in study_full: max 0.99999).
  // The same sphere beyond the window's axial end, and one beside the window's angle, do touch the shell.
  HelicoidGeometry g;
  g.flight_start_m = 0.0;
  g.flight_end_m = 0.05;
  g.shaft_start_m = 0.0;
  g.shaft_end_m = 0.05;
  const HelicoidScrew screw(g, 100.0);
  const double R = 0.065, r = 0.002, half_angle = std::asin(0.04 / R);  // a 0.08 m wide window on top (+z)
  ShellCylinderWall tube(Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 0, 1}, R, 0.0, 0.3, 0);
  tube.set_window(0.0, 0.1, half_angle);
  ParticleArrays p;
  p.push_back({0.07, 0.0, R}, {}, {}, r, 1000.0, 0, 0);         // in the window, centre on the cylinder ρ = R
  p.push_back({0.2, 0.0, R - 0.0005}, {}, {}, r, 1000.0, 0, 1);  // past the window: 1.5 mm into the shell
  p.push_back({0.07, -R + 0.001, 0.0}, {}, {}, r, 1000.0, 0, 2);  // in the window's x range, on the side: 1 mm in
  const std::vector<unsigned char> active(3, 1);
  const OverlapStatistics with_window = conveyor_overlaps(p, active, screw, R, 0.0, 0.3, 0.0, &tube);
  EXPECT_EQ(with_window.contacts, 2u);
  EXPECT_NEAR(with_window.max_ratio, 0.75, 1e-9);
  EXPECT_NEAR(with_window.mean_ratio, 0.625, 1e-9);
  const OverlapStatistics radius_only = conveyor_overlaps(p, active, screw, R, 0.0, 0.3, 0.0);
  EXPECT_EQ(radius_only.contacts, 3u);
  EXPECT_NEAR(radius_only.max_ratio, 1.0, 1e-9);  // what the record showed before the fix
}
