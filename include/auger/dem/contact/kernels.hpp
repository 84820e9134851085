#pragma once
// The stateless contact kernels of the DEM engine: one definition of each piece of arithmetic that the scalar
// contact evaluation (evaluate_contact, contact_model.hpp) and the batched pair kernels (pair_batch.cpp) share.
// Every kernel is branch-free (selects, no early return), so that the batch loops vectorise it, and both paths
// get the same bits from the same code. SI units; the equations and their sources are cited per kernel and
// described in docs/dem.md ("Contact kernels").
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "auger/dem/vec3.hpp"

#if defined(__GNUC__)
#define AUGER_KERNEL inline __attribute__((always_inline))
#else
#define AUGER_KERNEL inline
#endif

namespace auger::dem::contact {

/// What a contact does after its normal law has looked at the overlap.
enum ContactState : std::int64_t {
  state_untouched = 0,  ///< no force, history as it was (JKR: within reach but not yet touched)
  state_separated = 1,  ///< no force, history reset (Hertz: δ <= 0; JKR: beyond break-off)
  state_contact = 2,    ///< force; the history is updated
};

/// Contact radius a [m] and the elastic normal force [N] (positive repulsive) of a normal law, and the force
/// that caps friction and rolling resistance before clamping at 0 [N].
struct NormalForce {
  double contact_radius_m;
  double elastic_n;
  double repulsive_n;  ///< the Hertzian part 4E*a³/(3R*) (equal to elastic_n for Hertz)
};

// ---------------------------------------------------------------------------------------------------------------
// Normal, Hertz (Hertz 1882; Johnson, Contact Mechanics 1985, eq. 4.22).

/// Hertz: a = √(R*δ), F = (4/3)E*·a·δ = (4/3)E*√R* δ^{3/2}; `four_thirds_e_eff_pa` = (4/3)·E*. Meaningful for
/// δ > 0 (hertz_state).
AUGER_KERNEL NormalForce hertz_normal(double overlap_m, double r_eff_m, double four_thirds_e_eff_pa) noexcept {
  const double a = std::sqrt(r_eff_m * overlap_m);
  const double elastic = four_thirds_e_eff_pa * a * overlap_m;
  return {a, elastic, elastic};
}
/// Hertz contact state: a contact while δ > 0, otherwise separated (the history is reset).
AUGER_KERNEL ContactState hertz_state(double overlap_m) noexcept {
  return !(overlap_m <= 0.0) ? state_contact : state_separated;
}

// ---------------------------------------------------------------------------------------------------------------
// Normal, JKR (Johnson, Kendall & Roberts, Proc. R. Soc. A 324 (1971) 301): δ = a²/R* − c√a with
// c = √(4πγ/E*), F = 4E*a³/(3R*) − 4√(πγE*)a^{3/2}; solved for x = √a by Newton on f(x) = x⁴/R* − c·x − δ.

/// JKR contact state with its break-off (docs/dem.md, "Break-off rules"): untouched while the pair has not
/// touched (δ < 0 and no contact kept), separated below the break-off overlap δ_break (<= 0), else a contact.
AUGER_KERNEL ContactState jkr_state(bool touching, double overlap_m, double break_off_overlap_m) noexcept {
  const bool untouched = !touching && overlap_m < 0.0;
  const bool separated = !untouched && overlap_m < break_off_overlap_m;
  return untouched ? state_untouched : (separated ? state_separated : state_contact);
}
/// True when the last contact radius `guess_m` is no start for the Newton solve (x0 = √guess below 1.001·x_turn,
/// or no guess): jkr_newton_start gives one then.
AUGER_KERNEL bool jkr_needs_fresh_start(double sqrt_guess, double sqrt_turn) noexcept {
  return !(sqrt_guess >= 1.001 * sqrt_turn);
}
/// A start above the root: x0⁴/R* >= 2|δ| and x0³ >= 2cR* give f(x0) >= 0.
AUGER_KERNEL double jkr_newton_start(double overlap_m, double r_eff_m, double c) noexcept {
  return std::max(std::cbrt(2.0 * c * r_eff_m), std::sqrt(std::sqrt(2.0 * r_eff_m * std::abs(overlap_m))));
}
/// One Newton step of the stable-branch solve and whether another follows.
struct JkrNewtonStep {
  double sqrt_radius;
  bool go_on;
};
/// f is convex and increasing for x >= x_turn, so Newton from above the root decreases monotonically to it;
/// the step is clamped at x_turn (never leaving the stable branch). It stops at the turning point to round-off
/// (slope <= 0: x stays), when Newton's next error f''/(2f')·e² is below round-off (e ≈ the correction), or when
/// the step is below 1e-15·x.
AUGER_KERNEL JkrNewtonStep jkr_newton_step(double x, double inverse_r_eff_per_m, double c, double overlap_m,
                                           double sqrt_turn) noexcept {
  const double x3 = x * x * x;
  const double f = x3 * x * inverse_r_eff_per_m - c * x - overlap_m;
  const double slope = 4.0 * x3 * inverse_r_eff_per_m - c;
  const bool flat = !(slope > 0.0);
  const double inverse_slope = 1.0 / slope;
  const double correction = f * inverse_slope;
  const double step = x - correction;
  const bool clamp = step < sqrt_turn;
  const double next = clamp ? sqrt_turn : step;
  const double curvature_over_slope = 6.0 * x * x * inverse_r_eff_per_m * inverse_slope;  // f''/(2f'), f'' = 12x²/R*
  const bool converged = !clamp && curvature_over_slope * correction * correction <= 1e-17 * x;
  const bool settled = std::abs(x - next) <= 1e-15 * x;
  return {flat ? x : next, !flat && !converged && !settled};
}
/// The JKR elastic force from x = √a: repulsive part (4/3)E*·a³/R* (`four_thirds_e_eff_pa` = (4/3)E*) less the
/// adhesion 4√(πγE*)·a^{3/2} (`adhesion_coefficient` = 4√(πγE*)).
AUGER_KERNEL NormalForce jkr_normal(double sqrt_radius, double inverse_r_eff_per_m, double four_thirds_e_eff_pa,
                                    double adhesion_coefficient) noexcept {
  const double x = sqrt_radius;
  const double a = x * x;
  const double repulsive = four_thirds_e_eff_pa * a * a * a * inverse_r_eff_per_m;
  return {a, repulsive - adhesion_coefficient * a * x, repulsive};
}

// ---------------------------------------------------------------------------------------------------------------
// Damping and the normal force that caps friction.

/// Viscous coefficient of the restitution damping on the elastic stiffness S_n = 2E*a: η = prefactor·√(S_n·m*)
/// with prefactor = −2√(5/6)·β (Tsuji et al. 1992)  [N·s/m]; `two_e_eff_pa` = 2E*.
AUGER_KERNEL double normal_damping_coefficient(double damping_prefactor, double two_e_eff_pa, double a_m,
                                               double m_eff_kg) noexcept {
  return damping_prefactor * std::sqrt(two_e_eff_pa * a_m * m_eff_kg);
}
/// Normal force that caps friction and rolling (>= 0): the elastic force (Hertz), with cohesion either
/// F + 2F_c = F + offset·R* (Thornton 1991; offset = 6πγ) or the repulsive part (EDEM).
AUGER_KERNEL double friction_cap_normal(const NormalForce& normal, bool cohesive, bool thornton_offset,
                                        double cap_offset_per_radius, double r_eff_m) noexcept {
  const double offset_cap = normal.elastic_n + cap_offset_per_radius * r_eff_m;
  const double cohesive_cap = thornton_offset ? offset_cap : normal.repulsive_n;
  const double cap = cohesive ? cohesive_cap : normal.elastic_n;
  return cap < 0.0 ? 0.0 : cap;
}

// ---------------------------------------------------------------------------------------------------------------
// Tangential and rolling springs.

/// Rotates a tangential history vector (spring displacement, load, rolling torque) into the tangent plane of
/// the unit normal n, keeping its length (Luding, Granular Matter 10 (2008) 235): the normal part p = n·v is
/// removed and the rest scaled by √(1 + ε), ε = p²/|v_t|²; below ε = 1e-8 the root is 1 + ε/2 to round-off (the
/// next term, ε²/8, is below 1.3e-17). v stays as it is when p = 0 (in the plane, or zero) and is only projected
/// when nothing tangential is left.
AUGER_KERNEL Vec3 rotated_onto_tangent_plane(const Vec3& v, const Vec3& n) noexcept {
  const double out_of_plane = dot(n, v);
  const Vec3 p = v - n * out_of_plane;
  const double in_plane2 = norm2(p);
  const double ratio = out_of_plane * out_of_plane / in_plane2;
  const double stretch = ratio < 1e-8 ? 1.0 + 0.5 * ratio : std::sqrt(1.0 + ratio);
  const bool rotate = out_of_plane != 0.0;
  const bool rescale = in_plane2 > 0.0;
  return {rotate ? (rescale ? p.x * stretch : p.x) : v.x, rotate ? (rescale ? p.y * stretch : p.y) : v.y,
          rotate ? (rescale ? p.z * stretch : p.z) : v.z};
}

/// The `mindlin` tangential law: the spring ξ (already in the tangent plane) grows by v_t·dt, F_t = −S_t ξ −
/// η_t v_t with S_t = 8G*a (Mindlin 1949), capped at `limit` = μ·F_cap (Coulomb); while sliding the force is the
/// capped one and ξ carries it alone (−F_t/S_t, zero when S_t = 0). Returns F_t; `spring` is updated.
AUGER_KERNEL Vec3 mindlin_spring_force(Vec3& spring, const Vec3& v_t, double dt_s, double s_t, double eta_t,
                                       double limit) noexcept {
  spring += v_t * dt_s;
  Vec3 f_t = -s_t * spring - eta_t * v_t;
  const double f_t_length2 = norm2(f_t);
  const bool sliding = f_t_length2 > limit * limit;
  const double scale = limit / std::sqrt(f_t_length2);
  f_t = Vec3{sliding ? f_t.x * scale : f_t.x, sliding ? f_t.y * scale : f_t.y, sliding ? f_t.z * scale : f_t.z};
  const double back = -1.0 / s_t;
  const bool stiff = s_t > 0.0;
  spring = Vec3{sliding ? (stiff ? f_t.x * back : 0.0) : spring.x, sliding ? (stiff ? f_t.y * back : 0.0) : spring.y,
                sliding ? (stiff ? f_t.z * back : 0.0) : spring.z};
  return f_t;
}

/// Relative rolling velocity: ω_i − ω_j with its twist (along n) removed (Ai, Chen, Rotter & Ooi, Powder
/// Technol. 206 (2011) 269).
AUGER_KERNEL Vec3 rolling_velocity(const Vec3& relative_spin_rad_s, const Vec3& n) noexcept {
  return relative_spin_rad_s - n * dot(n, relative_spin_rad_s);
}
/// Rolling resistance model A (constant torque; Ai et al. 2011 eq. 8): τ = −τ_max ω̂_rel, zero when ω_rel = 0
/// (`torque_limit` τ_max = μ_r R* F_cap).
AUGER_KERNEL Vec3 constant_rolling_torque(const Vec3& rolling_velocity_rad_s, double torque_limit_nm) noexcept {
  const double w = norm(rolling_velocity_rad_s);
  const double scale = -torque_limit_nm / w;
  const bool rolling = w > 0.0;
  return {rolling ? rolling_velocity_rad_s.x * scale : 0.0, rolling ? rolling_velocity_rad_s.y * scale : 0.0,
          rolling ? rolling_velocity_rad_s.z * scale : 0.0};
}
/// Rolling resistance model C (EPSD; Ai et al. 2011 eqs. 13–19): the spring torque M (already in the tangent
/// plane) grows by −k_r ω_rel dt with k_r = 2.25·S_n·μ_r²·R*² (S_n = 2E*a, eq. 15), is capped at τ_max; the
/// viscous part η_r·2√(I_r k_r)·ω_rel acts only below the cap. Returns the torque on i; `spring` is updated.
AUGER_KERNEL Vec3 epsd_rolling_torque(Vec3& spring, const Vec3& rolling_velocity_rad_s, double normal_stiffness_n_m,
                                      double rolling_friction, double r_eff_m, double dt_s, double torque_limit_nm,
                                      double rolling_damping_ratio, double rolling_inertia_kg_m2) noexcept {
  const double k_r = 2.25 * normal_stiffness_n_m * rolling_friction * rolling_friction * r_eff_m * r_eff_m;
  spring -= rolling_velocity_rad_s * (k_r * dt_s);
  const double length2 = norm2(spring);
  const bool capped = length2 > torque_limit_nm * torque_limit_nm;
  const double scale = torque_limit_nm / std::sqrt(length2);
  spring = Vec3{capped ? spring.x * scale : spring.x, capped ? spring.y * scale : spring.y,
                capped ? spring.z * scale : spring.z};
  const double c_r = rolling_damping_ratio * 2.0 * std::sqrt(rolling_inertia_kg_m2 * k_r);
  const Vec3 damped = spring - rolling_velocity_rad_s * c_r;
  return {capped ? spring.x : damped.x, capped ? spring.y : damped.y, capped ? spring.z : damped.z};
}

}  // namespace auger::dem::contact
