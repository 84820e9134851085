// Tests of the analytic helicoid screw against an independent brute-force reference: every boundary patch of the
// flight (two faces, rim, root band, two end faces) is parameterised directly in 3-D, sampled densely, and the best
// grid minima are polished by a box-constrained 2-D Newton iteration on |P(a, b) − q|², which converges
// quadratically, so the reference distance is accurate to ~1e-15 m (far below the 1e-9 m tolerance).
#include "auger/dem/helicoid.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "auger/core/error.hpp"
#include "auger/core/units.hpp"

namespace {

using auger::dem::Handedness;
using auger::dem::HelicoidGeometry;
using auger::dem::HelicoidScrew;
using auger::dem::ScrewFeature;
using auger::dem::SurfacePoint;
using auger::dem::Vec3;
using auger::dem::WallContact;

constexpr double pi = std::numbers::pi;
constexpr double two_pi = 2.0 * pi;

// ---------------------------------------------------------------------------------------------------------------
// Brute-force reference (axis = x, origin 0, angle-0 direction = y, e2 = z).

// P(a, b) = (S, ρ cos φ, ρ sin φ) with S, ρ, φ affine in (a, b) — covers helicoid faces, bands and end faces.
struct Patch {
  double S0, Sa, Sb, R0, Ra, Rb, F0, Fa, Fb;
  double a0, a1, b0, b1;
};

struct PatchEval {
  Vec3 P, Pa, Pb, Paa, Pab, Pbb;
};

PatchEval eval(const Patch& p, double a, double b) {
  const double S = p.S0 + p.Sa * a + p.Sb * b, rho = p.R0 + p.Ra * a + p.Rb * b, phi = p.F0 + p.Fa * a + p.Fb * b;
  const double c = std::cos(phi), s = std::sin(phi);
  PatchEval e;
  e.P = {S, rho * c, rho * s};
  e.Pa = {p.Sa, p.Ra * c - rho * p.Fa * s, p.Ra * s + rho * p.Fa * c};
  e.Pb = {p.Sb, p.Rb * c - rho * p.Fb * s, p.Rb * s + rho * p.Fb * c};
  e.Paa = {0.0, -2.0 * p.Ra * p.Fa * s - rho * p.Fa * p.Fa * c, 2.0 * p.Ra * p.Fa * c - rho * p.Fa * p.Fa * s};
  e.Pbb = {0.0, -2.0 * p.Rb * p.Fb * s - rho * p.Fb * p.Fb * c, 2.0 * p.Rb * p.Fb * c - rho * p.Fb * p.Fb * s};
  const double m = p.Ra * p.Fb + p.Rb * p.Fa;
  e.Pab = {0.0, -m * s - rho * p.Fa * p.Fb * c, m * c - rho * p.Fa * p.Fb * s};
  return e;
}

double dist2(const Patch& p, const Vec3& q, double a, double b) {
  const double S = p.S0 + p.Sa * a + p.Sb * b, rho = p.R0 + p.Ra * a + p.Rb * b, phi = p.F0 + p.Fa * a + p.Fb * b;
  const Vec3 d = Vec3{S, rho * std::cos(phi), rho * std::sin(phi)} - q;
  return auger::dem::norm2(d);
}

// Box-constrained Newton on F = ½|P − q|² from (a, b); returns the polished squared distance.
double polish(const Patch& p, const Vec3& q, double& a, double& b) {
  double f = dist2(p, q, a, b);
  for (int it = 0; it < 200; ++it) {
    const PatchEval e = eval(p, a, b);
    const Vec3 d = e.P - q;
    const double ga = dot(d, e.Pa), gb = dot(d, e.Pb);
    const double haa = dot(e.Pa, e.Pa) + dot(d, e.Paa), hbb = dot(e.Pb, e.Pb) + dot(d, e.Pbb);
    const double hab = dot(e.Pa, e.Pb) + dot(d, e.Pab);
    const bool free_a = !((a <= p.a0 && ga > 0.0) || (a >= p.a1 && ga < 0.0));
    const bool free_b = !((b <= p.b0 && gb > 0.0) || (b >= p.b1 && gb < 0.0));
    double da = 0.0, db = 0.0;
    const double det = haa * hbb - hab * hab;
    if (free_a && free_b && haa > 0.0 && det > 0.0) {
      da = (-ga * hbb + gb * hab) / det;
      db = (-gb * haa + ga * hab) / det;
    } else {
      // Gauss–Newton diagonal step (always a descent direction) on the free variables.
      if (free_a) da = -ga / (haa > 0.0 ? haa : dot(e.Pa, e.Pa));
      if (free_b) db = -gb / (hbb > 0.0 ? hbb : dot(e.Pb, e.Pb));
    }
    double t = 1.0, na = a, nb = b, nf = f;
    bool accepted = false;
    for (int ls = 0; ls < 60; ++ls, t *= 0.5) {
      na = std::clamp(a + t * da, p.a0, p.a1);
      nb = std::clamp(b + t * db, p.b0, p.b1);
      nf = dist2(p, q, na, nb);
      if (nf <= f) {
        accepted = true;
        break;
      }
    }
    if (!accepted) break;
    const double moved = std::abs(na - a) / (p.a1 - p.a0) + std::abs(nb - b) / (p.b1 - p.b0);
    a = na;
    b = nb;
    f = nf;
    if (moved < 1e-17) break;
  }
  return f;
}

struct Reference {
  double distance = 0.0;
  Vec3 point;
};

// The flight of every start of `g` at rotation angle `theta` as six patches per start.
std::vector<Patch> flight_patches(const HelicoidGeometry& g, double theta) {
  std::vector<Patch> out;
  const double chi = g.handedness == Handedness::Right ? 1.0 : -1.0;
  const double t = g.flight_thickness_m, L = g.pitch_m, rs = 0.5 * g.shaft_diameter_m,
               ro = 0.5 * g.flight_outer_diameter_m;
  const double sa = g.flight_start_m + t / 2.0;
  const double span = two_pi * (g.flight_end_m - g.flight_start_m - t) / L;
  const double k_l = L / two_pi;
  for (int k = 0; k < g.starts; ++k) {
    const double ph = g.phase_rad + two_pi * k / g.starts + theta;
    out.push_back({sa + t / 2, 0, k_l, 0, 1, 0, ph, 0, chi, rs, ro, 0, span});   // top face (r, u)
    out.push_back({sa - t / 2, 0, k_l, 0, 1, 0, ph, 0, chi, rs, ro, 0, span});   // bottom face
    out.push_back({sa, 1, k_l, ro, 0, 0, ph, 0, chi, -t / 2, t / 2, 0, span});   // rim (w, u)
    out.push_back({sa, 1, k_l, rs, 0, 0, ph, 0, chi, -t / 2, t / 2, 0, span});   // root band
    out.push_back({sa, 0, 1, 0, 1, 0, ph, 0, 0, rs, ro, -t / 2, t / 2});         // end face u = 0 (r, w)
    out.push_back({sa + k_l * span, 0, 1, 0, 1, 0, ph + chi * span, 0, 0, rs, ro, -t / 2, t / 2});  // u = Φ
  }
  return out;
}

Reference brute_force(const std::vector<Patch>& patches, const Vec3& q) {
  Reference best;
  best.distance = 1e300;
  for (const Patch& p : patches) {
    // Grid: ~96 samples per turn along any angular parameter, 12 across.
    const int na = std::abs(p.Fa) > 0 ? std::max(12, static_cast<int>(96 * std::abs(p.Fa) * (p.a1 - p.a0) / two_pi))
                                      : 12;
    const int nb = std::abs(p.Fb) > 0 ? std::max(12, static_cast<int>(96 * std::abs(p.Fb) * (p.b1 - p.b0) / two_pi))
                                      : 12;
    std::vector<double> grid(static_cast<std::size_t>((na + 1) * (nb + 1)));
    const auto A = [&](int i) { return p.a0 + (p.a1 - p.a0) * i / na; };
    const auto B = [&](int j) { return p.b0 + (p.b1 - p.b0) * j / nb; };
    for (int i = 0; i <= na; ++i)
      for (int j = 0; j <= nb; ++j) grid[static_cast<std::size_t>(i * (nb + 1) + j)] = dist2(p, q, A(i), B(j));
    // Grid local minima (<= 4-neighbours), the best few polished.
    std::vector<std::pair<double, int>> minima;
    for (int i = 0; i <= na; ++i)
      for (int j = 0; j <= nb; ++j) {
        const double v = grid[static_cast<std::size_t>(i * (nb + 1) + j)];
        bool is_min = true;
        const int di[4] = {-1, 1, 0, 0}, dj[4] = {0, 0, -1, 1};
        for (int n = 0; n < 4 && is_min; ++n) {
          const int ii = i + di[n], jj = j + dj[n];
          if (ii < 0 || ii > na || jj < 0 || jj > nb) continue;
          if (grid[static_cast<std::size_t>(ii * (nb + 1) + jj)] < v) is_min = false;
        }
        if (is_min) minima.push_back({v, i * (nb + 1) + j});
      }
    std::sort(minima.begin(), minima.end());
    for (std::size_t m = 0; m < std::min<std::size_t>(minima.size(), 4); ++m) {
      double a = A(minima[m].second / (nb + 1)), b = B(minima[m].second % (nb + 1));
      const double f = polish(p, q, a, b);
      if (std::sqrt(f) < best.distance) {
        best.distance = std::sqrt(f);
        best.point = eval(p, a, b).P;
      }
    }
  }
  return best;
}

// Independent inside test: q is inside a flight when some turn's mid-surface passes within t/2 axially of q at
// q's own angle, within the flight's helix range, and r_s <= r <= r_o.
bool inside_flight(const HelicoidGeometry& g, double theta, const Vec3& q) {
  const double chi = g.handedness == Handedness::Right ? 1.0 : -1.0;
  const double t = g.flight_thickness_m, L = g.pitch_m;
  const double r = std::hypot(q.y, q.z);
  if (r < 0.5 * g.shaft_diameter_m || r > 0.5 * g.flight_outer_diameter_m) return false;
  const double span = two_pi * (g.flight_end_m - g.flight_start_m - t) / L;
  const double phi = std::atan2(q.z, q.y);
  for (int k = 0; k < g.starts; ++k) {
    const double u0 = chi * (phi - g.phase_rad - two_pi * k / g.starts - theta);
    for (int n = -40; n <= 40; ++n) {
      const double u = u0 + two_pi * n;
      if (u < 0 || u > span) continue;
      if (std::abs(q.x - (g.flight_start_m + t / 2 + L * u / two_pi)) <= t / 2) return true;
    }
  }
  return false;
}

HelicoidGeometry short_screw(int starts, Handedness hand, double phase = 0.3) {
  HelicoidGeometry g;  // study sizes, shorter so that the brute force stays quick
  g.starts = starts;
  g.handedness = hand;
  g.phase_rad = phase;
  g.flight_start_m = 0.02;
  g.flight_end_m = 0.37;
  g.shaft_start_m = 0.0;
  g.shaft_end_m = 0.4;
  if (starts >= 3) g.flight_thickness_m = 0.004;
  return g;
}

// Query points of every category the brief names, for geometry g at angle theta.
std::vector<std::pair<Vec3, const char*>> sample_points(const HelicoidGeometry& g, double theta, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const double chi = g.handedness == Handedness::Right ? 1.0 : -1.0;
  const double t = g.flight_thickness_m, L = g.pitch_m, rs = 0.5 * g.shaft_diameter_m,
               ro = 0.5 * g.flight_outer_diameter_m;
  const double span = two_pi * (g.flight_end_m - g.flight_start_m - t) / L;
  const auto cyl = [&](double s, double r, double phi) { return Vec3{s, r * std::cos(phi), r * std::sin(phi)}; };
  const auto on_helix = [&](int& k, double& u, double& phi, double& s_mid) {
    k = static_cast<int>(U(rng) * g.starts) % g.starts;
    u = U(rng) * span;
    phi = g.phase_rad + two_pi * k / g.starts + theta + chi * u;
    s_mid = g.flight_start_m + t / 2 + L * u / two_pi;
  };
  std::vector<std::pair<Vec3, const char*>> pts;
  int k;
  double u, phi, s_mid;
  for (int i = 0; i < 12; ++i) {  // near a face
    on_helix(k, u, phi, s_mid);
    const double w = (U(rng) < 0.5 ? -1 : 1) * (t / 2 + 0.01 * U(rng));
    pts.push_back({cyl(s_mid + w, rs + (ro - rs) * U(rng), phi + 0.05 * (U(rng) - 0.5)), "near face"});
  }
  for (int i = 0; i < 8; ++i) {  // inside the flight
    on_helix(k, u, phi, s_mid);
    pts.push_back({cyl(s_mid + 0.95 * t * (U(rng) - 0.5), rs + (ro - rs) * (0.02 + 0.96 * U(rng)), phi), "inside"});
  }
  for (int i = 0; i < 8; ++i) {  // near the rim
    on_helix(k, u, phi, s_mid);
    pts.push_back({cyl(s_mid + 2 * t * (U(rng) - 0.5), ro + 0.01 * U(rng), phi + 0.02 * (U(rng) - 0.5)), "rim"});
  }
  for (int i = 0; i < 6; ++i) {  // near / inside the shaft radius
    on_helix(k, u, phi, s_mid);
    pts.push_back({cyl(s_mid + 0.02 * (U(rng) - 0.5), rs * (0.5 + 0.8 * U(rng)), phi), "shaft"});
  }
  for (int i = 0; i < 4; ++i)  // on the axis
    pts.push_back({Vec3{g.flight_start_m - 0.03 + (g.flight_end_m - g.flight_start_m + 0.06) * U(rng), 0, 0}, "axis"});
  for (int i = 0; i < 6; ++i) {  // exactly between two adjacent flights
    on_helix(k, u, phi, s_mid);
    const double s = s_mid + L / (2.0 * g.starts);
    if (s < g.flight_end_m) pts.push_back({cyl(s, (ro + 0.01) * U(rng), phi), "between"});
  }
  for (int i = 0; i < 8; ++i) {  // beyond the ends
    const double s = i % 2 ? g.flight_start_m - 0.04 * U(rng) : g.flight_end_m + 0.04 * U(rng);
    pts.push_back({cyl(s, (ro + 0.02) * U(rng), two_pi * U(rng)), "beyond end"});
  }
  for (int i = 0; i < 4; ++i)  // far away
    pts.push_back({Vec3{0.5 * (g.flight_start_m + g.flight_end_m) + 0.6 * (U(rng) - 0.5), 0.6 * (U(rng) - 0.5),
                        0.6 * (U(rng) - 0.5)},
                   "far"});
  for (int i = 0; i < 16; ++i)  // anywhere in the bounding box
    pts.push_back({Vec3{g.flight_start_m - 0.05 + (g.flight_end_m - g.flight_start_m + 0.1) * U(rng),
                        0.2 * (U(rng) - 0.5), 0.2 * (U(rng) - 0.5)},
                   "random"});
  return pts;
}

void check_against_brute_force(const HelicoidGeometry& g, double theta, unsigned seed) {
  HelicoidScrew screw(g, 100.0);
  screw.set_angle(theta);
  const auto patches = flight_patches(g, theta);
  double worst = 0.0;
  int count = 0;
  for (const auto& [q, category] : sample_points(g, theta, seed)) {
    const SurfacePoint sp = screw.closest_point_flight(q);
    const Reference ref = brute_force(patches, q);
    const bool inside = inside_flight(g, theta, q);
    SCOPED_TRACE(std::string(category) + " q = (" + std::to_string(q.x) + ", " + std::to_string(q.y) + ", " +
                 std::to_string(q.z) + ")");
    // 1e-9 m: the brief's tolerance; both sides are accurate to ~1e-15 m.
    EXPECT_NEAR(std::abs(sp.signed_distance), ref.distance, 1e-9);
    worst = std::max(worst, std::abs(std::abs(sp.signed_distance) - ref.distance));
    ++count;
    EXPECT_EQ(sp.signed_distance < 0.0, inside);
    // q = point + d·n with a unit normal (round-off level).
    EXPECT_NEAR(norm(sp.normal), 1.0, 1e-12);
    const Vec3 back = sp.point + sp.signed_distance * sp.normal;
    EXPECT_NEAR(norm(back - q), 0.0, 1e-12);
    // The closest point itself: unique except on the axis and exactly between two turns (ties by symmetry).
    const std::string cat = category;
    if (cat != "axis" && cat != "between" && ref.distance > 1e-6) {
      EXPECT_NEAR(norm(sp.point - ref.point), 0.0, 1e-6);
    }
  }
  std::printf("%d points, largest |distance − brute force| = %.3g m\n", count, worst);
}

TEST(Helicoid, ClosestPointMatchesBruteForceSingleStartRight) {
  check_against_brute_force(short_screw(1, Handedness::Right), 0.7, 11);
}
TEST(Helicoid, ClosestPointMatchesBruteForceDoubleStartLeft) {
  check_against_brute_force(short_screw(2, Handedness::Left), -2.1, 12);
}
TEST(Helicoid, ClosestPointMatchesBruteForceTripleStartRight) {
  check_against_brute_force(short_screw(3, Handedness::Right, -1.0), 4.0, 13);
}
TEST(Helicoid, ClosestPointMatchesBruteForceFourStartLeft) {
  check_against_brute_force(short_screw(4, Handedness::Left, 2.0), 123.4, 14);
}
TEST(Helicoid, ClosestPointMatchesBruteForceStudyConveyor) {
  check_against_brute_force(HelicoidGeometry::study_conveyor(), 0.0, 15);
}

// A very coarse pitch relative to the radius and a point far out: the objective's non-convex regions matter.
TEST(Helicoid, ClosestPointMatchesBruteForceSteepAndFlatScrews) {
  HelicoidGeometry steep = short_screw(1, Handedness::Right);
  steep.pitch_m = 0.3;
  check_against_brute_force(steep, 1.0, 16);
  HelicoidGeometry flat = short_screw(2, Handedness::Right);
  flat.pitch_m = 0.02;
  flat.flight_thickness_m = 0.002;
  flat.flight_end_m = 0.12;
  check_against_brute_force(flat, 0.2, 17);
}
// ---------------------------------------------------------------------------------------------------------------
// The rejection bound of find_contacts: never above the exact distance, and close to it near the faces.

// Random points weighted towards the places where the bound is tight or has a case of its own: just off the faces
// (the bound ~ the exact distance), at the rim and the root, at the end faces and their angles, between turns, on
// the axis, beyond the ends and anywhere in the bounding box.
std::vector<Vec3> bound_points(const HelicoidGeometry& g, double theta, unsigned seed, int count) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const double chi = g.handedness == Handedness::Right ? 1.0 : -1.0;
  const double t = g.flight_thickness_m, L = g.pitch_m, rs = 0.5 * g.shaft_diameter_m,
               ro = 0.5 * g.flight_outer_diameter_m;
  const double span = two_pi * (g.flight_end_m - g.flight_start_m - t) / L;
  const auto cyl = [&](double s, double r, double phi) { return Vec3{s, r * std::cos(phi), r * std::sin(phi)}; };
  std::vector<Vec3> pts;
  for (int i = 0; i < count; ++i) {
    const int k = static_cast<int>(U(rng) * g.starts) % g.starts;
    const int kind = i % 6;
    // A helix parameter inside the flight, or for the end-face points within 0.3 rad of an end (either side).
    double u = U(rng) * span;
    if (kind == 4) u = (U(rng) < 0.5 ? 0.0 : span) + 0.6 * (U(rng) - 0.5);
    const double phi = g.phase_rad + two_pi * k / g.starts + theta + chi * u;
    const double s_mid = g.flight_start_m + t / 2 + L * u / two_pi;
    const double side = U(rng) < 0.5 ? -1.0 : 1.0;
    if (kind == 0) {  // just off a face, any radius of the flight, its own half-plane or a little aside
      pts.push_back(
          cyl(s_mid + side * (t / 2 + 0.006 * U(rng) * U(rng)), rs + (ro - rs) * U(rng), phi + 0.02 * (U(rng) - 0.5)));
    } else if (kind == 1) {  // at the rim: radius ro ± 5 mm, axial offset up to 2 t
      pts.push_back(cyl(s_mid + 2.0 * t * (U(rng) - 0.5), ro + 0.01 * (U(rng) - 0.5), phi + 0.05 * (U(rng) - 0.5)));
    } else if (kind == 2) {  // at the root: radius rs ± 5 mm
      pts.push_back(cyl(s_mid + 2.0 * t * (U(rng) - 0.5), rs + 0.01 * (U(rng) - 0.5), phi + 0.05 * (U(rng) - 0.5)));
    } else if (kind == 3) {  // between two turns (or starts): any axial offset within one flight spacing
      pts.push_back(cyl(s_mid + side * L / g.starts * U(rng), (ro + 0.01) * U(rng), phi));
    } else if (kind == 4) {  // the end faces and around them
      pts.push_back(cyl(s_mid + 2.0 * t * (U(rng) - 0.5), (ro + 0.01) * U(rng), phi));
    } else {  // anywhere in the bounding box, beyond the ends and the rim included
      const double r = (ro + 0.03) * std::sqrt(U(rng));
      pts.push_back(
          cyl(g.flight_start_m - 0.05 + (g.flight_end_m - g.flight_start_m + 0.1) * U(rng), r, two_pi * U(rng)));
    }
  }
  return pts;
}

