// Triangulation of the screw (helicoid flight with its thickness, shaft) and of the tube within a chord tolerance.
//
// Error bound of a face triangle. In the body frame a face is P(r, u) = r e(u) + (s0 + b u) a (b = p/2π, the helix
// parameter u, e(u) the radial unit vector at angle φ0 + χu). A grid cell [r1, r2] × [u1, u2] is split into two
// triangles. (i) Against the bilinear patch through its four corners: the difference is t(1 − s)·T on the triangle
// with T = P(r2,u2) − P(r2,u1) − P(r1,u2) + P(r1,u1) = (r2 − r1)(e(u2) − e(u1)), so at most |T|/4 <= Δr Δu / 4.
// (ii) The bilinear patch at fixed r is the chord of the helix at radius r, whose distance to the helix (and so to the
// surface) is at most the circle's sagitta r (1 − cos(Δu/2)) <= R (1 − cos(Δu/2)). Half the tolerance goes to each:
// Δu from the sagitta at the outer radius, Δr <= 2 tol / Δu. The rim band, the shaft and the tube are cylinders:
// a triangle's points are convex combinations of points at angles Δ apart, at most the sagitta inside the
// circle. End faces and discs are planar polygons inside the exact face: no error.
#include "auger/dem/screw_surface.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "auger/core/error.hpp"

namespace auger::dem {
namespace {

constexpr double kPi = 3.14159265358979323846;

void check_tolerance(double tolerance_m) {
  if (!(tolerance_m > 0.0) || !std::isfinite(tolerance_m))
    throw InputError("chord tolerance", format_value(tolerance_m) + " m",
                     "give a positive tolerance in metres, e.g. 1e-4 (0.1 mm)");
}

void check_size(std::size_t triangles, std::size_t max_triangles, double tolerance_m) {
  if (triangles > max_triangles)
    throw InputError("chord tolerance",
                     format_value(tolerance_m) + " m needs " + std::to_string(triangles) + " triangles (more than " +
                         std::to_string(max_triangles) + ")",
                     "give a coarser tolerance");
}

// Counter-clockwise quad a-b-c-d as two triangles.
void quad(TriangleMesh& m, std::size_t a, std::size_t b, std::size_t c, std::size_t d, int part) {
  m.triangles.push_back({a, b, c});
  m.triangles.push_back({a, c, d});
  m.triangle_part.push_back(part);
  m.triangle_part.push_back(part);
}

// The body frame of an axis: e1 the reference direction made perpendicular to it, e2 = a × e1.
struct Frame {
  Vec3 origin, a, e1, e2;
  Vec3 at(double axial_m, double radius_m, double angle_rad) const {
    return origin + axial_m * a + radius_m * (std::cos(angle_rad) * e1 + std::sin(angle_rad) * e2);
  }
};

Frame make_frame(const Vec3& origin, const Vec3& axis, const Vec3& reference, const char* where) {
  const double n = norm(axis);
  if (!(n > 0.0) || !std::isfinite(n)) throw InputError(where, "zero or non-finite axis", "give a non-zero axis");
  Frame f;
  f.origin = origin;
  f.a = axis / n;
  const Vec3 r = reference - dot(reference, f.a) * f.a;
  const double rn = norm(r);
  if (!(rn > 1e-9 * norm(reference)) || !std::isfinite(rn))
    throw InputError(where, "reference direction parallel to the axis (or zero)", "give a perpendicular direction");
  f.e1 = r / rn;
  f.e2 = cross(f.a, f.e1);
  return f;
}

// Axial stations of a cylinder over [s0, s1]: `ns` equal steps, or with period_m > 0 the multiples of
// period_m / k (k steps per period, at least ns's step length) inside (s0, s1) and the two ends, so that the grid
// repeats from period to period.
std::vector<double> axial_stations(double s0, double s1, std::size_t ns, double period_m) {
  std::vector<double> st;
  if (period_m <= 0.0) {
    for (std::size_t j = 0; j <= ns; ++j)
      st.push_back(s0 + (s1 - s0) * static_cast<double>(j) / static_cast<double>(ns));
    return st;
  }
  const double k = std::max(1.0, std::ceil(period_m / ((s1 - s0) / static_cast<double>(ns))));
  const double step = period_m / k;
  st.push_back(s0);
  for (auto j = static_cast<long long>(std::floor(s0 / step)) + 1; static_cast<double>(j) * step < s1; ++j) {
    if (static_cast<double>(j) * step > s0) st.push_back(static_cast<double>(j) * step);
  }
  st.push_back(s1);
  return st;
}

// Cylinder side of radius r at the axial stations `st` as a grid of `na` angular steps from angle θ0 over
// `span`; outward = +e_r (a solid inside r) or −e_r (a solid outside r).
void cylinder(TriangleMesh& m, const Frame& f, double r, const std::vector<double>& st, double theta0, double span,
              std::size_t na, bool outward_radial, int part) {
  const bool closed = std::abs(span - 2.0 * kPi) < 1e-12;
  const std::size_t columns = closed ? na : na + 1;
  const std::size_t base = m.vertices.size();
  const std::size_t ns = st.size() - 1;
  for (std::size_t j = 0; j <= ns; ++j) {
    const double s = st[j];
    for (std::size_t i = 0; i < columns; ++i)
      m.vertices.push_back(f.at(s, r, theta0 + span * static_cast<double>(i) / static_cast<double>(na)));
  }
  const auto v = [&](std::size_t i, std::size_t j) { return base + j * columns + (i % columns); };
  for (std::size_t j = 0; j < ns; ++j) {
    for (std::size_t i = 0; i < na; ++i) {
      // (angle, then +axis) is counter-clockwise seen from +e_r (e_t × a = e_r).
      if (outward_radial)
        quad(m, v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1), part);
      else
        quad(m, v(i, j), v(i, j + 1), v(i + 1, j + 1), v(i + 1, j), part);
    }
  }
}

// Axial steps of a cylinder: no longer than four angular chords (keeps triangles from being needles).
std::size_t axial_segments(double length_m, double radius_m, std::size_t angular_per_turn) {
  const double chord = 2.0 * kPi * radius_m / static_cast<double>(angular_per_turn);
  return std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(length_m / (4.0 * chord))));
}

}  // namespace

