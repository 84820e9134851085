// Closest point, normal, distance and surface velocity of the simple walls.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "auger/dem/conveyor_walls.hpp"
#include "auger/dem/helicoid.hpp"
#include "auger/dem/walls.hpp"

using namespace auger::dem;

TEST(Walls, PlaneDistanceNormalAndMotion) {
  PlaneWall plane({0, 0, 1}, {0, 0, 2}, 0, {0, 0, 0.5});
  std::vector<WallContact> out;
  plane.find_contacts({0.3, 0.2, 1.0005}, 1e-3, 0.0, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].distance, 0.0005, 1e-15);
  EXPECT_EQ(out[0].normal, Vec3(0, 0, 1));
  EXPECT_NEAR(out[0].point.z, 1.0, 1e-15);
  EXPECT_NEAR(out[0].point.x, 0.3, 1e-15);
  out.clear();
  plane.find_contacts({0, 0, 1.0011}, 1e-3, 0.0, out);
  EXPECT_TRUE(out.empty());
  plane.find_contacts({0, 0, 1.0011}, 1e-3, 2e-4, out);  // within the extra range
  EXPECT_EQ(out.size(), 1u);
  out.clear();
  plane.set_time(2.0);  // moved to z = 2
  plane.find_contacts({0, 0, 2.0005}, 1e-3, 0.0, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].distance, 0.0005, 1e-12);
  EXPECT_EQ(out[0].velocity, Vec3(0, 0, 0.5));
}

TEST(Walls, RectangleFaceEdgeAndCorner) {
  RectangleWall blade({0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 0.01, 0.02, 0, {0.1, 0, 0});
  std::vector<WallContact> out;
  blade.find_contacts({0.005, 0.01, -0.0005}, 1e-3, 0.0, out);  // below the face: two-sided
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].distance, 0.0005, 1e-15);
  EXPECT_NEAR(out[0].normal.z, -1.0, 1e-15);
  out.clear();
  // Beyond the +u edge by 0.3 mm and above by 0.4 mm: distance 0.5 mm along (0.6, 0, 0.8).
  blade.find_contacts({0.0103, 0.0, 0.0004}, 1e-3, 0.0, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].distance, 0.0005, 1e-12);
  EXPECT_NEAR(out[0].normal.x, 0.6, 1e-9);
  EXPECT_NEAR(out[0].normal.z, 0.8, 1e-9);
  EXPECT_NEAR(out[0].point.x, 0.01, 1e-15);
  out.clear();
  blade.find_contacts({0.012, 0.0, 0.0}, 1e-3, 0.0, out);  // 2 mm past the edge: no contact
  EXPECT_TRUE(out.empty());
  blade.set_time(0.02);  // centre moved to x = 2 mm
  blade.find_contacts({0.012, 0.0, 0.0}, 1e-3, 0.0, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].distance, 0.0, 1e-12);
}

TEST(Walls, RotatingTubeAndShaft) {
  const double omega = 3.0;
  CylinderWall tube({0, 0, 0}, {0, 0, 1}, 0.05, 0.0, 0.2, true, 0, omega);
  std::vector<WallContact> out;
  tube.find_contacts({0.0, 0.0495, 0.1}, 1e-3, 0.0, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].distance, 0.0005, 1e-12);
  EXPECT_NEAR(out[0].normal.y, -1.0, 1e-15);
  EXPECT_NEAR(out[0].point.y, 0.05, 1e-15);
  // Surface velocity ω ẑ × r at (0, 0.05): (−ω·0.05, 0, 0).
  EXPECT_NEAR(out[0].velocity.x, -omega * 0.05, 1e-15);
  EXPECT_NEAR(out[0].velocity.y, 0.0, 1e-15);
  out.clear();
  tube.find_contacts({0.0, 0.0495, 0.25}, 1e-3, 0.0, out);  // beyond the axial end
  EXPECT_TRUE(out.empty());
  CylinderWall shaft({0, 0, 0}, {0, 0, 1}, 0.01, 0.0, 0.2, false, 0);
  shaft.find_contacts({0.0106, 0.0, 0.1}, 1e-3, 0.0, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].distance, 0.0006, 1e-12);
  EXPECT_NEAR(out[0].normal.x, 1.0, 1e-15);
}