// The bound against the exact solver (itself checked against the brute force above) for every start: the bound may
// exceed the exact distance by at most 1e-12 m, the margin find_contacts adds for the round-off of both sides.
// Near the faces it must also be useful: within 2 mm of a face sheet (axially) and the flight's radii, at least
// 0.9 of the exact distance (the loss is the helix-angle factor's series, 1 − E²/6 at E ~ 0.2 rad, and the atan2
// slack of 1e-6 rad × pitch/2π).
void check_lower_bound(const HelicoidGeometry& g, double theta, unsigned seed) {
  HelicoidScrew screw(g, 100.0);
  screw.set_angle(theta);
  int checked = 0, near_face = 0, rejected = 0;
  double worst_excess = -1e300, worst_ratio = 1e300;
  const double t = g.flight_thickness_m, rs = 0.5 * g.shaft_diameter_m, ro = 0.5 * g.flight_outer_diameter_m;
  for (const Vec3& q : bound_points(g, theta, seed, 30000)) {
    for (int k = 0; k < g.starts; ++k) {
      const double exact = std::max(screw.closest_point_flight_start(q, k).signed_distance, 0.0);
      const double bound = screw.flight_distance_lower_bound(q, k);
      ASSERT_GE(bound, 0.0);
      EXPECT_LE(bound, exact + 1e-12) << "q = (" << q.x << ", " << q.y << ", " << q.z << "), start " << k;
      worst_excess = std::max(worst_excess, bound - exact);
      ++checked;
      if (bound >= 0.003) ++rejected;  // a 3 mm sphere would be skipped
      // Near a face: the point's axial offset from start k's nearest face sheet, at its own angle, under 2 mm.
      const double r = std::hypot(q.y, q.z);
      const SurfacePoint sp = screw.closest_point_flight_start(q, k);
      if (sp.feature == ScrewFeature::FlightFace && r > rs && r < ro && exact > 1e-4 && exact < 0.002 + t) {
        ++near_face;
        worst_ratio = std::min(worst_ratio, bound / exact);
        EXPECT_GE(bound, 0.9 * exact) << "q = (" << q.x << ", " << q.y << ", " << q.z << "), start " << k;
      }
    }
  }
  EXPECT_GT(near_face, 1000);
  std::printf("%d (point, start) pairs: bound − exact <= %.3g m; %d near a face, bound/exact >= %.4f; %d beyond 3 mm\n",
              checked, worst_excess, near_face, worst_ratio, rejected);
}

