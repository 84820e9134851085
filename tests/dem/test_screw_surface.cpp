// The exported screw and tube surfaces: every vertex on the analytic surface (HelicoidScrew's exact distance),
// every triangle within the chord tolerance of it (centroid and edge midpoints), every normal pointing out of
// the solid its part belongs to; the tube's window left open; bad tolerances refused.
#include <gtest/gtest.h>

#include <cmath>

#include "auger/core/error.hpp"
#include "auger/dem/screw_surface.hpp"

namespace auger::dem {
namespace {

HelicoidGeometry three_pitches(Handedness hand, int starts) {
  HelicoidGeometry g = HelicoidGeometry::study_conveyor();
  g.handedness = hand;
  g.starts = starts;
  g.flight_start_m = 0.0;
  g.flight_end_m = 0.3;
  g.shaft_start_m = -0.01;
  g.shaft_end_m = 0.31;
  return g;
}

Vec3 triangle_normal(const TriangleMesh& m, std::size_t t) {
  const auto& tri = m.triangles[t];
  const Vec3 n = cross(m.vertices[tri[1]] - m.vertices[tri[0]], m.vertices[tri[2]] - m.vertices[tri[0]]);
  return n / norm(n);
}

// Signed distance of q to the solid that triangle part `part` belongs to (0: shaft, 1 + k: flight of start k,
// its root band glued to the shaft).
double part_distance(const HelicoidScrew& s, int part, const Vec3& q) {
  return part == 0 ? s.closest_point_shaft(q).signed_distance
                   : s.closest_point_flight_start(q, part - 1, /*root_exposed=*/false).signed_distance;
}

void check_screw(const HelicoidScrew& screw, double tol) {
  const TriangleMesh m = triangulate_screw(screw, tol);
  ASSERT_EQ(m.triangles.size(), m.triangle_part.size());
  ASSERT_GT(m.triangles.size(), 1000u);
  double worst = 0.0, worst_vertex = 0.0;
  std::size_t outward = 0;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& tri = m.triangles[t];
    const Vec3 a = m.vertices[tri[0]], b = m.vertices[tri[1]], c = m.vertices[tri[2]];
    const int part = m.triangle_part[t];
    for (const Vec3& v : {a, b, c}) worst_vertex = std::max(worst_vertex, std::abs(part_distance(screw, part, v)));
    for (const Vec3& q : {(a + b + c) / 3.0, 0.5 * (a + b), 0.5 * (b + c), 0.5 * (c + a)}) {
      worst = std::max(worst, std::abs(part_distance(screw, part, q)));
    }
    // Out of the part's solid: a step of 3 tolerances along the normal leaves it, one against it enters
    // (the flight's normal thickness, >= 2.2 mm, and the shaft's radius are much larger).
    const Vec3 centroid = (a + b + c) / 3.0, n = triangle_normal(m, t);
    const bool out = part_distance(screw, part, centroid + 3.0 * tol * n) > 0.0;
    const bool in = part_distance(screw, part, centroid - 3.0 * tol * n) < 0.0;
    EXPECT_TRUE(out && in) << "triangle " << t << " of part " << part << " points into its solid";
    outward += out && in ? 1 : 0;
  }
  EXPECT_EQ(outward, m.triangles.size());
  EXPECT_LT(worst_vertex, 1e-12);  // on the surface to round-off
  EXPECT_LE(worst, tol);
  EXPECT_GT(worst, 0.2 * tol);  // the resolution follows the tolerance (not needlessly fine)
}

TEST(ScrewSurface, VerticesOnTheSurfaceTrianglesWithinTheToleranceNormalsOutward) {
  for (const Handedness hand : {Handedness::Right, Handedness::Left}) {
    for (const int starts : {1, 2}) {
      HelicoidScrew screw(three_pitches(hand, starts), 100.0);
      screw.set_angle(0.7);
      SCOPED_TRACE(std::string(hand == Handedness::Right ? "right" : "left") + ", starts " + std::to_string(starts));
      check_screw(screw, 2e-4);
    }
  }
}

TEST(ScrewSurface, AFinerToleranceGivesMoreTrianglesAndStaysWithinIt) {
  HelicoidScrew screw(three_pitches(Handedness::Right, 1), -100.0);
  const std::size_t coarse = triangulate_screw(screw, 4e-4).triangles.size();
  const std::size_t fine = triangulate_screw(screw, 1e-4).triangles.size();
  EXPECT_GT(fine, 3 * coarse);
  check_screw(screw, 1e-4);
}

double area(const TriangleMesh& m, int part) {
  double a = 0.0;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    if (m.triangle_part[t] != part) continue;
    const auto& tri = m.triangles[t];
    a += 0.5 * norm(cross(m.vertices[tri[1]] - m.vertices[tri[0]], m.vertices[tri[2]] - m.vertices[tri[0]]));
  }
  return a;
}