// ------------------------------------------------------------------------------------------------------------
// Annulus, cone and box: closest point against brute-force sampling of the surface. The sampler scans a
// 400 × 400 parameter grid, then zooms 12 times into a 21 × 21 grid around the best sample (each zoom shrinks
// the cell by 5), so the parameter error ends far below 1e-12 of the range: the sampled distance is exact to
// round-off and the 1e-9 m tolerance checks the wall code, not the sampler.
#include <functional>
#include <numbers>
#include <random>

#include "auger/core/error.hpp"

namespace {

struct Sampled {
  double distance = 0.0;
  Vec3 point;
};

Sampled brute_force(const std::function<Vec3(double, double)>& surface, double u0, double u1, double v0, double v1,
                    const Vec3& centre) {
  double best = std::numeric_limits<double>::infinity(), bu = u0, bv = v0;
  auto scan = [&](double a0, double a1, double b0, double b1, int n) {
    double cu = bu, cv = bv;
    for (int i = 0; i <= n; ++i) {
      const double u = a0 + (a1 - a0) * i / n;
      for (int j = 0; j <= n; ++j) {
        const double v = b0 + (b1 - b0) * j / n;
        const double dist = norm(centre - surface(u, v));
        if (dist < best) {
          best = dist;
          cu = u;
          cv = v;
        }
      }
    }
    bu = cu;
    bv = cv;
  };
  const int coarse = 400;
  scan(u0, u1, v0, v1, coarse);
  double hu = 2.0 * (u1 - u0) / coarse, hv = 2.0 * (v1 - v0) / coarse;
  for (int zoom = 0; zoom < 12; ++zoom) {
    scan(std::max(u0, bu - hu), std::min(u1, bu + hu), std::max(v0, bv - hv), std::min(v1, bv + hv), 20);
    hu *= 0.2;
    hv *= 0.2;
  }
  return {best, surface(bu, bv)};
}

void expect_consistent(const WallContact& c, const Vec3& centre) {
  // centre = point + normal · distance, |normal| = 1.
  EXPECT_NEAR(norm(c.normal), 1.0, 1e-12);
  EXPECT_LT(norm(c.point + c.normal * c.distance - centre), 1e-12);
}

}  // namespace

TEST(Walls, AnnulusAgainstBruteForceIncludingRims) {
  const Vec3 centre{0.01, -0.02, 0.03};
  const Vec3 normal = normalized_or_zero(Vec3{0.3, -0.4, 0.87});
  const double inner = 0.004, outer = 0.012;
  AnnulusWall ring(centre, normal, inner, outer, 0);
  const Vec3 e1 = normalized_or_zero(cross(normal, Vec3{1, 0, 0}));
  const Vec3 e2 = cross(normal, e1);
  auto surface = [&](double r, double phi) { return centre + (e1 * std::cos(phi) + e2 * std::sin(phi)) * r; };
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> box(-0.016, 0.016), height(-0.003, 0.003);
  int rim_cases = 0;
  for (int k = 0; k < 40; ++k) {
    const Vec3 c = centre + e1 * box(rng) + e2 * box(rng) + normal * height(rng);
    std::vector<WallContact> out;
    ring.find_contacts(c, 0.05, 0.0, out);
    ASSERT_EQ(out.size(), 1u);
    const Sampled ref = brute_force(surface, inner, outer, 0.0, 2.0 * std::numbers::pi, c);
    EXPECT_NEAR(out[0].distance, ref.distance, 1e-9) << "case " << k;
    EXPECT_LT(norm(out[0].point - ref.point), 1e-7) << "case " << k;
    expect_consistent(out[0], c);
    const double rho = norm((c - centre) - normal * dot(c - centre, normal));
    if (rho < inner || rho > outer) ++rim_cases;
  }
  EXPECT_GT(rim_cases, 5);  // the sample includes points whose closest point is on a rim
  // A disc (inner radius 0): a centre above the middle touches the face.
  AnnulusWall disc({0, 0, 0}, {0, 0, 1}, 0.0, 0.01, 0);
  std::vector<WallContact> out;
  disc.find_contacts({0, 0, 0.0004}, 5e-4, 0.0, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].distance, 4e-4, 1e-15);
  EXPECT_EQ(out[0].normal, Vec3(0, 0, 1));
}