TEST(Helicoid, LowerBoundNeverExceedsTheExactDistanceSingleStartRight) {
  check_lower_bound(short_screw(1, Handedness::Right), 0.7, 31);
}
TEST(Helicoid, LowerBoundNeverExceedsTheExactDistanceDoubleStartLeft) {
  check_lower_bound(short_screw(2, Handedness::Left), -2.1, 32);
}
TEST(Helicoid, LowerBoundNeverExceedsTheExactDistanceFourStartLeft) {
  check_lower_bound(short_screw(4, Handedness::Left, 2.0), 123.4, 33);
}
TEST(Helicoid, LowerBoundNeverExceedsTheExactDistanceStudyConveyor) {
  HelicoidGeometry g = HelicoidGeometry::study_conveyor();
  check_lower_bound(g, 0.0, 34);
  // A screw turned for a long time (angle 1e4 rad, ~1600 revolutions): the angle's round-off is in the slack.
  check_lower_bound(g, 1.0e4 + 0.3, 35);
}
TEST(Helicoid, LowerBoundNeverExceedsTheExactDistanceSteepAndFlatScrews) {
  HelicoidGeometry steep = short_screw(1, Handedness::Right);
  steep.pitch_m = 0.3;
  check_lower_bound(steep, 1.0, 36);
  HelicoidGeometry flat = short_screw(3, Handedness::Right);
  flat.pitch_m = 0.02;
  flat.flight_thickness_m = 0.002;
  flat.flight_end_m = 0.12;
  check_lower_bound(flat, 0.2, 37);
}


