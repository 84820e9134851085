// Analytic rotating helicoid screw; see include/auger/dem/helicoid.hpp and docs/screw-geometry.md.
//
// Method. In the body's cylindrical coordinates (axial s, radius r, angle φ) the flight of one start is the sweep
// of the meridional rectangle [r_s, r_o] × [−t/2, t/2] along the helix u ↦ (φ_k + χu, s_a + p·u/2π), u ∈ [0, Φ].
// For a query point (s_q, r, φ_q) write α = φ_k + χu − φ_q (angle of the cross-section's half-plane seen from the
// query point). The squared distance to the cross-section at α separates exactly into
//     f(α) = g(α) + h(α),
//     g(α) = squared distance, in the plane normal to the axis, from (r, 0) to the radial segment [r_s, r_o] at
//            angle α: 2π-periodic, even, non-decreasing in |α| on [0, π];
//     h(α) = (max(|z(α)| − t/2, 0))², z(α) = z₀ − bα the axial offset from the mid-surface, b = χp/2π: convex.
// In each turn window |α − 2πm| <= π the minimum lies between 2πm and the nearest zero of h (elsewhere g and h
// rise together), where h = b²(α − e)² exactly. There f'' = g'' + 2b² changes sign only at closed-form angles
// (the piece boundaries of g and one inflection per piece), so the interval splits into convex and concave
// pieces; a convex piece holds at most one interior minimum, found by a bracketed Newton iteration on f', a
// concave piece only end-point minima. Windows are visited outward from the turn nearest the query and pruned by
// the lower bound min h, which grows monotonically from turn to turn. The result is the exact global minimum.
//
// Rejection. Before any of this, `find_contacts` bounds the distance from below without a library call (see
// flight_bound) and skips a start whose bound is beyond the sphere's reach; the exact path is unchanged.
#include "auger/dem/helicoid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <utility>

#include "auger/core/approx_atan2.hpp"
#include "auger/core/error.hpp"
#include "auger/core/units.hpp"

namespace auger::dem {

namespace {

constexpr double pi = std::numbers::pi;
constexpr double two_pi = 2.0 * std::numbers::pi;
constexpr double infinity = std::numeric_limits<double>::infinity();

// The cross-section term g(x) with its first two derivatives.
struct CrossTerm {
  double g, dg, d2g;
};

// Radial segment [rs, ro] seen from radius r: squared distance in the transverse plane at relative angle x.
// Written with sin²(x/2) so that nothing cancels when the point is close to the rim or the shaft.
inline CrossTerm cross_term(double r, double rs, double ro, double x) {
  // x = ±0 (the turn's own half-plane, the usual end of an interval): cos 0 = 1, sin ±0 = ±0 exactly, no call.
  const bool zero = x == 0.0;
  const double c = zero ? 1.0 : std::cos(x), s = zero ? x : std::sin(x);
  const double rho = r * c;
  if (rho > ro) {
    const double h = zero ? 0.5 * x : std::sin(0.5 * x);
    return {(r - ro) * (r - ro) + 4.0 * r * ro * h * h, 2.0 * r * ro * s, 2.0 * r * ro * c};
  }
  if (rho >= rs) return {r * r * s * s, 2.0 * r * r * s * c, 2.0 * r * r * (c * c - s * s)};
  const double h = zero ? 0.5 * x : std::sin(0.5 * x);
  return {(r - rs) * (r - rs) + 4.0 * r * rs * h * h, 2.0 * r * rs * s, 2.0 * r * rs * c};
}

// What is being approached along the helix: the axial band [z_mid − half_width, z_mid + half_width] around the
// mid-surface (the slab of the flight: z_mid = 0, half_width = t/2; one face sheet: z_mid = ±t/2, half_width = 0).
struct AxialTarget {
  double z_mid = 0.0, half_width = 0.0;
};

// One start's 1-D problem for one query point.
struct HelixProblem {
  double r = 0.0, rs = 0.0, ro = 0.0;  // query radius, segment radii
  double b = 0.0, b2 = 0.0;            // dz/dα = −b; b² (for h)
  double z0 = 0.0;                     // axial offset z(α) = z0 − b·α (before subtracting z_mid)
  double alpha_lo = 0.0, alpha_hi = 0.0;
  double alpha_c = 0.0, tau = 0.0;     // h = b²·(max(|α − α_c| − τ, 0))²