TEST(Walls, AnnulusVelocityIsTranslationPlusOmegaCrossR) {
  const double omega = 4.0;
  const Vec3 v{0.1, 0.0, -0.2};
  AnnulusWall ring({0, 0, 0}, {0, 0, 1}, 0.002, 0.02, 0, v, omega);
  ring.set_time(0.5);  // centre moves to (0.05, 0, −0.1)
  std::vector<WallContact> out;
  ring.find_contacts({0.05 + 0.006, 0.008, -0.1 + 0.0003}, 1e-3, 0.0, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].distance, 3e-4, 1e-12);
  // ω ẑ × r with r = (0.006, 0.008, 0): (−ω·0.008, ω·0.006, 0).
  EXPECT_NEAR(out[0].velocity.x, v.x - omega * 0.008, 1e-12);
  EXPECT_NEAR(out[0].velocity.y, v.y + omega * 0.006, 1e-12);
  EXPECT_NEAR(out[0].velocity.z, v.z, 1e-12);
  EXPECT_EQ(ring.angular_velocity_rad_s(), Vec3(0, 0, omega));
}

TEST(Walls, ConeAgainstBruteForceInsideAndOutside) {
  const double half_angle = 30.0 * std::numbers::pi / 180.0, r_small = 0.005, r_large = 0.02;
  const Vec3 apex_point{0.0, 0.01, -0.02};
  const Vec3 axis = normalized_or_zero(Vec3{0.2, 0.1, 1.0});
  const Vec3 e1 = normalized_or_zero(cross(axis, Vec3{1, 0, 0}));
  const Vec3 e2 = cross(axis, e1);
  const double length = (r_large - r_small) / std::tan(half_angle);
  auto surface = [&](double z, double phi) {
    const double r = r_small + z * std::tan(half_angle);
    return apex_point + axis * z + (e1 * std::cos(phi) + e2 * std::sin(phi)) * r;
  };
  for (bool inside : {true, false}) {
    ConeWall cone(apex_point, axis, half_angle, r_small, r_large, inside, 0);
    EXPECT_NEAR(cone.length_m(), length, 1e-15);
    std::mt19937_64 rng(inside ? 11 : 12);
    std::uniform_real_distribution<double> zs(-0.004, length + 0.004), offs(0.0, 0.004), phis(0.0, 6.28);
    int rim_cases = 0;
    for (int k = 0; k < 40; ++k) {
      // A point off the surface on the particle side by up to 4 mm, axial position beyond both rims too.
      const double z = zs(rng), phi = phis(rng);
      const double r_surface = r_small + z * std::tan(half_angle);
      const double normal_offset = offs(rng) * (inside ? -1.0 : 1.0);  // radial-ish displacement
      const double rho = std::max(1e-4, r_surface + normal_offset * std::cos(half_angle));
      const double zz = z - normal_offset * std::sin(half_angle);
      const Vec3 c = apex_point + axis * zz + (e1 * std::cos(phi) + e2 * std::sin(phi)) * rho;
      std::vector<WallContact> out;
      cone.find_contacts(c, 0.05, 0.0, out);
      ASSERT_EQ(out.size(), 1u) << "case " << k;
      const Sampled ref = brute_force(surface, 0.0, length, 0.0, 2.0 * std::numbers::pi, c);
      EXPECT_NEAR(out[0].distance, ref.distance, 1e-9) << "inside " << inside << " case " << k;
      EXPECT_LT(norm(out[0].point - ref.point), 1e-7) << "case " << k;
      expect_consistent(out[0], c);
      if (zz < 0.0 || zz > length) ++rim_cases;
    }
    EXPECT_GT(rim_cases, 3);
  }
  // Behind the surface, between the rims: negative distance along the surface normal.
  ConeWall hopper({0, 0, 0}, {0, 0, 1}, half_angle, r_small, r_large, true, 0, 2.0);
  const double z = 0.01, r_surface = r_small + z * std::tan(half_angle), behind = 3e-4;
  const Vec3 c{r_surface + behind * std::cos(half_angle), 0.0, z - behind * std::sin(half_angle)};
  std::vector<WallContact> out;
  hopper.find_contacts(c, 1e-3, 0.0, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].distance, -behind, 1e-12);
  EXPECT_NEAR(out[0].normal.x, -std::cos(half_angle), 1e-12);
  EXPECT_NEAR(out[0].normal.z, std::sin(half_angle), 1e-12);
  expect_consistent(out[0], c);
  // Rotation about ẑ: surface velocity ω ẑ × r = (0, ω x, 0) at a point on the +x meridian.
  EXPECT_NEAR(out[0].velocity.x, 0.0, 1e-15);
  EXPECT_NEAR(out[0].velocity.y, 2.0 * out[0].point.x, 1e-15);
  EXPECT_EQ(hopper.angular_velocity_rad_s(), Vec3(0, 0, 2.0));
}