// ---------------------------------------------------------------------------------------------------------------

TEST(Helicoid, NormalIsPerpendicularToTheSurfaceTangents) {
  const HelicoidGeometry g = short_screw(2, Handedness::Right);
  HelicoidScrew screw(g, 80.0);
  screw.set_angle(0.4);
  const double chi = 1.0, L = g.pitch_m, t = g.flight_thickness_m;
  int faces = 0, rims = 0;
  for (const auto& [q, category] : sample_points(g, 0.4, 21)) {
    const SurfacePoint sp = screw.closest_point_flight(q);
    if (sp.signed_distance < 1e-6) continue;
    const double rho = std::hypot(sp.point.y, sp.point.z);
    const double psi = std::atan2(sp.point.z, sp.point.y);
    const Vec3 er{0, std::cos(psi), std::sin(psi)}, et{0, -std::sin(psi), std::cos(psi)}, ax{1, 0, 0};
    const Vec3 du = (L / two_pi) * ax + chi * rho * et;  // ∂P/∂u of a face
    const double s_mid = g.flight_start_m + t / 2 + L * sp.helix_angle_rad / two_pi;
    const double w = sp.point.x - s_mid;
    const double rs = g.shaft_diameter_m / 2, ro = g.flight_outer_diameter_m / 2;
    // 1e-9: round-off of unit vectors built from ~1e-2 m coordinates.
    if (sp.feature == ScrewFeature::FlightFace && rho > rs + 1e-6 && rho < ro - 1e-6) {
      EXPECT_NEAR(dot(sp.normal, er), 0.0, 1e-9) << category;
      EXPECT_NEAR(dot(sp.normal, du) / norm(du), 0.0, 1e-9) << category;
      EXPECT_NEAR(std::abs(w), t / 2, 1e-12) << category;  // on a face sheet
      ++faces;
    } else if (sp.feature == ScrewFeature::FlightRim && std::abs(w) < t / 2 - 1e-6) {
      EXPECT_NEAR(dot(sp.normal, ax), 0.0, 1e-9) << category;
      EXPECT_NEAR(dot(sp.normal, et), 0.0, 1e-9) << category;
      EXPECT_NEAR(rho, ro, 1e-12) << category;
      ++rims;
    }
  }
  EXPECT_GT(faces, 10);
  EXPECT_GT(rims, 2);
  // Just behind the flat end faces (start 0 at u = 0 and u = Φ): normal along the half-plane's normal ∓e_t.
  const double rs = g.shaft_diameter_m / 2, ro = g.flight_outer_diameter_m / 2;
  for (const bool at_start : {true, false}) {
    const double u = at_start ? 0.0 : screw.helix_span_rad();
    const double psi = g.phase_rad + 0.4 + chi * u + (at_start ? -0.03 : 0.03);
    const double s = g.flight_start_m + t / 2 + L * u / two_pi + 0.0003;
    const Vec3 q{s, 0.04 * std::cos(psi), 0.04 * std::sin(psi)};
    const SurfacePoint sp = screw.closest_point_flight(q);
    EXPECT_EQ(sp.feature, ScrewFeature::FlightEndFace);
    const double face_angle = std::atan2(sp.point.z, sp.point.y);
    const Vec3 er{0, std::cos(face_angle), std::sin(face_angle)}, et{0, -std::sin(face_angle), std::cos(face_angle)};
    EXPECT_NEAR(dot(sp.normal, er), 0.0, 1e-12);
    EXPECT_NEAR(dot(sp.normal, Vec3{1, 0, 0}), 0.0, 1e-12);
    EXPECT_NEAR(dot(sp.normal, et), at_start ? -chi : chi, 1e-12);
    EXPECT_NEAR(sp.helix_angle_rad, u, 1e-12);
    EXPECT_GT(std::hypot(sp.point.y, sp.point.z), rs);
    EXPECT_LT(std::hypot(sp.point.y, sp.point.z), ro);
  }
}