  void set_target(const AxialTarget& target) {
    alpha_c = (z0 - target.z_mid) / b;
    tau = target.half_width / std::abs(b);
  }
  double h(double alpha) const {
    const double d = std::max(std::abs(alpha - alpha_c) - tau, 0.0);
    return b2 * d * d;
  }
  double f(double alpha, double centre) const { return cross_term(r, rs, ro, alpha - centre).g + h(alpha); }
};

struct WindowMin {
  double alpha = 0.0, f = infinity, centre = 0.0;
  bool found = false;
};

// Minimum of F(y) = g(y) + b²(y − ye)² on [ya, yb] ⊂ [0, π], ye >= yb (h's zero lies beyond the interval).
void minimise_on_segment(const HelixProblem& p, double ye, double ya, double yb, double& y_best, double& f_best) {
  double breaks[8];
  int n = 0;
  breaks[n++] = ya;
  const auto add = [&](double v) {
    if (v > ya && v < yb) breaks[n++] = v;
  };
  // The piece ends acos(v) of g, skipped without the call when they cannot fall below yb: acos v >= √(2(1 − v))
  // (acos v = y has 2(1 − v) = 4 sin²(y/2) <= y²); the factor 1 + 1e-6 covers the round-off of both sides.
  const auto add_piece_end = [&](double v) {
    if (2.0 * (1.0 - v) >= yb * yb * (1.0 + 1e-6)) return;
    add(std::acos(v));
  };
  if (p.r > p.ro) add_piece_end(p.ro / p.r);  // g: outer piece ends
  if (p.r > p.rs) add_piece_end(p.rs / p.r);  // g: middle piece ends
  if (yb > 0.25 * pi) {                       // both inflection angles lie beyond π/4
    const double r2 = p.r * p.r;
    if (p.b2 < r2) add(0.5 * std::acos(-p.b2 / r2));  // inflection of r² sin²y + b²(...)²
    const double rrs = p.r * p.rs;
    if (p.b2 < rrs) add(std::acos(-p.b2 / rrs));  // inflection of the inner piece
  }
  for (int i = 2; i < n; ++i)  // insertion sort of at most four break points
    for (int j = i; j > 1 && breaks[j] < breaks[j - 1]; --j) std::swap(breaks[j], breaks[j - 1]);
  breaks[n++] = yb;

  double fval[8], dval[8];
  for (int i = 0; i < n; ++i) {
    const CrossTerm c = cross_term(p.r, p.rs, p.ro, breaks[i]);
    const double dy = breaks[i] - ye;
    fval[i] = c.g + p.b2 * dy * dy;
    dval[i] = c.dg + 2.0 * p.b2 * dy;
    if (fval[i] < f_best) {
      f_best = fval[i];
      y_best = breaks[i];
    }
  }
  for (int i = 0; i + 1 < n; ++i) {
    if (!(dval[i] < 0.0 && dval[i + 1] > 0.0)) continue;  // no interior minimum (concave, or monotone)
    // Convex piece with a sign change of F': bracketed Newton (bisection when a step leaves the bracket).
    double lo = breaks[i], hi = breaks[i + 1];
    double y = lo - dval[i] * (hi - lo) / (dval[i + 1] - dval[i]);
    for (int iter = 0; iter < 100; ++iter) {  // Newton on F'(y) = 0; F itself is evaluated at the final y below
      const CrossTerm c = cross_term(p.r, p.rs, p.ro, y);
      const double dy = y - ye;
      const double d1 = c.dg + 2.0 * p.b2 * dy;
      const double d2 = c.d2g + 2.0 * p.b2;
      if (d1 < 0.0) {
        lo = y;
      } else if (d1 > 0.0) {
        hi = y;
      } else {
        break;
      }
      double next = d2 > 0.0 ? y - d1 / d2 : 0.5 * (lo + hi);
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      const double step = std::abs(next - y);
      y = next;
      if (step <= 1e-15 * (1.0 + std::abs(y)) || hi - lo <= 4e-16 * (1.0 + std::abs(y))) break;
    }
    const CrossTerm cf = cross_term(p.r, p.rs, p.ro, y);
    const double dyf = y - ye;
    const double fy = cf.g + p.b2 * dyf * dyf;
    if (fy < f_best) {
      f_best = fy;
      y_best = y;
    }
  }
}

// Minimum of f over turn window m (|α − 2πm| <= π) ∩ [alpha_lo, alpha_hi]; nothing when the window misses the range.
WindowMin minimise_window(const HelixProblem& p, long m) {
  WindowMin out;
  const double c = two_pi * static_cast<double>(m);
  const double wlo = std::max(p.alpha_lo, c - pi), whi = std::min(p.alpha_hi, c + pi);
  if (wlo > whi) return out;
  out.centre = c;
  out.found = true;
  const double e = std::clamp(c, p.alpha_c - p.tau, p.alpha_c + p.tau);  // nearest zero of h
  double a_lo = std::max(std::min(c, e), c - pi), a_hi = std::min(std::max(c, e), c + pi);
  if (a_hi < wlo || a_lo > whi) {  // f rises away from [a_lo, a_hi] inside the window: the nearer range end
    out.alpha = a_hi < wlo ? wlo : whi;
    out.f = p.f(out.alpha, c);
    return out;
  }
  a_lo = std::max(a_lo, wlo);
  a_hi = std::min(a_hi, whi);
  if (e == c || a_lo == a_hi) {
    out.alpha = a_lo;
    out.f = p.f(a_lo, c);
    return out;
  }
  double y_best = 0.0, f_best = infinity;
  // End-point minima map back to the exact interval ends (the range ends and window edges are tested by equality).
  if (e > c) {
    const double ya = a_lo - c, yb = a_hi - c;
    minimise_on_segment(p, e - c, ya, yb, y_best, f_best);
    out.alpha = y_best == ya ? a_lo : (y_best == yb ? a_hi : std::clamp(c + y_best, a_lo, a_hi));
  } else {
    const double ya = c - a_hi, yb = c - a_lo;
    minimise_on_segment(p, c - e, ya, yb, y_best, f_best);
    out.alpha = y_best == ya ? a_hi : (y_best == yb ? a_lo : std::clamp(c - y_best, a_lo, a_hi));
  }
  out.f = f_best;
  return out;
}

// Visits the turn windows outward from the one nearest α_c; calls visit(WindowMin) for every window whose lower
// bound is below `bound()` (a callable returning the current squared pruning distance).
template <class Visit, class Bound>
void scan_windows(const HelixProblem& p, Visit&& visit, Bound&& bound) {
  const long m_min = static_cast<long>(std::ceil((p.alpha_lo - pi) / two_pi));
  const long m_max = static_cast<long>(std::floor((p.alpha_hi + pi) / two_pi));
  const long m0 = std::clamp(static_cast<long>(std::lround(p.alpha_c / two_pi)), m_min, m_max);
  const auto lower_bound = [&](long m, double& g_lb) {
    const double c = two_pi * static_cast<double>(m);
    const double wlo = std::max(p.alpha_lo, c - pi), whi = std::min(p.alpha_hi, c + pi);
    const double x = std::clamp(c, wlo, whi) - c;
    if (x == 0.0) {  // g(0): radial distance to [rs, ro], no trigonometry
      const double dr = p.r > p.ro ? p.r - p.ro : (p.r < p.rs ? p.rs - p.r : 0.0);
      g_lb = dr * dr;
    } else {
      g_lb = cross_term(p.r, p.rs, p.ro, x).g;
    }
    return p.h(std::clamp(p.alpha_c, wlo, whi));
  };
  for (int direction = 0; direction < 2; ++direction) {
    for (long m = direction == 0 ? m0 : m0 - 1; direction == 0 ? m <= m_max : m >= m_min;
         m += direction == 0 ? 1 : -1) {
      double g_lb = 0.0;
      const double h_lb = lower_bound(m, g_lb);
      if (h_lb >= bound()) break;  // h only grows further out
      if (h_lb + g_lb >= bound()) continue;
      visit(minimise_window(p, m));
    }
  }
}

inline double clamp_to(double v, double lo, double hi) { return std::min(std::max(v, lo), hi); }

}  // namespace

// ------------------------------------------------------------------------------------------------------------------

HelicoidGeometry HelicoidGeometry::study_conveyor() {
  HelicoidGeometry g;  // defaults are the study's conveyor (models/geometries/study_conveyor.toml)
  return g;
}

struct HelicoidScrew::Query {
  Vec3 q;                 // the lab point
  double s = 0.0;         // axial coordinate [m]
  double r = 0.0;         // distance from the axis [m]
  double phi = 0.0;       // body angle [rad]
};

HelicoidScrew::HelicoidScrew(const HelicoidGeometry& g, double speed_rpm, double initial_angle_rad, int material)
    : Wall(material), geometry_(g), speed_rpm_(speed_rpm), omega_rad_s_(units::rpm_to_rad_s(speed_rpm)),
      initial_angle_rad_(initial_angle_rad), angle_rad_(initial_angle_rad) {
  const std::string where = "screw geometry";
  const auto positive = [&](double v, const char* name, const char* fix) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw InputError(where, std::string(name) + " must be a positive finite length, got " + format_value(v), fix);
  };
  positive(g.pitch_m, "pitch", "give the flight lead in metres, e.g. 0.1");
  positive(g.shaft_diameter_m, "shaft diameter", "give the shaft diameter in metres, e.g. 0.035");
  positive(g.flight_outer_diameter_m, "flight outer diameter", "give the flight diameter in metres, e.g. 0.12");
  positive(g.flight_thickness_m, "flight thickness", "give the axial flight thickness in metres, e.g. 0.003");
  if (g.flight_outer_diameter_m <= g.shaft_diameter_m)
    throw InputError(where,
                     "flight outer diameter " + format_value(g.flight_outer_diameter_m) +
                         " m is not larger than the shaft diameter " + format_value(g.shaft_diameter_m) + " m",
                     "make the flight outer diameter larger than the shaft diameter");
  if (g.starts < 1 || g.starts > 4)
    throw InputError(where, "number of starts must be 1..4, got " + std::to_string(g.starts),
                     "use 1 (single flight) to 4");
  if (g.flight_thickness_m >= g.pitch_m / g.starts)
    throw InputError(where,
                     "flight thickness " + format_value(g.flight_thickness_m) +
                         " m is not smaller than the flight spacing pitch/starts = " +
                         format_value(g.pitch_m / g.starts) + " m, so the flights would overlap",
                     "use a thinner flight, a longer pitch or fewer starts");
  if (!std::isfinite(g.flight_start_m) || !std::isfinite(g.flight_end_m) ||
      g.flight_end_m - g.flight_start_m <= g.flight_thickness_m)
    throw InputError(where,
                     "flight from " + format_value(g.flight_start_m) + " m to " + format_value(g.flight_end_m) +
                         " m is not longer than its thickness " + format_value(g.flight_thickness_m) + " m",
                     "set flight_end_m > flight_start_m + flight thickness");
  if (!(g.shaft_start_m <= g.flight_start_m) || !(g.shaft_end_m >= g.flight_end_m))
    throw InputError(where,
                     "shaft [" + format_value(g.shaft_start_m) + ", " + format_value(g.shaft_end_m) +
                         "] m does not cover the flight [" + format_value(g.flight_start_m) + ", " +
                         format_value(g.flight_end_m) + "] m",
                     "extend the shaft to at least the flight's ends");
  if (!std::isfinite(g.phase_rad))
    throw InputError(where, "phase must be finite, got " + format_value(g.phase_rad), "give an angle in radians");
  const double axis_norm = norm(g.axis_direction);
  if (!(axis_norm > 0.0) || !std::isfinite(axis_norm))
    throw InputError(where, "axis direction has zero or non-finite length", "give a non-zero axis, e.g. [1, 0, 0]");
  axis_ = g.axis_direction / axis_norm;
  const Vec3 ref = g.reference_direction - dot(g.reference_direction, axis_) * axis_;
  const double ref_norm = norm(ref);
  if (!(ref_norm > 1e-9 * norm(g.reference_direction)) || !std::isfinite(ref_norm))
    throw InputError(where, "reference direction is parallel to the axis (or zero)",
                     "give a reference direction perpendicular to the axis");
  e1_ = ref / ref_norm;
  e2_ = cross(axis_, e1_);
  if (!std::isfinite(speed_rpm) || !std::isfinite(initial_angle_rad))
    throw InputError(where, "speed " + format_value(speed_rpm) + " r/min or angle is not finite",
                     "give a finite speed in r/min");