std::size_t angular_segments(double radius_m, double angle_rad, double tolerance_m) {
  if (radius_m <= tolerance_m)
    return std::max<std::size_t>(3, static_cast<std::size_t>(std::ceil(angle_rad / (0.5 * kPi))));
  const double step = 2.0 * std::acos(1.0 - tolerance_m / radius_m);  // sagitta r (1 − cos(Δ/2)) = tol
  return std::max<std::size_t>(3, static_cast<std::size_t>(std::ceil(angle_rad / step)));
}

TriangleMesh triangulate_screw(const HelicoidScrew& screw, double chord_tolerance_m, double period_m,
                               std::size_t max_triangles) {
  check_tolerance(chord_tolerance_m);
  const HelicoidGeometry& g = screw.geometry();
  const Frame f = make_frame(g.axis_origin, g.axis_direction, g.reference_direction, "screw triangulation");
  const double r_s = 0.5 * g.shaft_diameter_m, r_o = 0.5 * g.flight_outer_diameter_m,
               half_t = 0.5 * g.flight_thickness_m;
  const double chi = g.handedness == Handedness::Right ? 1.0 : -1.0;
  const double span = screw.helix_span_rad(), theta = screw.angle_rad();
  const double mid_start = g.flight_start_m + half_t;
  // Face cells: Δu from half the tolerance at the outer radius, Δr <= 2 (tol/2) / Δu = tol / Δu.
  // Periodic: a whole number of steps per turn from the flight's start, so that the grid repeats every lead.
  const std::size_t per_turn = angular_segments(r_o, 2.0 * kPi, 0.5 * chord_tolerance_m);
  const std::size_t nu = period_m > 0.0 ? static_cast<std::size_t>(std::ceil(span / (2.0 * kPi / per_turn) - 1e-9))
                                        : angular_segments(r_o, span, 0.5 * chord_tolerance_m);
  const double du = period_m > 0.0 ? 2.0 * kPi / static_cast<double>(per_turn) : span / static_cast<double>(nu);
  const auto nr = static_cast<std::size_t>(std::max(1.0, std::ceil((r_o - r_s) * du / chord_tolerance_m)));
  const std::size_t n_shaft = angular_segments(r_s, 2.0 * kPi, chord_tolerance_m);
  const std::size_t ns_shaft = axial_segments(g.shaft_end_m - g.shaft_start_m, r_s, n_shaft);
  const std::size_t flight_triangles = static_cast<std::size_t>(g.starts) * (nu * (4 * nr + 2) + 4 * nr);
  check_size(flight_triangles + 2 * n_shaft * (ns_shaft + 1), max_triangles, chord_tolerance_m);

  TriangleMesh m;
  for (int k = 0; k < g.starts; ++k) {
    const double phase = g.phase_rad + 2.0 * kPi * k / g.starts + theta;
    const std::size_t base = m.vertices.size();
    for (std::size_t i = 0; i <= nu; ++i) {
      const double u = i == nu ? span : du * static_cast<double>(i);
      const double phi = phase + chi * u, s_mid = mid_start + g.pitch_m * u / (2.0 * kPi);
      for (std::size_t j = 0; j <= nr; ++j) {
        const double r = r_s + (r_o - r_s) * static_cast<double>(j) / static_cast<double>(nr);
        m.vertices.push_back(f.at(s_mid + half_t, r, phi));  // top face (+axis side)
        m.vertices.push_back(f.at(s_mid - half_t, r, phi));  // bottom face
      }
    }
    const auto top = [&](std::size_t i, std::size_t j) { return base + 2 * (i * (nr + 1) + j); };
    const auto bot = [&](std::size_t i, std::size_t j) { return top(i, j) + 1; };
    const bool right = chi > 0.0;
    const int part = 1 + k;
    // ∂P/∂r × ∂P/∂u has the axial sign of χ: (r, then u) is counter-clockwise seen from the +axis side for a
    // right-handed flight. ∂P/∂u × a has the sign of χ along e_r.
    for (std::size_t i = 0; i < nu; ++i) {
      for (std::size_t j = 0; j < nr; ++j) {
        if (right) {
          quad(m, top(i, j), top(i, j + 1), top(i + 1, j + 1), top(i + 1, j), part);
          quad(m, bot(i, j), bot(i + 1, j), bot(i + 1, j + 1), bot(i, j + 1), part);
        } else {
          quad(m, top(i, j), top(i + 1, j), top(i + 1, j + 1), top(i, j + 1), part);
          quad(m, bot(i, j), bot(i, j + 1), bot(i + 1, j + 1), bot(i + 1, j), part);
        }
      }
      if (right)
        quad(m, bot(i, nr), bot(i + 1, nr), top(i + 1, nr), top(i, nr), part);  // rim, outward +e_r
      else
        quad(m, bot(i, nr), top(i, nr), top(i + 1, nr), bot(i + 1, nr), part);
    }
    // End faces in meridional half-planes: (r, then +axis) has normal −e_t; outward is −χ e_t at u = 0 and
    // +χ e_t at u = Φ.
    for (std::size_t j = 0; j < nr; ++j) {
      if (right) {
        quad(m, bot(0, j), bot(0, j + 1), top(0, j + 1), top(0, j), part);
        quad(m, bot(nu, j), top(nu, j), top(nu, j + 1), bot(nu, j + 1), part);
      } else {
        quad(m, bot(0, j), top(0, j), top(0, j + 1), bot(0, j + 1), part);
        quad(m, bot(nu, j), bot(nu, j + 1), top(nu, j + 1), top(nu, j), part);
      }
    }
  }
  // Shaft side (outward +e_r) and caps.
  cylinder(m, f, r_s, axial_stations(g.shaft_start_m, g.shaft_end_m, ns_shaft, period_m), theta, 2.0 * kPi, n_shaft,
           true, 0);
  if (g.shaft_end_caps) {
    for (const bool far_end : {false, true}) {
      const double s = far_end ? g.shaft_end_m : g.shaft_start_m;
      const std::size_t centre = m.vertices.size();
      m.vertices.push_back(f.at(s, 0.0, 0.0));
      for (std::size_t i = 0; i < n_shaft; ++i)
        m.vertices.push_back(f.at(s, r_s, theta + 2.0 * kPi * static_cast<double>(i) / static_cast<double>(n_shaft)));
      for (std::size_t i = 0; i < n_shaft; ++i) {
        const std::size_t a = centre + 1 + i, b = centre + 1 + (i + 1) % n_shaft;
        // Counter-clockwise about +axis seen from +axis: the far cap faces +axis, the near one −axis.
        if (far_end)
          m.triangles.push_back({centre, a, b});
        else
          m.triangles.push_back({centre, b, a});
        m.triangle_part.push_back(0);
      }
    }
  }
  return m;
}