TEST(Helicoid, SurfaceVelocityIsOmegaCrossR) {
  const HelicoidGeometry g = HelicoidGeometry::study_conveyor();
  const double rpm = 120.0;
  HelicoidScrew screw(g, rpm);
  screw.set_time(0.37);
  EXPECT_NEAR(screw.angle_rad(), auger::units::rpm_to_rad_s(rpm) * 0.37, 1e-15);
  const double w = 2.0 * pi * rpm / 60.0;  // rad/s, recomputed here
  std::vector<WallContact> contacts;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int n = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 c{0.5 + 0.5 * U(rng), 0.065 * U(rng), 0.065 * U(rng)};
    contacts.clear();
    screw.find_contacts(c, 0.004, 0.0, contacts);
    for (const WallContact& k : contacts) {
      const Vec3 expected{0.0, -w * k.point.z, w * k.point.y};  // ω x̂ × (x, y, z)
      EXPECT_NEAR(norm(k.velocity - expected), 0.0, 1e-14 * w);
      ++n;
    }
  }
  EXPECT_GT(n, 100);
}

// Kinematics of conveying: with the speed sign from signed_speed_rpm(hand, n, +1), the face behind a point on the
// +axis side of a flight (its top face) advances towards +axis, at −χ·p·ω/2π seen at a fixed lab angle.
TEST(Helicoid, ConveyingDirectionFollowsHandAndSpeedSign) {
  for (const Handedness hand : {Handedness::Right, Handedness::Left}) {
    for (const int direction : {+1, -1}) {
      HelicoidGeometry g = HelicoidGeometry::study_conveyor();
      g.handedness = hand;
      const double rpm = HelicoidScrew::signed_speed_rpm(hand, 100.0, direction);
      EXPECT_EQ(std::abs(rpm), 100.0);
      HelicoidScrew screw(g, rpm);
      EXPECT_EQ(screw.conveying_direction(), direction);
      // A point 5 mm above (on the +axis side of) the top face at u = 20, r = 0.05, on the radial line.
      const double chi = hand == Handedness::Right ? 1.0 : -1.0, u = 20.0, r = 0.05;
      const double s_top = g.flight_start_m + g.flight_thickness_m + g.pitch_m * u / two_pi;
      const Vec3 q{s_top + 0.005, r * std::cos(chi * u), r * std::sin(chi * u)};
      screw.set_time(0.0);
      const double d0 = screw.closest_point_flight(q).signed_distance;
      const double dt = 1e-3;
      screw.set_time(dt);
      const double d1 = screw.closest_point_flight(q).signed_distance;
      // Axial advance of the face: −χ·p·ω·dt/2π; the distance shrinks by that times the face's cos λ.
      const double advance = -chi * g.pitch_m * auger::units::rpm_to_rad_s(rpm) * dt / two_pi;
      EXPECT_GT(direction * advance, 0.0);
      EXPECT_LT((d1 - d0) * direction, 0.0);
      const double cos_lambda = 1.0 / std::hypot(1.0, g.pitch_m / (two_pi * r));
      EXPECT_NEAR(d0 - d1, advance * cos_lambda, 1e-3 * std::abs(advance));  // linear in dt to O(dt²)
    }
  }
  EXPECT_THROW((void)HelicoidScrew::signed_speed_rpm(Handedness::Right, 100.0, 0), auger::InputError);
}

// Rotating the screw by θ is the same as querying the point rotated by −θ and rotating the answer back.
TEST(Helicoid, RotationEqualsRotatedQuery) {
  const HelicoidGeometry g = short_screw(2, Handedness::Right);
  HelicoidScrew turned(g, 60.0), still(g, 60.0);
  const double theta = 2.345;
  turned.set_angle(theta);
  still.set_angle(0.0);
  const auto rot = [](const Vec3& v, double a) {
    return Vec3{v.x, std::cos(a) * v.y - std::sin(a) * v.z, std::sin(a) * v.y + std::cos(a) * v.z};
  };
  for (const auto& [q, category] : sample_points(g, theta, 31)) {
    const SurfacePoint a = turned.closest_point_flight(q);
    const SurfacePoint b = still.closest_point_flight(rot(q, -theta));
    EXPECT_NEAR(a.signed_distance, b.signed_distance, 1e-12) << category;
    if (std::string(category) != "axis" && std::string(category) != "between") {
      EXPECT_NEAR(norm(a.point - rot(b.point, theta)), 0.0, 1e-10) << category;
    }
  }
}

// Mirroring in the plane spanned by the axis and the angle-0 direction (z → −z) maps a right-handed screw with
// phase φ onto a left-handed one with phase −φ.
TEST(Helicoid, HandednessMirrorSymmetry) {
  HelicoidGeometry right = short_screw(3, Handedness::Right, 0.6);
  HelicoidGeometry left = right;
  left.handedness = Handedness::Left;
  left.phase_rad = -0.6;
  HelicoidScrew r(right, 0.0), l(left, 0.0);
  const auto mirror = [](const Vec3& v) { return Vec3{v.x, v.y, -v.z}; };
  for (const auto& [q, category] : sample_points(right, 0.0, 41)) {
    const SurfacePoint a = r.closest_point_flight(q);
    const SurfacePoint b = l.closest_point_flight(mirror(q));
    EXPECT_NEAR(a.signed_distance, b.signed_distance, 1e-12) << category;
    if (std::string(category) != "axis" && std::string(category) != "between") {
      EXPECT_NEAR(norm(mirror(a.point) - b.point), 0.0, 1e-10) << category;
    }
  }
}

// A screw of N starts is invariant under rotation by 2π/N.
TEST(Helicoid, MultiStartSymmetry) {
  for (int starts = 2; starts <= 4; ++starts) {
    const HelicoidGeometry g = short_screw(starts, Handedness::Right, 0.1);
    HelicoidScrew screw(g, 0.0);
    const double a = two_pi / starts;
    const auto rot = [&](const Vec3& v) {
      return Vec3{v.x, std::cos(a) * v.y - std::sin(a) * v.z, std::sin(a) * v.y + std::cos(a) * v.z};
    };
    for (const auto& [q, category] : sample_points(g, 0.0, 50 + starts)) {
      const SurfacePoint p0 = screw.closest_point_flight(q);
      const SurfacePoint p1 = screw.closest_point_flight(rot(q));
      EXPECT_NEAR(p0.signed_distance, p1.signed_distance, 1e-12) << category;
      if (std::string(category) != "axis" && std::string(category) != "between") {
        EXPECT_NEAR(norm(rot(p0.point) - p1.point), 0.0, 1e-10) << category;
        EXPECT_EQ((p0.start + 1) % starts, p1.start) << category;
      }
    }
  }
}

// A general axis: the screw on axis a through o equals the x-axis screw in the rotated frame.
TEST(Helicoid, ConfigurableAxisIsARigidMotion) {
  HelicoidGeometry gx = short_screw(2, Handedness::Left);
  HelicoidGeometry ga = gx;
  // Orthonormal frame (a, e1, e2) with a = (1, 2, 2)/3.
  const Vec3 a{1.0 / 3, 2.0 / 3, 2.0 / 3}, e1{2.0 / 3, 1.0 / 3, -2.0 / 3}, e2 = cross(a, e1);
  const Vec3 o{0.3, -0.2, 1.1};
  ga.axis_direction = 3.0 * a;
  ga.reference_direction = e1 + 0.7 * a;  // the axial part is projected out
  ga.axis_origin = o;
  HelicoidScrew sx(gx, 0.0), sa(ga, 0.0);
  sx.set_angle(0.9);
  sa.set_angle(0.9);
  const auto map = [&](const Vec3& v) { return o + v.x * a + v.y * e1 + v.z * e2; };
  for (const auto& [q, category] : sample_points(gx, 0.9, 61)) {
    const SurfacePoint p0 = sx.closest_point_flight(q);
    const SurfacePoint p1 = sa.closest_point_flight(map(q));
    EXPECT_NEAR(p0.signed_distance, p1.signed_distance, 1e-12) << category;
    if (std::string(category) != "axis" && std::string(category) != "between") {
      EXPECT_NEAR(norm(map(p0.point) - p1.point), 0.0, 1e-10) << category;
    }
  }
}