  r_shaft_ = 0.5 * g.shaft_diameter_m;
  r_outer_ = 0.5 * g.flight_outer_diameter_m;
  half_thickness_ = 0.5 * g.flight_thickness_m;
  chirality_ = g.handedness == Handedness::Right ? 1.0 : -1.0;
  lead_per_rad_ = chirality_ * g.pitch_m / two_pi;
  mid_start_m_ = g.flight_start_m + half_thickness_;
  span_rad_ = two_pi * (g.flight_end_m - g.flight_start_m - g.flight_thickness_m) / g.pitch_m;
  inv_lead_per_rad_ = 1.0 / lead_per_rad_;
  half_thickness_rad_ = half_thickness_ / std::abs(lead_per_rad_);
  for (int k = 0; k < g.starts; ++k)
    start_phase_rad_[static_cast<std::size_t>(k)] = g.phase_rad + two_pi * k / g.starts;
}

HelicoidScrew::Query HelicoidScrew::to_body(const Vec3& q) const {
  Query out;
  out.q = q;
  const Vec3 d = q - geometry_.axis_origin;
  out.s = dot(d, axis_);
  const double x1 = dot(d, e1_), x2 = dot(d, e2_);
  out.r = std::hypot(x1, x2);
  out.phi = std::atan2(x2, x1) - angle_rad_;
  if (!std::isfinite(out.s) || !std::isfinite(out.r) || !std::isfinite(out.phi))
    throw NumericalError("helicoid screw: query point (" + format_value(q.x) + ", " + format_value(q.y) + ", " +
                         format_value(q.z) + ") or screw angle " + format_value(angle_rad_) +
                         " is not finite; a particle or the time step has diverged");
  return out;
}