TEST(Walls, BoxContainerFacesAgainstBruteForce) {
  const Vec3 centre{0.01, 0.02, -0.01};
  const Vec3 u = normalized_or_zero(Vec3{1, 1, 0}), v0{-1, 1, 0.3};
  const Vec3 half{0.01, 0.015, 0.02};
  BoxWall box(centre, u, v0, half, true, 0);
  const auto& axes = box.axes();
  EXPECT_NEAR(dot(axes[0], axes[1]), 0.0, 1e-15);
  EXPECT_NEAR(norm(cross(axes[0], axes[1]) - axes[2]), 0.0, 1e-15);
  auto face_surface = [&](int face) {
    const int a = face / 2, b = (a + 1) % 3, c = (a + 2) % 3;
    const double sign = face % 2 == 1 ? 1.0 : -1.0;
    return [=, &axes](double s, double t) {
      return centre + axes[a] * (sign * half[a]) + axes[b] * s + axes[c] * t;
    };
  };
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int k = 0; k < 20; ++k) {
    // Points inside the box, biased towards the corners (each coordinate within 30 % of a face).
    std::array<double, 3> q{};
    for (int a = 0; a < 3; ++a) q[a] = (unit(rng) > 0 ? 1.0 : -1.0) * half[a] * (0.7 + 0.29 * std::abs(unit(rng)));
    const Vec3 c = centre + axes[0] * q[0] + axes[1] * q[1] + axes[2] * q[2];
    std::vector<WallContact> out;
    box.find_contacts(c, 0.0061, 0.0, out);  // reaches the three near faces only (30 % of 0.02 = 6 mm)
    ASSERT_EQ(out.size(), 3u) << "case " << k;
    for (const WallContact& contact : out) {
      const int a = contact.patch / 2, b = (a + 1) % 3, cc = (a + 2) % 3;
      const Sampled ref = brute_force(face_surface(contact.patch), -half[b], half[b], -half[cc], half[cc], c);
      EXPECT_NEAR(contact.distance, ref.distance, 1e-9);
      EXPECT_LT(norm(contact.point - ref.point), 1e-7);
      expect_consistent(contact, c);
    }
    EXPECT_NE(out[0].patch, out[1].patch);
    EXPECT_NE(out[1].patch, out[2].patch);
  }
  // An open-top box (no +w face): a sphere above the rim of the +u wall touches the rim edge.
  BoxWall open({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.01, 0.01, 0.01}, true, 0, 0b011111u);
  std::vector<WallContact> out;
  open.find_contacts({0.0097, 0.0, 0.0104}, 1e-3, 0.0, out);  // 0.3 mm in from the wall, 0.4 mm above the rim
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].patch, 1);
  EXPECT_NEAR(out[0].distance, 5e-4, 1e-12);
  EXPECT_NEAR(out[0].normal.x, -0.6, 1e-9);
  EXPECT_NEAR(out[0].normal.z, 0.8, 1e-9);
}

TEST(Walls, SolidBoxEdgesAndCornersAgainstBruteForce) {
  const Vec3 centre{0, 0, 0}, half{0.01, 0.006, 0.004};
  BoxWall box(centre, {std::cos(0.3), std::sin(0.3), 0}, {-std::sin(0.3), std::cos(0.3), 0}, half, false, 0);
  const auto& axes = box.axes();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int edge_or_corner = 0;
  for (int k = 0; k < 20; ++k) {
    std::array<double, 3> q{};
    int outside_axes = 0;
    for (int a = 0; a < 3; ++a) {
      q[a] = (half[a] + 0.003) * unit(rng);
      if (std::abs(q[a]) > half[a]) ++outside_axes;
    }
    if (outside_axes == 0) continue;  // inside the solid: checked below
    if (outside_axes > 1) ++edge_or_corner;
    const Vec3 c = centre + axes[0] * q[0] + axes[1] * q[1] + axes[2] * q[2];
    std::vector<WallContact> out;
    box.find_contacts(c, 0.05, 0.0, out);
    ASSERT_EQ(out.size(), 1u);
    double best = std::numeric_limits<double>::infinity();
    for (int face = 0; face < 6; ++face) {
      const int a = face / 2, b = (a + 1) % 3, cc = (a + 2) % 3;
      const double sign = face % 2 == 1 ? 1.0 : -1.0;
      auto surface = [&](double s, double t) {
        return centre + axes[a] * (sign * half[a]) + axes[b] * s + axes[cc] * t;
      };
      best = std::min(best, brute_force(surface, -half[b], half[b], -half[cc], half[cc], c).distance);
    }
    EXPECT_NEAR(out[0].distance, best, 1e-9) << "case " << k;
    expect_consistent(out[0], c);
  }
  EXPECT_GT(edge_or_corner, 3);
  // Centre inside the solid, nearest face +v: negative distance, outward normal.
  std::vector<WallContact> out;
  const Vec3 c = axes[1] * 0.0055;
  box.find_contacts(c, 1e-3, 0.0, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].distance, -5e-4, 1e-12);
  EXPECT_LT(norm(out[0].normal - axes[1]), 1e-12);
}