// ---------------------------------------------------------------------------------------------------------------
// Contacts of a sphere.

TEST(Helicoid, SphereBetweenTwoStartsTouchesBoth) {
  HelicoidGeometry g = short_screw(4, Handedness::Right, 0.0);  // flights 0.025 m apart, 0.004 m thick
  HelicoidScrew screw(g, 100.0);
  // Sphere centred midway between start 0 and start 1 at r = 0.04 m: gap 0.021 m axially, so a radius of
  // 0.0105 m + 1 mm touches both (the distance to each face is below half the axial gap: the faces are inclined).
  const double u = 5.0, r = 0.04, phi = u;  // start 0, χ = 1, phase 0
  const double s_mid0 = g.flight_start_m + g.flight_thickness_m / 2 + g.pitch_m * u / two_pi;
  const Vec3 c{s_mid0 + g.pitch_m / 8.0, r * std::cos(phi), r * std::sin(phi)};
  std::vector<WallContact> contacts;
  screw.find_contacts(c, 0.0115, 0.0, contacts);
  ASSERT_EQ(contacts.size(), 2u);
  EXPECT_NE(contacts[0].patch, contacts[1].patch);
  // Each equals that start's exact closest point.
  for (const WallContact& k : contacts) {
    const int start = (k.patch - 1) / 2;
    const SurfacePoint sp = screw.closest_point_flight_start(c, start);
    EXPECT_NEAR(k.distance, sp.signed_distance, 1e-14);
    EXPECT_NEAR(norm(k.point - sp.point), 0.0, 1e-14);
  }
  // Symmetric by the screw's C2 symmetry about the radial line through c.
  EXPECT_NEAR(contacts[0].distance, contacts[1].distance, 1e-12);
  contacts.clear();
  screw.find_contacts(c, 0.005, 0.0, contacts);
  EXPECT_TRUE(contacts.empty());
  screw.find_contacts(c, 0.005, 0.007, contacts);  // the range reaches them again
  EXPECT_EQ(contacts.size(), 2u);
}

// Random spheres: a flight contact exists iff the exact distance is within reach, the nearest flight contact is the
// closest point, every contact lies on the surface with centre = point + distance·normal, and patches are distinct.
TEST(Helicoid, ContactsAgreeWithClosestPoints) {
  for (const int starts : {1, 4}) {
    const HelicoidGeometry g = short_screw(starts, starts == 1 ? Handedness::Right : Handedness::Left);
    HelicoidScrew screw(g, 90.0);
    screw.set_time(0.3);
    std::mt19937_64 rng(70 + starts);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    std::vector<WallContact> contacts;
    int touching = 0, multiple = 0;
    for (int i = 0; i < 4000; ++i) {
      const double r = 0.07 * std::sqrt(U(rng)), phi = two_pi * U(rng);
      const Vec3 c{0.0 + 0.4 * U(rng), r * std::cos(phi), r * std::sin(phi)};
      const double R = 0.0005 + 0.015 * U(rng);
      contacts.clear();
      screw.find_contacts(c, R, 0.0, contacts);
      const SurfacePoint flight = screw.closest_point_flight(c, false);
      const SurfacePoint shaft = screw.closest_point_shaft(c);
      double nearest_flight = 1e300;
      int shaft_contacts = 0;
      for (std::size_t a = 0; a < contacts.size(); ++a) {
        const WallContact& k = contacts[a];
        for (std::size_t b = 0; b < a; ++b) EXPECT_NE(k.patch, contacts[b].patch);
        EXPECT_LT(k.distance, R);
        EXPECT_NEAR(norm(k.point + k.distance * k.normal - c), 0.0, 1e-12);
        EXPECT_NEAR(norm(k.normal), 1.0, 1e-12);
        if (k.patch == 0) {
          ++shaft_contacts;
          EXPECT_EQ(k.distance, shaft.signed_distance);
        } else {
          nearest_flight = std::min(nearest_flight, k.distance);
          // On the flight surface (1e-12 m: round-off of coordinates ~0.1 m).
          EXPECT_NEAR(screw.closest_point_flight(k.point).signed_distance, 0.0, 1e-12);
        }
      }
      EXPECT_EQ(shaft_contacts, shaft.signed_distance < R ? 1 : 0);
      if (flight.signed_distance < R) {
        EXPECT_NEAR(nearest_flight, flight.signed_distance, 1e-13);
        ++touching;
      } else {
        EXPECT_EQ(nearest_flight, 1e300);
      }
      if (contacts.size() - static_cast<std::size_t>(shaft_contacts) > 1) ++multiple;
    }
    EXPECT_GT(touching, 500);
    if (starts == 4) {
      EXPECT_GT(multiple, 10);  // spheres reaching two starts across the 0.021 m gap
    }
    std::printf("%d starts: %d spheres touch the flight, %d touch it more than once\n", starts, touching, multiple);
  }
}

// One start, two adjacent turns: the sphere sees the lower turn's top face and the upper turn's bottom face, in two
// different turn windows, with patches 1 (+axis side) and 2 (−axis side).
TEST(Helicoid, SphereBetweenTwoTurnsOfOneStartTouchesBoth) {
  HelicoidGeometry g = short_screw(1, Handedness::Right, 0.0);
  g.pitch_m = 0.02;
  g.flight_thickness_m = 0.002;
  HelicoidScrew screw(g, 100.0);
  const double u = 30.0, r = 0.04;
  const double s_mid = g.flight_start_m + g.flight_thickness_m / 2 + g.pitch_m * u / two_pi;
  const Vec3 c{s_mid + g.pitch_m / 2, r * std::cos(u), r * std::sin(u)};
  const double cos_lambda = 1.0 / std::hypot(1.0, g.pitch_m / (two_pi * r));
  const double face_distance = (g.pitch_m / 2 - g.flight_thickness_m / 2) * cos_lambda;  // plane-face estimate
  std::vector<WallContact> contacts;
  screw.find_contacts(c, face_distance + 1e-4, 0.0, contacts);
  ASSERT_EQ(contacts.size(), 2u);
  EXPECT_EQ(std::min(contacts[0].patch, contacts[1].patch), 1);
  EXPECT_EQ(std::max(contacts[0].patch, contacts[1].patch), 2);
  EXPECT_NEAR(contacts[0].distance, contacts[1].distance, 1e-12);  // C2 symmetry about the radial line through c
  // The helicoid's curvature makes the true distance differ slightly from the plane estimate (< 1e-4 m here).
  EXPECT_NEAR(contacts[0].distance, face_distance, 1e-4);
  EXPECT_NEAR(contacts[0].distance, screw.closest_point_flight(c).signed_distance, 1e-15);
}