Vec3 HelicoidScrew::from_body(double axial_m, double radius_m, double body_angle_rad) const {
  const double a = body_angle_rad + angle_rad_;
  return geometry_.axis_origin + axial_m * axis_ + radius_m * (std::cos(a) * e1_ + std::sin(a) * e2_);
}

Vec3 HelicoidScrew::surface_velocity(const Vec3& point) const {
  // v = ω × r; the axial part of r drops out of the cross product.
  return omega_rad_s_ * cross(axis_, point - geometry_.axis_origin);
}

namespace {

// Builds one start's problem for a query point.
HelixProblem make_problem(double s_q, double r, double phi_q, double phase_k, double mid_start, double span,
                          double b, double rs, double ro) {
  HelixProblem p;
  p.r = r;
  p.rs = rs;
  p.ro = ro;
  p.b = b;
  p.b2 = b * b;
  const double beta = std::remainder(phase_k - phi_q, two_pi);  // α at u = 0
  if (b > 0.0) {
    p.alpha_lo = beta;
    p.alpha_hi = beta + span;
  } else {
    p.alpha_lo = beta - span;
    p.alpha_hi = beta;
  }
  p.z0 = s_q - mid_start + b * beta;
  return p;
}

}  // namespace

// In turn window m the squared distance is f = g + h (header comment). With D = max(|α_c − 2πm| − τ, 0) the window's
// minimum lies at u = |α − 2πm| ∈ [0, D], where h >= b²(D − u)² and g >= r² sin²u (the distance to the line of the
// cross-section) >= r²k²u² for u <= E = min(D, 1.4), k = 1 − E²/6 <= sin E / E (sin x >= x − x³/6); for u > E,
// g >= r² sin²E >= r²k²E². So f >= min over u of a u² + b²(E − u)², a = r²k², which is B = a b² E²/(a + b²) (the
// minimum of a sum of two quadratics). B grows with D (E k(E) grows while E < √2), so the nearest turn gives the
// smallest; g >= dr², the radial gap to [rs, ro], gives max(dr², B). The finite flight only restricts α.
// α_c mod 2π needs the query's body angle: approx_atan2, whose error (and the round-off of α_c's terms) is taken
// off D. The square of the bound is max(radial_sq, num/den) (find_contacts compares without dividing); a non-finite
// or huge angle gives 0 (no bound).
[[gnu::always_inline]] inline HelicoidScrew::FlightBound HelicoidScrew::flight_bound(double s, double x1, double x2,
                                                                                     double r, int k) const {
  const double b2 = lead_per_rad_ * lead_per_rad_;
  const double phase_k = start_phase_rad_[static_cast<std::size_t>(k)];
  const double axial_rad = (s - mid_start_m_) * inv_lead_per_rad_;
  const double theta = axial_rad + phase_k - (approx_atan2(x2, x1) - angle_rad_);  // ≡ α_c (mod 2π)
  if (!(std::abs(theta) < 1e15)) return {0.0, 0.0, 1.0};
  // Nearest integer of theta/2π by the 1.5·2⁵² shift (exact round-to-nearest for |x| < 2⁵¹, no conversion).
  constexpr double inv_two_pi = 1.0 / two_pi, round_shift = 6755399441055744.0;
  const double turns = (theta * inv_two_pi + round_shift) - round_shift;
  const double delta = std::abs(theta - two_pi * turns);
  const double slack_rad =
      approx_atan2_max_error_rad + 1e-13 * (std::abs(axial_rad) + std::abs(angle_rad_) + std::abs(phase_k) + 10.0);
  const double D = std::max(delta - half_thickness_rad_ - slack_rad, 0.0);
  const double E = std::min(D, 1.4);
  const double kE = 1.0 - E * E * (1.0 / 6.0);
  const double a = r * r * kE * kE;
  const double dr = std::max(r - r_outer_, 0.0) + std::max(r_shaft_ - r, 0.0);  // at most one term is positive
  return {dr * dr, a * b2 * E * E, a + b2};
}

double HelicoidScrew::flight_distance_lower_bound(const Vec3& qlab, int k) const {
  if (k < 0 || k >= geometry_.starts)
    throw InputError("helicoid screw", "start index " + std::to_string(k) + " is outside 0.." +
                                           std::to_string(geometry_.starts - 1),
                     "ask for a start of this screw");
  const Vec3 d = qlab - geometry_.axis_origin;
  const double x1 = dot(d, e1_), x2 = dot(d, e2_);
  const FlightBound fb = flight_bound(dot(d, axis_), x1, x2, std::sqrt(x1 * x1 + x2 * x2), k);
  return std::sqrt(std::max(fb.radial_sq, fb.num / fb.den));
}