TEST(ScrewSurface, PeriodicGridRepeatsEveryPeriod) {
  // With a period the grid repeats along the axis: the triangles kept by centroid in [0, L) and in [L, 2L) are
  // the same surface shifted by L (count and area per part; a grid not aligned to the period fails this), and
  // their area matches the analytic helicoid face area of one lead on both faces.
  HelicoidGeometry g = three_pitches(Handedness::Right, 1);
  g.flight_start_m = -0.112;
  g.flight_end_m = 0.412;
  g.shaft_start_m = g.flight_start_m;
  g.shaft_end_m = g.flight_end_m;
  g.shaft_end_caps = false;
  HelicoidScrew screw(g, -100.0);
  screw.set_angle(-3.77);
  const double period = 0.1;
  const TriangleMesh full = triangulate_screw(screw, 2e-4, period);
  const TriangleMesh first = keep_one_period(full, {0, 0, 0}, {1, 0, 0}, period);
  const TriangleMesh second = keep_one_period(full, {period, 0, 0}, {1, 0, 0}, period);
  EXPECT_EQ(first.triangles.size(), second.triangles.size());
  for (const int part : {0, 1}) EXPECT_NEAR(area(first, part), area(second, part), 1e-12) << "part " << part;
  // Helicoid faces over one turn: 2 × 2π ∫ sqrt(r² + b²) dr from r_s to r_o (b = p/2π); the rim band between
  // two helices t apart on the cylinder r_o: 2π r_o t. The chords lose a little (< 0.5 %).
  const double pi = 3.14159265358979323846, b = 0.1 / (2.0 * pi), rs = 0.0175, ro = 0.06;
  auto prim = [&](double r) {
    return 0.5 * (r * std::sqrt(r * r + b * b) + b * b * std::log(r + std::sqrt(r * r + b * b)));
  };
  const double exact = 2.0 * 2.0 * pi * (prim(ro) - prim(rs)) + 2.0 * pi * ro * 0.003;
  EXPECT_NEAR(area(first, 1), exact, 0.005 * exact);
  for (std::size_t t = 0; t < first.triangles.size(); ++t) {
    const auto& tri = first.triangles[t];
    const double x = (first.vertices[tri[0]].x + first.vertices[tri[1]].x + first.vertices[tri[2]].x) / 3.0;
    EXPECT_GE(x, 0.0);
    EXPECT_LT(x, period);
  }
  EXPECT_THROW(keep_one_period(full, {0, 0, 0}, {1, 0, 0}, 0.0), InputError);
}

TEST(ScrewSurface, TubeInnerSurfaceWithItsWindowOpen) {
  TubeSurface t;
  t.radius_m = 0.065;
  t.axial_min_m = 0.0;
  t.axial_max_m = 1.0;
  t.half_window_rad = 0.6;
  t.window_min_m = 0.0;
  t.window_max_m = 0.5;
  const double tol = 1e-4;
  const TriangleMesh m = triangulate_tube(t, tol);
  for (const Vec3& v : m.vertices) EXPECT_NEAR(std::hypot(v.y, v.z), 0.065, 1e-15);
  for (std::size_t k = 0; k < m.triangles.size(); ++k) {
    const auto& tri = m.triangles[k];
    const Vec3 c = (m.vertices[tri[0]] + m.vertices[tri[1]] + m.vertices[tri[2]]) / 3.0;
    const double r = std::hypot(c.y, c.z);
    EXPECT_LE(r, 0.065);
    EXPECT_GE(r, 0.065 - tol);
    const Vec3 radial{0.0, c.y / r, c.z / r};
    EXPECT_LT(dot(triangle_normal(m, k), radial), -0.99) << "tube normals point to the axis";
    // Nothing inside the window (angle from +z below 0.6 rad over x in [0, 0.5]).
    const bool in_window = c.x < 0.5 && std::abs(std::atan2(c.y, c.z)) < 0.6;
    EXPECT_FALSE(in_window) << c.x << " " << c.y << " " << c.z;
  }
  // Closed where there is no window: the angles of the centroids beyond x = 0.5 reach the top.
  bool top = false;
  for (const auto& tri : m.triangles) {
    const Vec3 c = (m.vertices[tri[0]] + m.vertices[tri[1]] + m.vertices[tri[2]]) / 3.0;
    top = top || (c.x > 0.5 && std::abs(std::atan2(c.y, c.z)) < 0.1);
  }
  EXPECT_TRUE(top);
}

TEST(ScrewSurface, BadTolerancesAreInputErrors) {
  HelicoidScrew screw(three_pitches(Handedness::Right, 1), 100.0);
  EXPECT_THROW(triangulate_screw(screw, 0.0), InputError);
  EXPECT_THROW(triangulate_screw(screw, -1e-4), InputError);
  EXPECT_THROW(triangulate_screw(screw, std::nan("")), InputError);
  EXPECT_THROW(triangulate_screw(screw, 1e-9), InputError);  // billions of triangles
  TubeSurface t;
  EXPECT_THROW(triangulate_tube(t, 0.0), InputError);
  t.axial_max_m = t.axial_min_m;
  EXPECT_THROW(triangulate_tube(t, 1e-4), InputError);
}

}  // namespace
}  // namespace auger::dem