TEST(Helicoid, SphereInTheCornerTouchesFlightAndShaft) {
  const HelicoidGeometry g = HelicoidGeometry::study_conveyor();
  HelicoidScrew screw(g, 100.0);
  const double rs = g.shaft_diameter_m / 2, R = 0.001;
  const double u = 20.0, phi = u;
  const double s_top = g.flight_start_m + g.flight_thickness_m + g.pitch_m * u / two_pi;  // top face at r
  const Vec3 c{s_top + 0.0008, (rs + 0.0007) * std::cos(phi), (rs + 0.0007) * std::sin(phi)};
  std::vector<WallContact> contacts;
  screw.find_contacts(c, R, 0.0, contacts);
  ASSERT_EQ(contacts.size(), 2u);
  const WallContact& shaft = contacts[0].patch == 0 ? contacts[0] : contacts[1];
  const WallContact& flight = contacts[0].patch == 0 ? contacts[1] : contacts[0];
  EXPECT_EQ(shaft.patch, 0);
  EXPECT_EQ(flight.patch, 1);  // start 0, +axis side
  EXPECT_NEAR(shaft.distance, 0.0007, 1e-15);
  const SurfacePoint sp = screw.closest_point_flight(c);
  EXPECT_NEAR(flight.distance, sp.signed_distance, 1e-15);
  EXPECT_LT(flight.distance, 0.0008);  // the inclined face is nearer than the axial offset
  EXPECT_GT(dot(flight.normal, Vec3{1, 0, 0}), 0.7);  // cos λ = 0.75 at the shaft radius
}

TEST(Helicoid, CentreInsideTheFlightGivesOneContactPushingOut) {
  const HelicoidGeometry g = HelicoidGeometry::study_conveyor();
  HelicoidScrew screw(g, 100.0);
  const double u = 12.0, r = 0.045;
  const double s_mid = g.flight_start_m + g.flight_thickness_m / 2 + g.pitch_m * u / two_pi;
  const Vec3 c{s_mid + 0.001, r * std::cos(u), r * std::sin(u)};  // 0.5 mm below the top face, axially
  std::vector<WallContact> contacts;
  screw.find_contacts(c, 0.0002, 0.0, contacts);
  ASSERT_EQ(contacts.size(), 1u);
  EXPECT_LT(contacts[0].distance, 0.0);
  EXPECT_GT(contacts[0].distance, -0.0005);          // nearer than the axial offset: the face is inclined
  EXPECT_GT(dot(contacts[0].normal, Vec3{1, 0, 0}), 0.9);  // pushes towards +axis, out through the top face
  EXPECT_NEAR(norm(contacts[0].point + contacts[0].distance * contacts[0].normal - c), 0.0, 1e-15);
}

// ---------------------------------------------------------------------------------------------------------------
// Shaft, closed form.

TEST(Helicoid, ShaftDistanceClosedForm) {
  HelicoidGeometry g = short_screw(1, Handedness::Right);
  HelicoidScrew capped(g, 0.0);
  g.shaft_end_caps = false;
  HelicoidScrew open(g, 0.0);
  const double rs = 0.0175;
  // Radially outside: r − r_s.
  EXPECT_NEAR(capped.closest_point_shaft({0.2, 0.03, 0.04}).signed_distance, 0.05 - rs, 1e-15);
  // Inside, nearer the side than the caps: −(r_s − r).
  EXPECT_NEAR(capped.closest_point_shaft({0.2, 0.01, 0.0}).signed_distance, -(rs - 0.01), 1e-15);
  // Beyond the end on the axis: the cap, normal −x.
  const SurfacePoint cap = capped.closest_point_shaft({-0.01, 0.0, 0.0});
  EXPECT_NEAR(cap.signed_distance, 0.01, 1e-15);
  EXPECT_NEAR(norm(cap.normal - Vec3{-1, 0, 0}), 0.0, 1e-15);
  EXPECT_EQ(cap.feature, ScrewFeature::ShaftCap);
  // Beyond the end and outside the radius: the cap's edge.
  EXPECT_NEAR(capped.closest_point_shaft({0.43, 0.0, 0.0475}).signed_distance, std::hypot(0.03, 0.03), 1e-15);
  // Inside near the end: depth to the cap.
  EXPECT_NEAR(capped.closest_point_shaft({0.399, 0.0, 0.001}).signed_distance, -0.001, 1e-15);
  // Without caps: the rim circle of the open end, even from the axis.
  EXPECT_NEAR(open.closest_point_shaft({-0.01, 0.0, 0.0}).signed_distance, std::hypot(0.01, rs), 1e-15);
  EXPECT_NEAR(open.closest_point_shaft({0.399, 0.0, 0.001}).signed_distance, -(rs - 0.001), 1e-15);
}

// ---------------------------------------------------------------------------------------------------------------
// Volumes and tessellation.

double mesh_volume(const auger::dem::TriangleMesh& m) {
  double v = 0.0;  // divergence theorem: Σ v0 · (v1 × v2) / 6 over outward-oriented triangles
  for (const auto& t : m.triangles) v += dot(m.vertices[t[0]], cross(m.vertices[t[1]], m.vertices[t[2]])) / 6.0;
  return v;
}

TEST(Helicoid, TessellationIsClosedOutwardAndOnTheSurface) {
  for (const Handedness hand : {Handedness::Right, Handedness::Left}) {
    HelicoidGeometry g = short_screw(2, hand);
    HelicoidScrew screw(g, 0.0);
    screw.set_angle(0.8);
    const int per_turn = 48, radial = 3;
    const auto mesh = screw.tessellate(per_turn, radial);
    // Split off the shaft (its vertices come last: 2 per angular step plus two cap centres).
    const double rs = g.shaft_diameter_m / 2, ro = g.flight_outer_diameter_m / 2, t = g.flight_thickness_m;
    const double span = screw.helix_span_rad();
    const auto nu = static_cast<std::size_t>(std::ceil(per_turn * span / two_pi));
    const std::size_t flight_vertices = static_cast<std::size_t>(g.starts) * (nu + 1) * (radial + 1) * 2;
    ASSERT_EQ(mesh.vertices.size(), flight_vertices + 2 * per_turn + 2);
    auger::dem::TriangleMesh flight, shaft;
    flight.vertices = mesh.vertices;
    shaft.vertices = mesh.vertices;
    ASSERT_EQ(mesh.triangle_part.size(), mesh.triangles.size());
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
      const auto& tri = mesh.triangles[i];
      (tri[0] < flight_vertices ? flight : shaft).triangles.push_back(tri);
      // Part: 0 for the shaft, 1 + start for a flight (vertices of start k are contiguous).
      const int expected_part =
          tri[0] < flight_vertices ? 1 + static_cast<int>(tri[0] / (flight_vertices / g.starts)) : 0;
      EXPECT_EQ(mesh.triangle_part[i], expected_part);
    }
    // Exact volume of this polyhedron: top = bottom + t·x̂ with vertical sides, so V = t × projected area, and each
    // projected quad is an isosceles trapezoid of area ½ sin(Δφ)(ρ_{j+1}² − ρ_j²).
    const double dphi = span / static_cast<double>(nu);
    const double expected = g.starts * t * static_cast<double>(nu) * 0.5 * std::sin(dphi) * (ro * ro - rs * rs);
    EXPECT_NEAR(mesh_volume(flight) / expected, 1.0, 1e-10);
    // ... and it converges to the analytic flight volume (ratio sin(Δφ)/Δφ).
    EXPECT_NEAR(expected / screw.flight_volume_m3(), std::sin(dphi) / dphi, 1e-12);
    // Shaft: inscribed prism, (n/2) sin(2π/n) r² ℓ.
    const double shaft_expected = per_turn / 2.0 * std::sin(two_pi / per_turn) * rs * rs * (g.shaft_end_m - g.shaft_start_m);
    EXPECT_NEAR(mesh_volume(shaft) / shaft_expected, 1.0, 1e-10);
    // Every flight vertex lies on the flight surface.
    for (std::size_t i = 0; i < flight_vertices; ++i)
      EXPECT_NEAR(screw.closest_point_flight(mesh.vertices[i]).signed_distance, 0.0, 1e-12);
  }
}