// Closest point of start k's flight. Exterior: global minimum of the sweep distance. Interior: the nearest of the
// two face sheets, the rim, the root band (if exposed) and the two end faces.
SurfacePoint HelicoidScrew::closest_point_flight_start(const Vec3& qlab, int k, bool root_exposed) const {
  if (k < 0 || k >= geometry_.starts)
    throw InputError("helicoid screw", "start index " + std::to_string(k) + " is outside 0.." +
                                           std::to_string(geometry_.starts - 1),
                     "ask for a start of this screw");
  const Query q = to_body(qlab);
  const double phase_k = geometry_.phase_rad + two_pi * k / geometry_.starts;
  HelixProblem p = make_problem(q.s, q.r, q.phi, phase_k, mid_start_m_, span_rad_, lead_per_rad_, r_shaft_, r_outer_);
  const double b = lead_per_rad_;

  // Builds the surface point for the minimiser α of target `tgt`; `inside` flips the normal.
  const auto make_point = [&](double alpha, double centre, const AxialTarget& tgt, bool inside) {
    SurfacePoint sp;
    sp.start = k;
    const double x = alpha - centre;
    const double cx = std::cos(x), sx = std::sin(x), hx = std::sin(0.5 * x);
    const double rho = q.r * cx;
    double rho_c = rho, dr = 0.0;
    if (rho > r_outer_) {
      rho_c = r_outer_;
      dr = (q.r - r_outer_) - 2.0 * q.r * hx * hx;
    } else if (rho < r_shaft_) {
      rho_c = r_shaft_;
      dr = (q.r - r_shaft_) - 2.0 * q.r * hx * hx;
    }
    const double z = p.z0 - b * alpha;  // axial offset from the mid-surface
    const double z_c = clamp_to(z, tgt.z_mid - tgt.half_width, tgt.z_mid + tgt.half_width);
    const double dz = z - z_c;
    const double dt = -q.r * sx;  // along e_t of the cross-section's half-plane
    const double psi = q.phi + alpha;
    const double psi_lab = psi + angle_rad_;
    const Vec3 er = std::cos(psi_lab) * e1_ + std::sin(psi_lab) * e2_;
    const Vec3 et = cross(axis_, er);
    sp.point = geometry_.axis_origin + (q.s - z + z_c) * axis_ + rho_c * er;
    sp.helix_angle_rad = chirality_ * (alpha - std::remainder(phase_k - q.phi, two_pi));
    sp.above = z >= tgt.z_mid;
    const bool at_end = (alpha == p.alpha_lo || alpha == p.alpha_hi) && tgt.half_width > 0.0;
    if (dr > 0.0) {
      sp.feature = ScrewFeature::FlightRim;
    } else if (dr < 0.0) {
      sp.feature = ScrewFeature::FlightRoot;
    } else {
      sp.feature = ScrewFeature::FlightFace;
    }
    if (at_end && dt != 0.0) sp.feature = ScrewFeature::FlightEndFace;
    const Vec3 residual = dr * er + dt * et + dz * axis_;  // q − point
    const double d = std::sqrt(dr * dr + dt * dt + dz * dz);
    if (d > 0.0) {
      sp.normal = inside ? -residual / d : residual / d;
      sp.signed_distance = inside ? -d : d;
    } else {  // q on the surface: the surface normal of the feature
      sp.signed_distance = 0.0;
      if (sp.feature == ScrewFeature::FlightRim) {
        sp.normal = er;
      } else if (sp.feature == ScrewFeature::FlightRoot) {
        sp.normal = -er;
      } else if (at_end) {
        sp.normal = alpha == p.alpha_lo ? -et : et;
      } else {
        const Vec3 face = axis_ - (b / rho_c) * et;  // gradient of s − s_mid(φ)
        sp.normal = normalized_or_zero(sp.above ? face : -face);
      }
    }
    return sp;
  };

  const AxialTarget slab{0.0, half_thickness_};
  p.set_target(slab);

  // Inside test: r in [rs, ro] and the cross-section in the query's own half-plane holds the query.
  const long m_in = std::lround(p.alpha_c / two_pi);
  const double c_in = two_pi * static_cast<double>(m_in);
  const bool inside = q.r >= r_shaft_ && q.r <= r_outer_ && c_in >= p.alpha_lo && c_in <= p.alpha_hi &&
                      std::abs(p.z0 - b * c_in) <= half_thickness_;
  if (!inside) {
    WindowMin best;
    scan_windows(
        p,
        [&](const WindowMin& w) {
          if (w.f < best.f) best = w;
        },
        [&] { return best.f; });
    return make_point(best.alpha, best.centre, slab, false);
  }

  // Interior: depth to every boundary part, keep the smallest.
  const double z = p.z0 - b * c_in;
  SurfacePoint out;
  double depth = r_outer_ - q.r;  // rim, straight out in the query's half-plane
  out = make_point(c_in, c_in, slab, false);
  {
    const Vec3 er = std::cos(q.phi + angle_rad_) * e1_ + std::sin(q.phi + angle_rad_) * e2_;
    out.point = geometry_.axis_origin + q.s * axis_ + r_outer_ * er;
    out.normal = er;
    out.feature = ScrewFeature::FlightRim;
    if (root_exposed && q.r - r_shaft_ < depth) {
      depth = q.r - r_shaft_;
      out.point = geometry_.axis_origin + q.s * axis_ + r_shaft_ * er;
      out.normal = -er;
      out.feature = ScrewFeature::FlightRoot;
    }
    out.above = z >= 0.0;
  }
  for (const double side : {+1.0, -1.0}) {  // the two face sheets
    const AxialTarget sheet{side * half_thickness_, 0.0};
    HelixProblem ps = p;
    ps.set_target(sheet);
    WindowMin best;
    best.f = depth * depth;
    scan_windows(
        ps,
        [&](const WindowMin& w) {
          if (w.f < best.f) best = w;
        },
        [&] { return best.f; });
    if (best.found && std::sqrt(best.f) < depth) {
      out = make_point(best.alpha, best.centre, sheet, true);
      out.feature = ScrewFeature::FlightFace;
      depth = -out.signed_distance;
    }
  }
  for (const double alpha_end : {p.alpha_lo, p.alpha_hi}) {  // the end faces (rectangles)
    const double centre = two_pi * std::round(alpha_end / two_pi);
    const double f = p.f(alpha_end, centre);
    if (std::sqrt(f) < depth) {
      out = make_point(alpha_end, centre, slab, true);
      out.feature = ScrewFeature::FlightEndFace;
      depth = -out.signed_distance;
    }
  }
  out.signed_distance = -depth;
  out.start = k;
  return out;
}

