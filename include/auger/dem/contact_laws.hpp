#pragma once
// Stateless contact kernels of the DEM engine: mixing rules, Hertz and JKR normal laws, restitution damping,
// Mindlin tangential stiffness, rolling-resistance stiffness. Every function takes SI quantities and is cheap
// enough to call in the pair loop. Sources are cited next to each formula; see docs/dem.md.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include "auger/dem/contact/kernels.hpp"
#include "auger/dem/vec3.hpp"

namespace auger::dem {

inline constexpr double infinite = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------------------------------
// Mixing rules (Johnson, Contact Mechanics, 1985, ch. 4 and 7). A wall has R = ∞ and m = ∞.

/// 1/E* = (1−ν_i²)/E_i + (1−ν_j²)/E_j  [Pa].
double effective_youngs_modulus(double youngs_i_pa, double poisson_i, double youngs_j_pa, double poisson_j);
/// 1/G* = 2(2−ν_i)(1+ν_i)/E_i + 2(2−ν_j)(1+ν_j)/E_j  [Pa]  (Mindlin 1949; the reference study's eq. 4 is garbled).
double effective_shear_modulus(double youngs_i_pa, double poisson_i, double youngs_j_pa, double poisson_j);
/// 1/R* = 1/R_i + 1/R_j; pass `infinite` for a wall  [m].
inline double effective_radius(double radius_i_m, double radius_j_m) {
  if (std::isinf(radius_j_m)) return radius_i_m;
  if (std::isinf(radius_i_m)) return radius_j_m;
  return radius_i_m * radius_j_m / (radius_i_m + radius_j_m);
}
/// 1/m* = 1/m_i + 1/m_j; pass `infinite` for a wall  [kg].
inline double effective_mass(double mass_i_kg, double mass_j_kg) {
  if (std::isinf(mass_j_kg)) return mass_i_kg;
  if (std::isinf(mass_i_kg)) return mass_j_kg;
  return mass_i_kg * mass_j_kg / (mass_i_kg + mass_j_kg);
}

// ---------------------------------------------------------------------------------------------------------------
// Hertz (Hertz 1882; Johnson 1985 eq. 4.22). δ = overlap [m] (> 0 in contact).

/// F_n = (4/3) E* √R* δ^{3/2}  [N]; 0 for δ <= 0 (the force loop's kernel contact::hertz_normal).
inline double hertz_force(double overlap_m, double r_eff_m, double e_eff_pa) {
  if (overlap_m <= 0.0) return 0.0;
  return contact::hertz_normal(overlap_m, r_eff_m, 4.0 / 3.0 * e_eff_pa).elastic_n;
}
/// S_n = dF/dδ = 2 E* √(R* δ) = 2E*a  [N/m]; 0 for δ <= 0.
inline double hertz_stiffness(double overlap_m, double r_eff_m, double e_eff_pa) {
  if (overlap_m <= 0.0) return 0.0;
  return 2.0 * e_eff_pa * contact::hertz_normal(overlap_m, r_eff_m, 0.0).contact_radius_m;
}
/// Hertz contact duration of a binary impact at relative speed v: t_c = 2.87 (m*²/(R* E*² v))^{1/5}  [s]
/// (Johnson 1985 eq. 11.24 with the numerical factor 2.87 of the integral of the Hertz impact).
double hertz_contact_duration(double m_eff_kg, double r_eff_m, double e_eff_pa, double impact_speed_m_s);

// ---------------------------------------------------------------------------------------------------------------
// JKR (Johnson, Kendall & Roberts, Proc. R. Soc. A 324 (1971) 301). γ = surface energy per surface [J/m²],
// work of adhesion w = 2γ, a = contact radius [m], δ = overlap [m] (negative when the surfaces are apart).

/// δ(a) = a²/R* − √(4πγa/E*)  [m].
inline double jkr_overlap_from_radius(double a_m, double r_eff_m, double e_eff_pa, double gamma_j_m2) {
  return a_m * a_m / r_eff_m - std::sqrt(4.0 * std::numbers::pi * gamma_j_m2 * a_m / e_eff_pa);
}
/// F(a) = 4E*a³/(3R*) − 4√(πγE*)·a^{3/2}  [N] (positive = repulsive). The reference study's eq. 13 puts the
/// overlap where a belongs; this is the JKR law.
inline double jkr_force_from_radius(double a_m, double r_eff_m, double e_eff_pa, double gamma_j_m2) {
  return 4.0 * e_eff_pa * a_m * a_m * a_m / (3.0 * r_eff_m) -
         4.0 * std::sqrt(std::numbers::pi * gamma_j_m2 * e_eff_pa) * a_m * std::sqrt(a_m);
}
/// Repulsive (Hertzian) part of the JKR force, 4E*a³/(3R*)  [N], from 1/R* (the force loop has it from the
/// division it shares with m*; no division here).
inline double jkr_repulsive_force_from_radius(double a_m, double inverse_r_eff_per_m, double e_eff_pa) {
  return 4.0 / 3.0 * e_eff_pa * a_m * a_m * a_m * inverse_r_eff_per_m;
}
/// Contact radius on the stable branch of δ(a) (a at or above the turning point) for overlap δ  [m].
/// Safeguarded Newton on x = √a started above the root (δ(x) is convex in x, so the iterates decrease
/// monotonically). γ = 0 gives Hertz, a = √(R*δ) (0 for δ <= 0). Throws NumericalError when δ lies below the
/// turning point (no contact exists there) or an argument is not finite/positive.
double contact_radius_from_overlap(double overlap_m, double r_eff_m, double e_eff_pa, double gamma_j_m2);
/// The same solver without exceptions, for the force loop: NaN where the checked version throws (the engine's
/// finite-state check then reports a NumericalError after the step). `guess_m` > 0 (e.g. the contact radius of
/// the previous step) warm-starts the Newton iteration.
double jkr_contact_radius_nothrow(double overlap_m, double r_eff_m, double e_eff_pa, double gamma_j_m2,
                                  double guess_m = 0.0) noexcept;

/// Newton core of the stable-branch JKR solve, without argument checks, for the force loop: returns x = √a
/// for overlap δ >= δ_turn, with 1/R*, c = √(4πγ/E*) and x_turn = (cR*/4)^{1/3} precomputed by the caller and
/// `guess_m` > 0 the previous contact radius (or 0): the steps of contact::jkr_newton_step from the last radius,
/// or from contact::jkr_newton_start where that is no start (the batched kernel runs the same steps lane by lane).
inline double jkr_sqrt_contact_radius(double overlap_m, double r_eff_m, double inverse_r_eff_per_m, double c,
                                      double x_turn, double guess_m) noexcept {
  double x = guess_m > 0.0 ? std::sqrt(guess_m) : 0.0;
  if (contact::jkr_needs_fresh_start(x, x_turn)) x = contact::jkr_newton_start(overlap_m, r_eff_m, c);
  for (int iteration = 0; iteration < 100; ++iteration) {
    const contact::JkrNewtonStep step = contact::jkr_newton_step(x, inverse_r_eff_per_m, c, overlap_m, x_turn);
    x = step.sqrt_radius;
    if (!step.go_on) break;
  }
  return x;
}

/// Pull-off (force minimum) magnitude F_c = 3πγR* = (3/2)πwR*  [N].
inline double jkr_pull_off_force(double r_eff_m, double gamma_j_m2) { return 3.0 * std::numbers::pi * gamma_j_m2 * r_eff_m; }
/// Zero-load contact radius, a₀³ = 9πwR*²/(2E*) = 9πγR*²/E*  [m].
inline double jkr_zero_load_radius(double r_eff_m, double e_eff_pa, double gamma_j_m2) {
  return std::cbrt(9.0 * std::numbers::pi * gamma_j_m2 * r_eff_m * r_eff_m / e_eff_pa);
}
/// Contact radius at the force minimum (dF/da = 0): a³ = 9πγR*²/(4E*) = a₀³/4  [m].
inline double jkr_force_minimum_radius(double r_eff_m, double e_eff_pa, double gamma_j_m2) {
  return std::cbrt(9.0 * std::numbers::pi * gamma_j_m2 * r_eff_m * r_eff_m / (4.0 * e_eff_pa));
}
/// Contact radius at the turning point of δ(a) (dδ/da = 0): a³ = πγR*²/(4E*) = a₀³/36  [m].
inline double jkr_turning_point_radius(double r_eff_m, double e_eff_pa, double gamma_j_m2) {
  return std::cbrt(std::numbers::pi * gamma_j_m2 * r_eff_m * r_eff_m / (4.0 * e_eff_pa));
}
/// EDEM's documented break-off radius a_c = [9πγR*²/(2E*)·(3/4 − 1/√2)]^{1/3}  [m] (EDEM 2.x theory reference).
inline double jkr_edem_break_radius(double r_eff_m, double e_eff_pa, double gamma_j_m2) {
  return std::cbrt(9.0 * std::numbers::pi * gamma_j_m2 * r_eff_m * r_eff_m / (2.0 * e_eff_pa) * (0.75 - 1.0 / std::sqrt(2.0)));
}

/// How a JKR contact breaks while the surfaces separate.
enum class JkrBreakOff {
  /// At the force minimum −3πγR* (a = a₀/4^{1/3}, δ ≈ −0.572·X): the pull-off of a load-controlled test.
  load_controlled,
  /// At the turning point of δ(a) (a = a₀/36^{1/3}, δ ≈ −1.19·X, F = −(5/9)F_c): the last overlap at which a
  /// JKR equilibrium exists; the rule of Thornton & Ning (1998). Default.
  displacement_controlled,
  /// At EDEM's a_c (δ ≈ −1.186·X), for comparison with EDEM studies such as the reference study.
  edem,
};

/// Overlap below which the contact breaks for the given rule (negative, 0 when γ = 0)  [m].
double jkr_break_off_overlap(JkrBreakOff rule, double r_eff_m, double e_eff_pa, double gamma_j_m2);

/// Length scale X = (π²γ²R*/E*²)^{1/3} of the JKR separation  [m].
inline double jkr_separation_scale(double r_eff_m, double e_eff_pa, double gamma_j_m2) {
  return std::cbrt(std::numbers::pi * std::numbers::pi * gamma_j_m2 * gamma_j_m2 * r_eff_m / (e_eff_pa * e_eff_pa));
}

// ---------------------------------------------------------------------------------------------------------------
// Damping, tangential and rolling stiffness.

/// β = ln e / √(ln²e + π²) (<= 0) for a restitution coefficient e in (0, 1]  (Tsuji et al. 1992; EDEM/LIGGGHTS).
double restitution_damping_ratio(double restitution);

/// Viscous coefficient of the restitution damping η = −2√(5/6)·β·√(S·m*) [N·s/m] (>= 0), S the elastic
/// stiffness (2E*a normal, 8G*a tangential). Damping force F_d = −η·v.
inline double restitution_damping_coefficient(double beta, double stiffness_n_m, double m_eff_kg) {
  return -2.0 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(stiffness_n_m * m_eff_kg);
}

/// Rotates a tangential history vector into the tangent plane of the unit normal n, keeping its length (in
/// place; the kernel contact::rotated_onto_tangent_plane).
inline void rotate_onto_tangent_plane(Vec3& v, const Vec3& n) noexcept { v = contact::rotated_onto_tangent_plane(v, n); }

/// Normal elastic stiffness S_n = 2E*a (Hertz and JKR; Johnson 1985)  [N/m].
inline double normal_stiffness_from_radius(double a_m, double e_eff_pa) { return 2.0 * e_eff_pa * a_m; }
/// Mindlin tangential stiffness S_t = 8G*a (Mindlin 1949; = 8G*√(R*δ) for Hertz)  [N/m].
inline double tangential_stiffness_from_radius(double a_m, double g_eff_pa) { return 8.0 * g_eff_pa * a_m; }
// ---------------------------------------------------------------------------------------------------------------
// Mindlin–Deresiewicz partial-slip tangential law (Mindlin & Deresiewicz, J. Appl. Mech. 20 (1953) 327), in the
// incremental form used in DEM by Thornton & Yin (Powder Technol. 65 (1991) 153) with the normal-unloading
// rescaling of Thornton, Cummins & Cleary (Powder Technol. 210 (2011) 189). See docs/dem.md, "Tangential".

/// Branch of the Mindlin–Deresiewicz force–displacement history a contact is on.
enum class MindlinDeresiewiczStage : std::uint32_t {
  loading = 0,    ///< virgin curve from T = 0: θ³ = 1 − |T|/(μN)
  unloading = 1,  ///< Masing branch from the turning point T*: θ³ = 1 − |T* − T|/(2μN)
  reloading = 2,  ///< Masing branch from the second turning point T**: θ³ = 1 − |T − T**|/(2μN)
};

/// One increment of the Mindlin–Deresiewicz law. `load` is the tangential load T [N] (along the accumulated
/// displacement; the force on the particle is −T), `turning` and `second_turning` the turning-point loads T*,
/// T** [N], `stage` the branch; all vectors in the current tangent plane (the caller rotates them).
/// `displacement_increment_m` Δδ_t (tangential), `contact_radius_m` a and `previous_contact_radius_m` a_old (0
/// for a new contact), `sliding_limit_n` μN (N the normal force that caps friction), `g_eff_pa` G*.
/// Rules: while the contact shrinks (a < a_old) T, T*, T** are scaled by a/a_old (Thornton et al. 2011);
/// a reversal of Δδ against the current branch starts the next one (loading → unloading at T* = T, unloading →
/// reloading at T** = T, reloading → unloading at T* = T); ΔT = 8G*a·θ·Δδ with θ of the branch (Thornton & Yin
/// 1991 eqs. at constant N; their μΔN(1 − θ) terms are not used, see docs); a Masing branch that reaches the
/// virgin curve (unloading at T = −T*, reloading back at T*) continues on it; |T| > μN is gross sliding: T is
/// capped at μN and the history restarts on the virgin curve. Returns true at the sliding limit |T| = μN.
#if defined(__GNUC__)
[[gnu::always_inline]]  // in the force loop: keeps the loads in registers (callgrind: the out-of-line call cost)
#endif
inline bool mindlin_deresiewicz_increment(Vec3& load, Vec3& turning, Vec3& second_turning,
                                          MindlinDeresiewiczStage& stage, const Vec3& displacement_increment_m,
                                          double contact_radius_m, double previous_contact_radius_m,
                                          double sliding_limit_n, double g_eff_pa) noexcept {
  using Stage = MindlinDeresiewiczStage;
  if (previous_contact_radius_m > 0.0 && contact_radius_m < previous_contact_radius_m) {
    const double shrink = contact_radius_m / previous_contact_radius_m;
    load *= shrink;
    turning *= shrink;
    second_turning *= shrink;
  }
  if (!(sliding_limit_n > 0.0)) {  // no normal force: nothing can be transmitted
    load = turning = second_turning = Vec3{};
    stage = Stage::loading;
    return norm2(displacement_increment_m) > 0.0;
  }
  const Vec3& step = displacement_increment_m;
  if (stage == Stage::loading) {
    if (dot(step, load) < 0.0) {
      stage = Stage::unloading;
      turning = load;
    }
  } else if (stage == Stage::unloading) {
    if (dot(step, turning - load) > 0.0) {
      stage = Stage::reloading;
      second_turning = load;
    }
  } else if (dot(step, second_turning - load) > 0.0) {
    stage = Stage::unloading;
    turning = load;
  }
  double used = 0.0;  // fraction of the slip capacity of the branch in use
  if (stage == Stage::loading) {
    used = norm(load) / sliding_limit_n;
  } else if (stage == Stage::unloading) {
    used = norm(turning - load) / (2.0 * sliding_limit_n);
  } else {
    used = norm(load - second_turning) / (2.0 * sliding_limit_n);
  }
  const double theta = std::cbrt(std::clamp(1.0 - used, 0.0, 1.0));
  load += step * (8.0 * g_eff_pa * contact_radius_m * theta);
  // Unloading that reaches −T* (the virgin curve in the opposite direction), or reloading back at T* (the virgin
  // curve again, Masing's memory rule), continues on the loading curve.
  const bool reached_minus_turning = stage == Stage::unloading && norm2(turning - load) >= 4.0 * norm2(turning);
  const bool back_at_turning =
      stage == Stage::reloading && norm2(load - second_turning) >= norm2(turning - second_turning);
  if (reached_minus_turning || back_at_turning) stage = Stage::loading;
  const double length2 = norm2(load);
  if (length2 >= sliding_limit_n * sliding_limit_n) {
    load *= sliding_limit_n / std::sqrt(length2);
    turning = second_turning = Vec3{};
    stage = Stage::loading;
    return true;
  }
  return false;
}

/// Closed-form Mindlin–Deresiewicz load on the virgin curve at constant N (Mindlin & Deresiewicz 1953;
/// Johnson 1985 eq. 7.59): T = μN[1 − (1 − 16G*a·δ_t/(3μN))^{3/2}] for δ_t <= 3μN/(16G*a), μN beyond  [N].
inline double mindlin_deresiewicz_virgin_load(double displacement_m, double contact_radius_m, double sliding_limit_n,
                                              double g_eff_pa) {
  const double reach = 1.0 - 16.0 * g_eff_pa * contact_radius_m * displacement_m / (3.0 * sliding_limit_n);
  return reach <= 0.0 ? sliding_limit_n : sliding_limit_n * (1.0 - reach * std::sqrt(reach));
}

/// Rayleigh time t_R = πR√(ρ/G)/(0.1631ν + 0.8766) of a sphere  [s] (G = E/(2(1+ν))).
double rayleigh_time(double radius_m, double density_kg_m3, double youngs_pa, double poisson);

}  // namespace auger::dem