// Free volume between flights per pitch: A·p − flight volume, checked against a direct count of the points of
// the annulus × one pitch that lie outside the flight (equal-area rings, uniform angles, midpoint rule in s).
TEST(Helicoid, FreeVolumePerPitchMatchesDirectCount) {
  for (int starts : {1, 2}) {
    HelicoidGeometry g = HelicoidGeometry::study_conveyor();
    g.starts = starts;
    HelicoidScrew screw(g, 0.0);
    const double rs = g.shaft_diameter_m / 2, ro = g.flight_outer_diameter_m / 2, p = g.pitch_m;
    const double area = pi / 4 * (g.flight_outer_diameter_m * g.flight_outer_diameter_m -
                                  g.shaft_diameter_m * g.shaft_diameter_m);
    EXPECT_NEAR(area, 0.010348, 5e-7);  // the crib sheet's A = π/4 (0.12² − 0.035²)
    const int n_ring = 4, n_phi = 64, n_s = 4000;
    const double s0 = 0.4;  // one pitch away from both ends
    long outside = 0, total = 0;
    for (int i = 0; i < n_ring; ++i) {
      const double r = std::sqrt(rs * rs + (ro * ro - rs * rs) * (i + 0.5) / n_ring);
      for (int j = 0; j < n_phi; ++j) {
        const double phi = two_pi * (j + 0.5) / n_phi;
        for (int k = 0; k < n_s; ++k) {
          const Vec3 q{s0 + p * (k + 0.5) / n_s, r * std::cos(phi), r * std::sin(phi)};
          outside += screw.closest_point_flight(q).signed_distance > 0.0 ? 1 : 0;
          ++total;
        }
      }
    }
    const double counted = area * p * static_cast<double>(outside) / static_cast<double>(total);
    // Midpoint rule on an indicator: each column is off by at most one cell per flight crossing (2·starts per
    // pitch), so |error| <= A·2·starts·(p/n_s) = 5e-4·starts of A·p. A normal-thickness flight (t·cos λ) would
    // differ by ~2e-3·starts of A·p, so the check discriminates.
    EXPECT_NEAR(counted, screw.free_volume_per_pitch_m3(), area * 2.0 * starts * p / n_s);
    EXPECT_NEAR(screw.free_volume_per_pitch_m3(), area * (p - starts * g.flight_thickness_m), 1e-15);
  }
}

// ---------------------------------------------------------------------------------------------------------------

TEST(Helicoid, RejectsImpossibleGeometry) {
  const auto bad = [](auto mutate) {
    HelicoidGeometry g = HelicoidGeometry::study_conveyor();
    mutate(g);
    EXPECT_THROW(HelicoidScrew(g, 100.0), auger::InputError);
  };
  bad([](HelicoidGeometry& g) { g.pitch_m = 0.0; });
  bad([](HelicoidGeometry& g) { g.flight_outer_diameter_m = 0.03; });
  bad([](HelicoidGeometry& g) { g.starts = 5; });
  bad([](HelicoidGeometry& g) { g.starts = 0; });
  bad([](HelicoidGeometry& g) { g.flight_thickness_m = 0.06; g.starts = 2; });
  bad([](HelicoidGeometry& g) { g.flight_end_m = 0.002; });
  bad([](HelicoidGeometry& g) { g.shaft_end_m = 0.9; });
  bad([](HelicoidGeometry& g) { g.axis_direction = {0, 0, 0}; });
  bad([](HelicoidGeometry& g) { g.reference_direction = {2, 0, 0}; });
  bad([](HelicoidGeometry& g) { g.flight_thickness_m = std::nan(""); });
  HelicoidScrew ok(HelicoidGeometry::study_conveyor(), 100.0);
  EXPECT_THROW((void)ok.tessellate(4, 1), auger::InputError);
  EXPECT_NE(ok.describe().find("pitch 0.1 m"), std::string::npos);
  std::vector<WallContact> contacts;
  EXPECT_THROW(ok.find_contacts({std::nan(""), 0.0, 0.0}, 0.001, 0.0, contacts), auger::NumericalError);
  EXPECT_THROW((void)ok.closest_point_flight_start({0.5, 0.0, 0.0}, 1), auger::InputError);
}

// Cost of one query (informational; the bound is loose so that a loaded CI machine does not fail it).
TEST(Helicoid, QueryCost) {
  const HelicoidGeometry g = HelicoidGeometry::study_conveyor();
  HelicoidScrew screw(g, 100.0);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<Vec3> pts(100000);
  for (Vec3& p : pts) p = {0.5 + 0.45 * U(rng), 0.065 * U(rng), 0.065 * U(rng)};
  std::vector<WallContact> contacts;
  contacts.reserve(16);
  double sink = 0.0;
  // Process CPU time (std::clock), less sensitive than wall time to a machine shared with other jobs.
  const std::clock_t t0 = std::clock();
  for (const Vec3& p : pts) sink += screw.closest_point(p).signed_distance;
  const std::clock_t t1 = std::clock();
  std::size_t n = 0;
  for (const Vec3& p : pts) {
    contacts.clear();
    screw.find_contacts(p, 0.0002, 0.0, contacts);
    n += contacts.size();
  }
  const std::clock_t t2 = std::clock();
  const double per = 1e9 / CLOCKS_PER_SEC / static_cast<double>(pts.size());
  const double closest_ns = static_cast<double>(t1 - t0) * per;
  const double contacts_ns = static_cast<double>(t2 - t1) * per;
  std::printf("closest_point: %.0f ns/query, find_contacts (R = 0.2 mm): %.0f ns/query (%zu contacts, %g)\n",
              closest_ns, contacts_ns, n, sink);
  RecordProperty("closest_point_ns", std::to_string(closest_ns));
  RecordProperty("find_contacts_ns", std::to_string(contacts_ns));
  EXPECT_LT(closest_ns, 20000.0);
  EXPECT_LT(contacts_ns, 20000.0);
}

}  // namespace

// The wall interface reports the screw's rigid rotation, so rolling resistance against the flight uses relative spin.
TEST(Helicoid, ReportsItsAngularVelocityAsAWall) {
  const auger::dem::HelicoidGeometry g = auger::dem::HelicoidGeometry::study_conveyor();
  const auger::dem::HelicoidScrew screw(g, 100.0);
  const auger::dem::Wall& wall = screw;
  const auto w = wall.angular_velocity_rad_s();
  const double omega = 100.0 * 2.0 * 3.14159265358979323846 / 60.0;
  EXPECT_NEAR(std::abs(w.x) + std::abs(w.y) + std::abs(w.z), omega, 1e-12);
  // ω × r at a point on the flight equals the surface velocity the screw reports there
  const auger::dem::Vec3 p{0.3, 0.05, 0.01};
  const auto v = screw.surface_velocity(p);
  const auto r = p - g.axis_origin;
  const auger::dem::Vec3 wxr{w.y * r.z - w.z * r.y, w.z * r.x - w.x * r.z, w.x * r.y - w.y * r.x};
  EXPECT_NEAR(v.x, wxr.x, 1e-12);
  EXPECT_NEAR(v.y, wxr.y, 1e-12);
  EXPECT_NEAR(v.z, wxr.z, 1e-12);
}