SurfacePoint HelicoidScrew::closest_point_flight(const Vec3& q, bool root_exposed) const {
  SurfacePoint best;
  best.signed_distance = infinity;
  for (int k = 0; k < geometry_.starts; ++k) {
    const SurfacePoint sp = closest_point_flight_start(q, k, root_exposed);
    if (sp.signed_distance < 0.0) return sp;  // inside this start: no other flight is nearer than its boundary
    if (sp.signed_distance < best.signed_distance) best = sp;
  }
  return best;
}

SurfacePoint HelicoidScrew::closest_point_shaft(const Vec3& qlab) const { return shaft_point(to_body(qlab)); }

SurfacePoint HelicoidScrew::shaft_point(const Query& q) const {
  SurfacePoint sp;
  sp.start = -1;
  const double s0 = geometry_.shaft_start_m, s1 = geometry_.shaft_end_m, rs = r_shaft_;
  const double phi_lab = q.phi + angle_rad_;
  // Radial direction of the query (the body's angle-0 direction when the query is on the axis).
  const Vec3 er = q.r > 0.0 ? std::cos(phi_lab) * e1_ + std::sin(phi_lab) * e2_
                            : std::cos(angle_rad_) * e1_ + std::sin(angle_rad_) * e2_;
  const bool axial_inside = q.s >= s0 && q.s <= s1;
  const auto at = [&](double s, double rad) { return geometry_.axis_origin + s * axis_ + rad * er; };
  if (q.r <= rs && axial_inside) {  // inside the shaft
    const double to_side = rs - q.r;
    sp.signed_distance = -to_side;
    sp.point = at(q.s, rs);
    sp.normal = er;
    sp.feature = ScrewFeature::Shaft;
    if (geometry_.shaft_end_caps) {
      if (q.s - s0 < -sp.signed_distance) {
        sp.signed_distance = -(q.s - s0);
        sp.point = at(s0, q.r);
        sp.normal = -axis_;
        sp.feature = ScrewFeature::ShaftCap;
      }
      if (s1 - q.s < -sp.signed_distance) {
        sp.signed_distance = -(s1 - q.s);
        sp.point = at(s1, q.r);
        sp.normal = axis_;
        sp.feature = ScrewFeature::ShaftCap;
      }
    }
    return sp;
  }
  // Outside: nearest point of the meridional rectangle [0, rs] × [s0, s1] (caps) or of its side r = rs (no caps).
  const double s_c = clamp_to(q.s, s0, s1);
  const double r_c = geometry_.shaft_end_caps ? std::min(q.r, rs) : rs;
  const double dr = q.r - r_c, ds = q.s - s_c;
  const double d = std::hypot(dr, ds);
  sp.point = at(s_c, r_c);
  sp.signed_distance = d;
  sp.feature = (geometry_.shaft_end_caps && ds != 0.0 && dr <= 0.0) ? ScrewFeature::ShaftCap : ScrewFeature::Shaft;
  sp.normal = d > 0.0 ? (dr * er + ds * axis_) / d : (q.s <= s0 ? -axis_ : (q.s >= s1 ? axis_ : er));
  return sp;
}

SurfacePoint HelicoidScrew::closest_point(const Vec3& q) const {
  const SurfacePoint flight = closest_point_flight(q, false);
  const SurfacePoint shaft = closest_point_shaft(q);
  return shaft.signed_distance < flight.signed_distance ? shaft : flight;
}

void HelicoidScrew::find_contacts(const Vec3& centre, double radius, double range,
                                  std::vector<WallContact>& out) const {
  const double reach = radius + range;
  // Rejection without a library call: the shaft's distance is at least its radial or axial gap, a flight's at least
  // flight_bound. A part counts as near unless its bound is at least the reach plus 1e-12 m (round-off of
  // the bound; NaN counts as near, so that to_body reports it).
  const Vec3 offset = centre - geometry_.axis_origin;
  const double s_fast = dot(offset, axis_), x1 = dot(offset, e1_), x2 = dot(offset, e2_);
  const double r_fast = std::sqrt(x1 * x1 + x2 * x2);
  const double far = std::max(reach, 0.0) + 1e-12;
  const bool shaft_far =
      std::max(r_fast - r_shaft_, std::max(geometry_.shaft_start_m - s_fast, s_fast - geometry_.shaft_end_m)) >= far;
  unsigned near_starts = 0;
  if (std::isfinite(s_fast) && std::isfinite(r_fast)) {
    for (int k = 0; k < geometry_.starts; ++k) {
      const FlightBound fb = flight_bound(s_fast, x1, x2, r_fast, k);
      if (!(fb.radial_sq >= far * far || fb.num >= far * far * fb.den)) near_starts |= 1U << k;
    }
  } else {
    near_starts = ~0U;
  }
  if (shaft_far && near_starts == 0U) return;
  find_contacts_exact(centre, reach, near_starts, out);
}