TEST(Walls, RotatingBoxAxesAndVelocity) {
  const Vec3 omega{0, 0, 2.0}, v{0.01, 0, 0};
  BoxWall box({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.01, 0.01, 0.01}, true, 0, BoxWall::all_faces, v, omega);
  const double t = 0.25, angle = 2.0 * t;
  box.set_time(t);
  EXPECT_LT(norm(box.centre() - Vec3(0.0025, 0, 0)), 1e-15);
  EXPECT_LT(norm(box.axes()[0] - Vec3(std::cos(angle), std::sin(angle), 0)), 1e-15);
  EXPECT_LT(norm(box.axes()[1] - Vec3(-std::sin(angle), std::cos(angle), 0)), 1e-15);
  // A sphere near the rotated +u face.
  const Vec3 c = box.centre() + box.axes()[0] * 0.0095 + box.axes()[1] * 0.002;
  std::vector<WallContact> out;
  box.find_contacts(c, 1e-3, 0.0, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].patch, 1);
  EXPECT_NEAR(out[0].distance, 5e-4, 1e-12);
  const Vec3 r = out[0].point - box.centre();
  // ω ẑ × r = (−ω r_y, ω r_x, 0) plus the translation.
  EXPECT_NEAR(out[0].velocity.x, v.x - 2.0 * r.y, 1e-15);
  EXPECT_NEAR(out[0].velocity.y, 2.0 * r.x, 1e-15);
  EXPECT_EQ(box.angular_velocity_rad_s(), omega);
}