TriangleMesh triangulate_tube(const TubeSurface& t, double chord_tolerance_m, std::size_t max_triangles) {
  check_tolerance(chord_tolerance_m);
  if (!(t.radius_m > 0.0) || !(t.axial_max_m > t.axial_min_m))
    throw InputError("tube triangulation",
                     "radius " + format_value(t.radius_m) + " m, axial range [" + format_value(t.axial_min_m) + ", " +
                         format_value(t.axial_max_m) + "] m",
                     "give a positive radius and a non-empty axial range");
  const Frame f = make_frame(t.axis_origin, t.axis, t.reference_direction, "tube triangulation");
  const bool window = t.half_window_rad > 0.0 && t.window_max_m > t.window_min_m;
  TriangleMesh m;
  if (!window) {
    const std::size_t na = angular_segments(t.radius_m, 2.0 * kPi, chord_tolerance_m);
    const std::size_t ns = axial_segments(t.axial_max_m - t.axial_min_m, t.radius_m, na);
    check_size(2 * na * ns, max_triangles, chord_tolerance_m);
    cylinder(m, f, t.radius_m, axial_stations(t.axial_min_m, t.axial_max_m, ns, t.period_m), 0.0, 2.0 * kPi, na, false,
             0);
    return m;
  }
  // With a window: three axial pieces (before, along, after the window); along it the closed part of the
  // circle only, from θ = h to 2π − h. The window's edges are grid lines.
  const double lo = std::max(t.axial_min_m, t.window_min_m), hi = std::min(t.axial_max_m, t.window_max_m);
  const double h = std::min(t.half_window_rad, kPi);
  const std::size_t per_turn = angular_segments(t.radius_m, 2.0 * kPi, chord_tolerance_m);
  const std::size_t n_closed = angular_segments(t.radius_m, 2.0 * kPi - 2.0 * h, chord_tolerance_m);
  if (lo > t.axial_min_m)
    cylinder(m, f, t.radius_m,
             axial_stations(t.axial_min_m, lo, axial_segments(lo - t.axial_min_m, t.radius_m, per_turn), 0.0), 0.0,
             2.0 * kPi, per_turn, false, 0);
  if (hi > lo && h < kPi)
    cylinder(m, f, t.radius_m, axial_stations(lo, hi, axial_segments(hi - lo, t.radius_m, per_turn), 0.0), h,
             2.0 * kPi - 2.0 * h, n_closed, false, 0);
  if (t.axial_max_m > hi)
    cylinder(m, f, t.radius_m,
             axial_stations(hi, t.axial_max_m, axial_segments(t.axial_max_m - hi, t.radius_m, per_turn), 0.0), 0.0,
             2.0 * kPi, per_turn, false, 0);
  check_size(m.triangles.size(), max_triangles, chord_tolerance_m);
  return m;
}