// The exact part of find_contacts (a function of its own, so that the rejection path above stays a small leaf
// without the large frame of this one).
void HelicoidScrew::find_contacts_exact(const Vec3& centre, double reach, unsigned near_starts,
                                        std::vector<WallContact>& out) const {
  const auto emit = [&](const SurfacePoint& sp, int patch) {
    WallContact c;
    c.distance = sp.signed_distance;
    c.normal = sp.normal;
    c.point = sp.point;
    c.velocity = surface_velocity(sp.point);
    c.patch = patch;
    out.push_back(c);
  };
  const Query q = to_body(centre);
  {
    // Cheap rejection before building the shaft's point: the distance is at least the radial or axial gap.
    const double gap = std::max(q.r - r_shaft_, std::max(geometry_.shaft_start_m - q.s, q.s - geometry_.shaft_end_m));
    if (gap < reach) {
      const SurfacePoint shaft = shaft_point(q);
      if (shaft.signed_distance < reach) emit(shaft, 0);
    }
  }
  const AxialTarget slab{0.0, half_thickness_};
  for (int k = 0; k < geometry_.starts; ++k) {
    if (!(near_starts & (1U << k))) continue;
    const double phase_k = geometry_.phase_rad + two_pi * k / geometry_.starts;
    HelixProblem p =
        make_problem(q.s, q.r, q.phi, phase_k, mid_start_m_, span_rad_, lead_per_rad_, r_shaft_, r_outer_);
    p.set_target(slab);
    const long m_in = std::lround(p.alpha_c / two_pi);
    const double c_in = two_pi * static_cast<double>(m_in);
    const bool inside = q.r >= r_shaft_ && q.r <= r_outer_ && c_in >= p.alpha_lo && c_in <= p.alpha_hi &&
                        std::abs(p.z0 - lead_per_rad_ * c_in) <= half_thickness_;
    if (inside) {  // the centre is inside this flight: one contact pushing it out (the root is glued to the shaft)
      const SurfacePoint sp = closest_point_flight_start(centre, k, false);
      emit(sp, 1 + 2 * k + (sp.above ? 0 : 1));
      continue;
    }
    const double bound2 = reach > 0.0 ? reach * reach : 0.0;
    scan_windows(
        p,
        [&](const WindowMin& w) {
          if (!(w.f < bound2)) return;
          // A minimum exactly on the left edge of a window is the right edge of its neighbour: report it once.
          if (w.alpha == w.centre - pi && w.alpha != p.alpha_lo) return;
          // Rebuild the point (same code path as the closest-point query) from the window's minimiser.
          const double x = w.alpha - w.centre;
          const double cx = std::cos(x), sx = std::sin(x), hx = std::sin(0.5 * x);
          const double rho = q.r * cx;
          double rho_c = rho, dr = 0.0;
          if (rho > r_outer_) {
            rho_c = r_outer_;
            dr = (q.r - r_outer_) - 2.0 * q.r * hx * hx;
          } else if (rho < r_shaft_) {
            rho_c = r_shaft_;
            dr = (q.r - r_shaft_) - 2.0 * q.r * hx * hx;
          }
          const double z = p.z0 - lead_per_rad_ * w.alpha;
          const double z_c = clamp_to(z, -half_thickness_, half_thickness_);
          const double dz = z - z_c, dt = -q.r * sx;
          const double psi_lab = q.phi + w.alpha + angle_rad_;
          const Vec3 er = std::cos(psi_lab) * e1_ + std::sin(psi_lab) * e2_;
          const Vec3 et = cross(axis_, er);
          SurfacePoint sp;
          sp.point = geometry_.axis_origin + (q.s - z + z_c) * axis_ + rho_c * er;
          const double d = std::sqrt(dr * dr + dt * dt + dz * dz);
          sp.signed_distance = d;
          if (d > 0.0) {
            sp.normal = (dr * er + dt * et + dz * axis_) / d;
          } else {
            sp.normal = normalized_or_zero(z >= 0.0 ? axis_ - (lead_per_rad_ / rho_c) * et
                                                    : (lead_per_rad_ / rho_c) * et - axis_);
          }
          emit(sp, 1 + 2 * k + (z >= 0.0 ? 0 : 1));
        },
        [&] { return bound2; });
  }
}

std::string HelicoidScrew::describe() const {
  std::ostringstream o;
  o << "helicoid screw: " << geometry_.starts << "-start "
    << (geometry_.handedness == Handedness::Right ? "right" : "left") << "-handed, pitch " << geometry_.pitch_m
    << " m, flight D " << geometry_.flight_outer_diameter_m << " m, shaft d " << geometry_.shaft_diameter_m
    << " m, thickness " << geometry_.flight_thickness_m << " m, flight [" << geometry_.flight_start_m << ", "
    << geometry_.flight_end_m << "] m, shaft [" << geometry_.shaft_start_m << ", " << geometry_.shaft_end_m
    << "] m" << (geometry_.shaft_end_caps ? " with caps" : "") << ", " << speed_rpm_ << " r/min";
  return o.str();
}

double HelicoidScrew::signed_speed_rpm(Handedness handedness, double speed_rpm, int direction) {
  if (direction != 1 && direction != -1)
    throw InputError("screw conveying direction", "direction must be +1 (+axis) or -1 (-axis), got " +
                                                      std::to_string(direction),
                     "use +1 or -1");
  const double chi = handedness == Handedness::Right ? 1.0 : -1.0;
  return -chi * static_cast<double>(direction) * std::abs(speed_rpm);
}

int HelicoidScrew::conveying_direction() const noexcept {
  const double v = -chirality_ * omega_rad_s_;
  return v > 0.0 ? 1 : (v < 0.0 ? -1 : 0);
}