namespace {

template <typename Make>
void expect_input_error_naming(Make make, const std::string& fragment) {
  try {
    make();
    ADD_FAILURE() << "no InputError for " << fragment;
  } catch (const auger::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(Walls, BadShapeParametersThrowNamingTheValue) {
  expect_input_error_naming([] { AnnulusWall({0, 0, 0}, {0, 0, 1}, -0.001, 0.01, 0); }, "-0.001");
  expect_input_error_naming([] { AnnulusWall({0, 0, 0}, {0, 0, 1}, 0.01, 0.01, 0); }, "0.01");
  expect_input_error_naming([] { AnnulusWall({0, 0, 0}, {0, 0, 0}, 0.0, 0.01, 0); }, "normal");
  expect_input_error_naming([] { ConeWall({0, 0, 0}, {0, 0, 1}, 0.0, 0.0, 0.01, true, 0); }, "half-angle 0");
  expect_input_error_naming([] { ConeWall({0, 0, 0}, {0, 0, 1}, 1.6, 0.0, 0.01, true, 0); }, "1.6");
  expect_input_error_naming([] { ConeWall({0, 0, 0}, {0, 0, 1}, 0.5, -0.002, 0.01, true, 0); }, "-0.002");
  expect_input_error_naming([] { ConeWall({0, 0, 0}, {0, 0, 1}, 0.5, 0.02, 0.01, true, 0); }, "0.02");
  expect_input_error_naming([] { BoxWall({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.01, -0.5, 0.01}, true, 0); }, "-0.5");
  expect_input_error_naming([] { BoxWall({0, 0, 0}, {1, 0, 0}, {1, 0, 0}, {0.01, 0.01, 0.01}, true, 0); }, "v axis");
  expect_input_error_naming([] { BoxWall({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.01, 0.01, 0.01}, false, 0, 7u); },
                            "mask 7");
}

#include "auger/dem/simulation.hpp"

// The new walls inside the engine: spheres settled in an open-top box container rest on its floor and corners;
// the load the particles put on the walls balances their weight (static equilibrium, Newton's third law).
TEST(Walls, SpheresSettleInAnOpenBoxAndLoadItWithTheirWeight) {
  SimulationSettings s;
  s.box = Box{{-0.01, -0.01, 0.0}, {0.01, 0.01, 0.03}, {false, false, false}};
  Simulation sim(s);
  const int m = sim.add_material(Material{"m", 1000.0, 1e7, 0.3});
  InteractionProperties props;
  props.restitution = 0.3;
  props.friction = 0.5;
  sim.set_interaction(m, m, props);
  sim.add_wall(std::make_unique<BoxWall>(Vec3{0, 0, 0.01}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0.006, 0.006, 0.01},
                                         true, m, 0b011111u));
  int k = 0;
  for (int iz = 0; iz < 3; ++iz) {
    for (int iy = -2; iy <= 2; ++iy) {
      for (int ix = -2; ix <= 2; ++ix) {
        const double jitter = 1e-5 * ((k++ * 37) % 11 - 5);
        sim.add_particle({ix * 2.3e-3 + jitter, iy * 2.3e-3 - jitter, 1.2e-3 + iz * 2.3e-3}, {}, 1e-3, m);
      }
    }
  }
  sim.initialize();
  sim.run_until(0.4);
  double weight = 0.0;
  for (double mass : sim.particles().mass_kg) weight += mass * 9.80665;
  const Vec3 load = sim.wall_loads()[0].force_n;
  std::printf("75 spheres in an open box: wall load z %.6e N vs weight %.6e N, KE %.3e J, overflows %zu\n", load.z,
              weight, sim.kinetic_energy_j(), sim.wall_slot_overflows());
  // 0.5 %: the bed is at rest (residual kinetic energy checked below), so only its small oscillation remains.
  EXPECT_NEAR(-load.z, weight, 5e-3 * weight);
  EXPECT_LT(sim.kinetic_energy_j(), 1e-3 * weight * 1e-3);     // well below mg·(1 mm) for the whole bed
  EXPECT_EQ(sim.wall_slot_overflows(), 0u);
  for (const Vec3& p : sim.particles().position_m) {
    EXPECT_LT(std::abs(p.x), 0.006);
    EXPECT_LT(std::abs(p.y), 0.006);
    EXPECT_GT(p.z, 0.0);
  }
}

TEST(WallSurfaceFixed, OnlyWallsWhoseSurfaceStaysInPlaceAreFixed) {
  // Simulation searches a fixed wall only near the particles within reach at the last list build, so a wall that
  // translates must say it is not fixed; spinning about its own symmetry axis keeps a tube, cone or disc in place.
  EXPECT_TRUE(PlaneWall({0, 0, 0}, {0, 0, 1}, 0).surface_fixed());
  EXPECT_FALSE(PlaneWall({0, 0, 0}, {0, 0, 1}, 0, {0, 0, 0.1}).surface_fixed());
  EXPECT_TRUE(RectangleWall({0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 0.1, 0.1, 0).surface_fixed());
  EXPECT_FALSE(RectangleWall({0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 0.1, 0.1, 0, {0.1, 0, 0}).surface_fixed());
  EXPECT_TRUE(CylinderWall({0, 0, 0}, {0, 0, 1}, 0.05, 0.0, 0.1, true, 0, 10.0).surface_fixed());
  EXPECT_TRUE(ConeWall({0, 0, 0}, {0, 0, 1}, 0.5, 0.01, 0.05, true, 0, 10.0).surface_fixed());
  EXPECT_TRUE(AnnulusWall({0, 0, 0}, {0, 0, 1}, 0.0, 0.05, 0, {}, 10.0).surface_fixed());
  EXPECT_FALSE(AnnulusWall({0, 0, 0}, {0, 0, 1}, 0.0, 0.05, 0, {0, 0, 0.1}).surface_fixed());
  EXPECT_TRUE(BoxWall({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.1, 0.1, 0.1}, true, 0).surface_fixed());
  EXPECT_FALSE(BoxWall({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.1, 0.1, 0.1}, true, 0, BoxWall::all_faces, {},
                       {0, 0, 1.0}).surface_fixed());
}

namespace {

// Every contact point that find_contacts reports, for spheres anywhere near the wall, lies in the wall's box.
void expect_box_holds_contacts(const Wall& wall, const Vec3& around, double spread, unsigned seed) {
  Vec3 lo, hi;
  ASSERT_TRUE(wall.bounding_box(lo, hi)) << wall.describe();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-spread, spread);
  std::vector<WallContact> out;
  std::size_t contacts = 0;
  for (int k = 0; k < 20000; ++k) {
    const Vec3 q = around + Vec3{u(rng), u(rng), u(rng)};
    out.clear();
    wall.find_contacts(q, 0.01, 0.01, out);
    for (const WallContact& c : out) {
      ++contacts;
      for (int a = 0; a < 3; ++a) {
        EXPECT_GE(c.point[a], lo[a] - 1e-12) << wall.describe() << " axis " << a;
        EXPECT_LE(c.point[a], hi[a] + 1e-12) << wall.describe() << " axis " << a;
      }
    }
  }
  EXPECT_GT(contacts, 500u) << wall.describe();  // enough surface points were tried
}

}  // namespace

TEST(WallBoundingBox, CylinderBoxIsTheClosedFormAndHoldsEveryContact) {
  // Along x: [a0, a1] x [-R, R]^2 exactly; along a tilted axis: the end discs' extents R sqrt(1 - a_k^2).
  Vec3 lo, hi;
  cylinder_bounding_box({0, 0, 0}, {1, 0, 0}, -0.1, 0.3, 0.05, lo, hi);
  EXPECT_DOUBLE_EQ(lo.x, -0.1);
  EXPECT_DOUBLE_EQ(hi.x, 0.3);
  EXPECT_DOUBLE_EQ(lo.y, -0.05);
  EXPECT_DOUBLE_EQ(hi.z, 0.05);
  const Vec3 axis = normalized_or_zero(Vec3{1, 2, 2});  // (1/3, 2/3, 2/3)
  cylinder_bounding_box({0, 0, 0}, axis, 0.0, 0.3, 0.06, lo, hi);
  EXPECT_NEAR(lo.x, -0.06 * std::sqrt(8.0 / 9.0), 1e-15);
  EXPECT_NEAR(hi.y, 0.2 + 0.06 * std::sqrt(5.0 / 9.0), 1e-15);
  const CylinderWall tube({0.01, -0.02, 0.03}, axis, 0.06, 0.0, 0.3, true, 0);
  expect_box_holds_contacts(tube, Vec3{0.01, -0.02, 0.03} + axis * 0.15, 0.25, 1);
}

TEST(WallBoundingBox, RectangleBoxHoldsEveryContactAndAMovingOneHasNone) {
  const RectangleWall plate({0.1, 0.2, 0.3}, {0.2, 1, 0.3}, {1, 0, 0}, 0.05, 0.02, 0);
  expect_box_holds_contacts(plate, {0.1, 0.2, 0.3}, 0.1, 2);
  const RectangleWall moving({0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 0.05, 0.02, 0, {0, 0, 0.1});
  Vec3 lo, hi;
  EXPECT_FALSE(moving.bounding_box(lo, hi));  // the box of a translating wall changes with time
}

TEST(WallBoundingBox, ScrewAndShellBoxesHoldEveryContactAtAnyAngle) {
  HelicoidGeometry g;
  g.pitch_m = 0.1;
  g.flight_outer_diameter_m = 0.1;
  g.shaft_diameter_m = 0.03;
  g.flight_start_m = 0.02;
  g.flight_end_m = 0.3;
  g.shaft_start_m = 0.0;
  g.shaft_end_m = 0.32;
  g.axis_origin = {0.01, 0.02, -0.01};
  g.axis_direction = {0.2, 0.1, 1.0};
  HelicoidScrew screw(g, 100.0);
  const Vec3 axis = normalized_or_zero(g.axis_direction);
  for (double t : {0.0, 0.13, 0.41}) {  // the box holds whatever the angle
    screw.set_time(t);
    expect_box_holds_contacts(screw, g.axis_origin + axis * 0.16, 0.2, 3);
  }
  const ShellCylinderWall shell({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 0.06, 0.0, 0.3, 0);
  expect_box_holds_contacts(shell, {0.15, 0, 0}, 0.2, 4);
}