TriangleMesh keep_one_period(const TriangleMesh& mesh, const Vec3& axis_origin, const Vec3& axis, double period_m) {
  if (!(period_m > 0.0) || !std::isfinite(period_m))
    throw InputError("periodic mesh", "period " + format_value(period_m) + " m", "give a positive period");
  const Vec3 a = axis / norm(axis);
  TriangleMesh out;
  out.vertices = mesh.vertices;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const double s =
        dot((mesh.vertices[tri[0]] + mesh.vertices[tri[1]] + mesh.vertices[tri[2]]) / 3.0 - axis_origin, a);
    if (s < 0.0 || s >= period_m) continue;
    out.triangles.push_back(tri);
    out.triangle_part.push_back(mesh.triangle_part[t]);
  }
  // Drop the vertices no kept triangle uses (renumbered in order).
  std::vector<std::size_t> index(out.vertices.size(), static_cast<std::size_t>(-1));
  TriangleMesh compact;
  compact.triangle_part = out.triangle_part;
  for (auto tri : out.triangles) {
    for (std::size_t& v : tri) {
      if (index[v] == static_cast<std::size_t>(-1)) {
        index[v] = compact.vertices.size();
        compact.vertices.push_back(out.vertices[v]);
      }
      v = index[v];
    }
    compact.triangles.push_back(tri);
  }
  return compact;
}

}  // namespace auger::dem