double HelicoidScrew::flight_volume_m3() const {
  // ∫∫∫ r dr dφ ds over r ∈ [r_s, r_o], φ over Φ, s over t per start.
  return geometry_.starts * geometry_.flight_thickness_m * span_rad_ * 0.5 *
         (r_outer_ * r_outer_ - r_shaft_ * r_shaft_);
}

double HelicoidScrew::flight_volume_per_pitch_m3() const {
  return geometry_.starts * geometry_.flight_thickness_m * pi * (r_outer_ * r_outer_ - r_shaft_ * r_shaft_);
}

double HelicoidScrew::free_volume_per_pitch_m3() const {
  const double D = geometry_.flight_outer_diameter_m, d = geometry_.shaft_diameter_m;
  return pi / 4.0 * (D * D - d * d) * geometry_.pitch_m - flight_volume_per_pitch_m3();
}

TriangleMesh HelicoidScrew::tessellate(int segments_per_turn, int radial_segments) const {
  if (segments_per_turn < 8 || radial_segments < 1)
    throw InputError("screw tessellation",
                     "resolution " + std::to_string(segments_per_turn) + " segments per turn, " +
                         std::to_string(radial_segments) + " radial segments is too coarse",
                     "use at least 8 segments per turn and 1 radial segment");
  TriangleMesh mesh;
  const auto nu = static_cast<std::size_t>(std::max(1.0, std::ceil(segments_per_turn * span_rad_ / two_pi)));
  const auto nr = static_cast<std::size_t>(radial_segments);
  const bool right = chirality_ > 0.0;
  const auto quad = [&](std::size_t a, std::size_t b, std::size_t c, std::size_t d, bool flip) {
    if (!flip) {
      mesh.triangles.push_back({a, b, c});
      mesh.triangles.push_back({a, c, d});
    } else {
      mesh.triangles.push_back({a, c, b});
      mesh.triangles.push_back({a, d, c});
    }
  };
  for (int k = 0; k < geometry_.starts; ++k) {
    const double phase_k = geometry_.phase_rad + two_pi * k / geometry_.starts;
    const std::size_t base = mesh.vertices.size();
    for (std::size_t i = 0; i <= nu; ++i) {
      const double u = span_rad_ * static_cast<double>(i) / static_cast<double>(nu);
      const double phi = phase_k + chirality_ * u;
      const double s_mid = mid_start_m_ + geometry_.pitch_m * u / two_pi;
      for (std::size_t j = 0; j <= nr; ++j) {
        const double rho = r_shaft_ + (r_outer_ - r_shaft_) * static_cast<double>(j) / static_cast<double>(nr);
        mesh.vertices.push_back(from_body(s_mid + half_thickness_, rho, phi));  // top (+axis side)
        mesh.vertices.push_back(from_body(s_mid - half_thickness_, rho, phi));  // bottom
      }
    }
    const auto top = [&](std::size_t i, std::size_t j) { return base + 2 * (i * (nr + 1) + j); };
    const auto bot = [&](std::size_t i, std::size_t j) { return top(i, j) + 1; };
    for (std::size_t i = 0; i < nu; ++i) {
      for (std::size_t j = 0; j < nr; ++j) {
        // (r, then u) ordering has normal ∝ ∂P/∂r × ∂P/∂u, whose axial part has the sign of χ.
        quad(top(i, j), top(i, j + 1), top(i + 1, j + 1), top(i + 1, j), !right);
        quad(bot(i, j), bot(i, j + 1), bot(i + 1, j + 1), bot(i + 1, j), right);
      }
      // (u, then +axis) ordering has normal χ·e_r.
      quad(bot(i, nr), bot(i + 1, nr), top(i + 1, nr), top(i, nr), !right);
      quad(bot(i, 0), bot(i + 1, 0), top(i + 1, 0), top(i, 0), right);
    }
    for (std::size_t j = 0; j < nr; ++j) {
      // (r, then +axis) ordering has normal −e_t; outward is −χ e_t at u = 0 and +χ e_t at u = Φ.
      quad(bot(0, j), bot(0, j + 1), top(0, j + 1), top(0, j), !right);
      quad(bot(nu, j), bot(nu, j + 1), top(nu, j + 1), top(nu, j), right);
    }
    mesh.triangle_part.resize(mesh.triangles.size(), 1 + k);
  }
  // Shaft: lateral surface (one axial segment) and optional caps.
  const auto nt = static_cast<std::size_t>(segments_per_turn);
  const std::size_t base = mesh.vertices.size();
  for (std::size_t i = 0; i < nt; ++i) {
    const double phi = two_pi * static_cast<double>(i) / static_cast<double>(nt);
    mesh.vertices.push_back(from_body(geometry_.shaft_start_m, r_shaft_, phi));
    mesh.vertices.push_back(from_body(geometry_.shaft_end_m, r_shaft_, phi));
  }
  for (std::size_t i = 0; i < nt; ++i) {
    const std::size_t n = (i + 1) % nt;
    // (angle, then +axis) ordering has normal e_t × a = e_r (outward).
    quad(base + 2 * i, base + 2 * n, base + 2 * n + 1, base + 2 * i + 1, false);
  }
  if (geometry_.shaft_end_caps) {
    const std::size_t c0 = mesh.vertices.size();
    mesh.vertices.push_back(from_body(geometry_.shaft_start_m, 0.0, 0.0));
    mesh.vertices.push_back(from_body(geometry_.shaft_end_m, 0.0, 0.0));
    for (std::size_t i = 0; i < nt; ++i) {
      const std::size_t n = (i + 1) % nt;
      mesh.triangles.push_back({c0, base + 2 * n, base + 2 * i});              // −axis
      mesh.triangles.push_back({c0 + 1, base + 2 * i + 1, base + 2 * n + 1});  // +axis
    }
  }
  mesh.triangle_part.resize(mesh.triangles.size(), 0);
  return mesh;
}

}  // namespace auger::dem
