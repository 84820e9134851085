#pragma once
// Contact model composed per material pair from typed slots {normal, damping, tangential, rolling}, validated
// when it is built, and the inline pair evaluation used in the force loop (no allocation, no virtual call).
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>

#include "auger/dem/contact/kernels.hpp"
#include "auger/dem/contact_laws.hpp"
#include "auger/dem/vec3.hpp"

namespace auger::dem {

/// Bulk properties of one material (particles or a wall). A wall material's density is unused.
struct Material {
  std::string name;
  double density_kg_m3 = 0.0;
  double youngs_modulus_pa = 0.0;
  double poisson_ratio = 0.0;
};

/// Interaction coefficients of one material pair.
struct InteractionProperties {
  double restitution = 0.5;             ///< coefficient of restitution e in (0, 1]
  double friction = 0.5;                ///< Coulomb (static) friction coefficient μ_s >= 0
  double rolling_friction = 0.0;        ///< rolling friction coefficient μ_r >= 0 (dimensionless)
  double surface_energy_j_m2 = 0.0;     ///< JKR surface energy per surface γ >= 0 (work of adhesion w = 2γ)
  double rolling_damping_ratio = 0.3;   ///< EPSD viscous rolling damping ratio η_r (Ai et al. 2011), >= 0
};

/// Normal elastic law.
enum class NormalLaw { hertz, jkr };
/// Normal (and tangential) viscous damping.
enum class DampingLaw {
  none,
  /// −2√(5/6)β√(S m*)·v with S the elastic stiffness from the contact radius (2E*a normal, 8G*a tangential):
  /// finite for every JKR state including negative overlaps. Default.
  restitution_elastic,
  /// The same coefficient with S built from the overlap, 2E*√(R*δ): needs δ > 0, so it cannot be paired with
  /// JKR (the model is rejected when built).
  restitution_overlap,
};
/// Tangential law.
enum class TangentialLaw {
  none,
  /// Spring of the no-slip stiffness 8G*a on the accumulated displacement ξ, F_t = −8G*a·ξ, Coulomb cap. Fast;
  /// right in gross sliding, wrong in micro-slip (docs/dem.md, "Oblique impact"). Default.
  mindlin,
  /// Mindlin–Deresiewicz partial slip: incremental ΔT = 8G*a·θ·Δδ with θ from the loading / unloading /
  /// reloading branch, rescaled while the contact shrinks (Thornton & Yin 1991; Thornton, Cummins & Cleary 2011).
  mindlin_deresiewicz,
};
/// Rolling resistance (Ai, Chen, Rotter & Ooi, Powder Technol. 206 (2011) 269).
enum class RollingLaw {
  none,
  /// Model A: τ_i = −μ_r R* F_n ω̂_rel, equal and opposite on the pair.
  constant_torque,
  /// Model C, elastic–plastic spring–dashpot.
  epsd,
  /// EDEM's "standard" rolling friction (the reference study's eq. 9): each particle gets τ_k = −μ_r F_n R_k ω̂_k
  /// from its own radius and spin, not from the relative rolling (not equal and opposite; applied by the engine).
  own_spin,
};
/// Normal force that caps friction (and rolling) in a cohesive contact.
enum class FrictionCap {
  /// μ·(F_n + 2F_c), F_c = 3πγR* (Thornton 1991; Thornton & Yin 1991): positive on the whole JKR branch. Default.
  thornton_offset,
  /// μ·(repulsive part 4E*a³/(3R*)) as EDEM documents it.
  repulsive_part,
};

/// The slot choices of a contact model.
struct ContactModelChoice {
  NormalLaw normal = NormalLaw::hertz;
  DampingLaw damping = DampingLaw::restitution_elastic;
  TangentialLaw tangential = TangentialLaw::mindlin;
  RollingLaw rolling = RollingLaw::none;
  JkrBreakOff break_off = JkrBreakOff::displacement_controlled;
  FrictionCap friction_cap = FrictionCap::thornton_offset;
};

/// A validated model for one material pair with the pair constants precomputed.
struct PairModel {
  ContactModelChoice choice;
  double e_eff_pa = 0.0;        ///< E*
  double g_eff_pa = 0.0;        ///< G*
  double beta = 0.0;            ///< restitution damping ratio (<= 0); 0 when damping is none
  double friction = 0.0;        ///< μ_s
  double rolling_friction = 0.0;  ///< μ_r
  double gamma_j_m2 = 0.0;      ///< γ (0 for Hertz)
  double rolling_damping_ratio = 0.0;
  double break_off_over_scale = 0.0;  ///< δ_break / X (<= 0), X = (π²γ²R*/E*²)^{1/3}
  // Constants of the force loop, precomputed by build_pair_model (a hand-made PairModel leaves them 0 and must
  // not be passed to evaluate_contact).
  double damping_prefactor = 0.0;        ///< −2√(5/6)·β (>= 0): η = prefactor·√(S·m*)
  double tangential_damping_factor = 0.0;  ///< √(8G*/(2E*)) = η_t/η_n at the same contact radius
  double jkr_c = 0.0;                    ///< c = √(4πγ/E*) of δ = a²/R* − c√a  [m^{1/2}]
  double jkr_turn_coefficient = 0.0;     ///< (c/4)^{1/3}: √a at the turning point = coefficient·R*^{1/3}
  double jkr_adhesion_coefficient = 0.0;  ///< 4√(πγE*): adhesive force = coefficient·a^{3/2}  [N/m^{3/2}]
  double break_off_coefficient = 0.0;    ///< δ_break = coefficient·R*^{1/3} (<= 0)  [m^{2/3}]
  double cap_offset_per_radius = 0.0;    ///< 2F_c/R* = 6πγ for the Thornton friction cap  [N/m]
  double four_thirds_e_eff_pa = 0.0;     ///< (4/3)·E*: Hertz (4/3)E*·a·δ, JKR repulsive part (4/3)E*·a³/R*
  double two_e_eff_pa = 0.0;             ///< 2E*, the normal stiffness 2E*a
  double eight_g_eff_pa = 0.0;           ///< 8G*, the tangential stiffness 8G*a

  bool cohesive() const noexcept { return choice.normal == NormalLaw::jkr && gamma_j_m2 > 0.0; }
  /// Overlap at which the contact breaks (<= 0) for effective radius R*  [m].
  double break_off_overlap(double r_eff_m) const noexcept {
    return cohesive() ? break_off_over_scale * jkr_separation_scale(r_eff_m, e_eff_pa, gamma_j_m2) : 0.0;
  }
};

/// Builds and validates the model of one material pair. Throws InputError naming `where` (e.g. the pair's
/// materials) for an incompatible slot combination or an out-of-range coefficient.
PairModel build_pair_model(const ContactModelChoice& choice, const Material& material_i, const Material& material_j,
                           const InteractionProperties& properties, std::string_view where);

/// Per-contact state kept between steps, keyed by the pair of persistent particle ids (or particle, wall, patch).
/// Every field is listed in `for_each_history_field` (checkpoints serialise through it) and oriented vectors
/// change sign in `reversed_orientation`.
struct ContactHistory {
  /// `mindlin`: accumulated tangential displacement ξ [m] (F_t,spring = −S_t ξ); `mindlin_deresiewicz`: the
  /// tangential load T [N] (F_t,elastic = −T).
  Vec3 tangential_spring_m;
  Vec3 rolling_spring_torque_nm;   ///< EPSD spring torque M_k on particle i
  std::uint32_t touching = 0;      ///< 1 while a JKR contact exists (formed at δ >= 0, kept to break-off)
  /// `mindlin_deresiewicz`: the branch, a MindlinDeresiewiczStage value.
  std::uint32_t tangential_stage = 0;
  /// Last contact radius: JKR warm start; a_old of the `mindlin_deresiewicz` rescaling (Hertz too there)  [m].
  double contact_radius_m = 0.0;
  Vec3 turning_load_n;             ///< `mindlin_deresiewicz`: turning-point load T*  [N]
  Vec3 second_turning_load_n;      ///< `mindlin_deresiewicz`: second turning-point load T**  [N]
};

/// Calls `visit(name, field)` for every field of a contact history, in a fixed order (Vec3&, std::uint32_t&
/// or double&): the one place that lists them, for checkpoint writers and readers.
template <class History, class Visitor>
void for_each_history_field(History& h, Visitor&& visit) {
  visit("tangential_spring", h.tangential_spring_m);
  visit("rolling_spring_torque", h.rolling_spring_torque_nm);
  visit("touching", h.touching);
  visit("tangential_stage", h.tangential_stage);
  visit("contact_radius", h.contact_radius_m);
  visit("turning_load", h.turning_load_n);
  visit("second_turning_load", h.second_turning_load_n);
}

/// True when the history carries no state (a default-constructed one), so it need not be stored.
inline bool history_is_empty(const ContactHistory& h) noexcept {
  return h.touching == 0 && h.tangential_stage == 0 && norm2(h.tangential_spring_m) == 0.0 &&
         norm2(h.rolling_spring_torque_nm) == 0.0 && norm2(h.turning_load_n) == 0.0 &&
         norm2(h.second_turning_load_n) == 0.0;
}

/// The same history seen from the other particle of the pair (oriented vectors change sign).
inline ContactHistory reversed_orientation(ContactHistory h) noexcept {
  h.tangential_spring_m = -h.tangential_spring_m;
  h.rolling_spring_torque_nm = -h.rolling_spring_torque_nm;
  h.turning_load_n = -h.turning_load_n;
  h.second_turning_load_n = -h.second_turning_load_n;
  return h;
}

/// Kinematics of one contact as the force loop sees it (i is the particle, j the other particle or the wall).
struct ContactKinematics {
  Vec3 normal;                       ///< unit normal from j to i
  double overlap_m = 0.0;            ///< R_i + R_j − distance (sphere–wall: R_i − distance)
  double r_eff_m = 0.0;
  double m_eff_kg = 0.0;
  Vec3 velocity_m_s;                 ///< velocity of i's contact point relative to j's (rotation included)
  Vec3 angular_velocity_rad_s;       ///< ω_i − ω_j
  double rolling_inertia_kg_m2 = 0.0;  ///< I_r for EPSD damping: 1/I_r = Σ 1/(I_k + m_k r_k²)
  double cbrt_r_eff = 0.0;           ///< R*^{1/3} when the caller knows it (JKR), else 0 (computed)
  double inverse_r_eff_per_m = 0.0;  ///< 1/R* when the caller knows it (JKR), else 0 (computed)
};

/// Force and rolling torque on i from one contact; j receives the opposite.
struct ContactForce {
  Vec3 force_n;             ///< total force on i (normal + tangential)
  Vec3 tangential_force_n;  ///< tangential part, for the torque −r_i n × F_t
  Vec3 rolling_torque_nm;   ///< rolling resistance torque on i
  double normal_force_n = 0.0;  ///< signed normal force (positive repulsive), damping included
  double rolling_force_n = 0.0;  ///< μ_r F_n for RollingLaw::own_spin (torque on particle k: −F·R_k·ω̂_k)
};

/// Evaluates one contact, updating its history. Returns false (history reset, force zero) when there is no
/// contact. `dt_s` is the time step used to integrate the springs.
#if defined(__GNUC__)
#define AUGER_DEM_ALWAYS_INLINE [[gnu::always_inline]]
#else
#define AUGER_DEM_ALWAYS_INLINE
#endif
/// (Always inlined: in the force loops the compiler then keeps the kinematics in registers and drops the
/// branches on slots the model does not use.)
AUGER_DEM_ALWAYS_INLINE inline bool evaluate_contact(const PairModel& model, const ContactKinematics& k, double dt_s,
                                                     ContactHistory& history, ContactForce& out) {
  // The composition of the slot kernels (contact/kernels.hpp); the batched pair kernels (pair_batch.cpp) compose
  // the same kernels for the slots they cover.
  const bool jkr = model.cohesive();
  const double previous_contact_radius = history.contact_radius_m;
  contact::NormalForce normal{};
  if (jkr) {
    const double cbrt_r = k.cbrt_r_eff > 0.0 ? k.cbrt_r_eff : std::cbrt(k.r_eff_m);
    const contact::ContactState state =
        contact::jkr_state(history.touching != 0, k.overlap_m, model.break_off_coefficient * cbrt_r);
    if (state != contact::state_contact) {
      if (state == contact::state_separated) history = ContactHistory{};
      return false;
    }
    history.touching = 1;
    // x = √a on the stable branch, warm-started from the last step's radius (the model was validated when it
    // was built: no argument checks).
    const double inverse_r = k.inverse_r_eff_per_m > 0.0 ? k.inverse_r_eff_per_m : 1.0 / k.r_eff_m;
    const double x = jkr_sqrt_contact_radius(k.overlap_m, k.r_eff_m, inverse_r, model.jkr_c,
                                             model.jkr_turn_coefficient * cbrt_r, history.contact_radius_m);
    normal = contact::jkr_normal(x, inverse_r, model.four_thirds_e_eff_pa, model.jkr_adhesion_coefficient);
    history.contact_radius_m = normal.contact_radius_m;
  } else {
    if (contact::hertz_state(k.overlap_m) != contact::state_contact) {
      history = ContactHistory{};
      return false;
    }
    normal = contact::hertz_normal(k.overlap_m, k.r_eff_m, model.four_thirds_e_eff_pa);
  }
  const double a = normal.contact_radius_m;
  const Vec3& n = k.normal;
  const double v_n = dot(k.velocity_m_s, n);
  // Restitution damping on the elastic stiffness S_n = 2E*a; the tangential coefficient on S_t = 8G*a is the
  // normal one times √(S_t/S_n).
  const double eta_n = contact::normal_damping_coefficient(model.damping_prefactor, model.two_e_eff_pa, a, k.m_eff_kg);
  const double f_n = normal.elastic_n - eta_n * v_n;
  const double cap_normal =
      contact::friction_cap_normal(normal, jkr, model.choice.friction_cap == FrictionCap::thornton_offset,
                                   model.cap_offset_per_radius, k.r_eff_m);

  Vec3 f_t{};
  if (model.choice.tangential == TangentialLaw::mindlin) {
    // The stored spring rotated into the current tangent plane, keeping its length (frame-indifferent update).
    Vec3& xi = history.tangential_spring_m;
    xi = contact::rotated_onto_tangent_plane(xi, n);
    const Vec3 v_t = k.velocity_m_s - n * v_n;
    f_t = contact::mindlin_spring_force(xi, v_t, dt_s, model.eight_g_eff_pa * a, eta_n * model.tangential_damping_factor,
                                        model.friction * cap_normal);
  } else if (model.choice.tangential == TangentialLaw::mindlin_deresiewicz) {
    // Rotate the stored loads into the current tangent plane (lengths kept), then one Mindlin–Deresiewicz
    // increment with the friction-capping normal force as N (contact_laws.hpp).
    Vec3& load = history.tangential_spring_m;
    load = contact::rotated_onto_tangent_plane(load, n);
    if (history.tangential_stage != 0) {
      history.turning_load_n = contact::rotated_onto_tangent_plane(history.turning_load_n, n);
      history.second_turning_load_n = contact::rotated_onto_tangent_plane(history.second_turning_load_n, n);
    }
    const Vec3 v_t = k.velocity_m_s - n * v_n;
    const double limit = model.friction * cap_normal;
    auto stage = static_cast<MindlinDeresiewiczStage>(history.tangential_stage);
    mindlin_deresiewicz_increment(load, history.turning_load_n, history.second_turning_load_n, stage, v_t * dt_s, a,
                                  previous_contact_radius, limit, model.g_eff_pa);
    history.tangential_stage = static_cast<std::uint32_t>(stage);
    history.contact_radius_m = a;
    // Damping on the no-slip stiffness 8G*a as in the `mindlin` slot; dropped where it would exceed the cap.
    const double eta_t = eta_n * model.tangential_damping_factor;
    f_t = -load - eta_t * v_t;
    const double f_t_length2 = norm2(f_t);
    if (f_t_length2 > limit * limit) f_t *= limit / std::sqrt(f_t_length2);
  }

  Vec3 rolling{};
  out.rolling_force_n = 0.0;
  if (model.choice.rolling != RollingLaw::none && model.rolling_friction > 0.0) {
    const Vec3 omega_roll = contact::rolling_velocity(k.angular_velocity_rad_s, n);
    const double torque_limit = model.rolling_friction * k.r_eff_m * cap_normal;
    if (model.choice.rolling == RollingLaw::own_spin) {
      out.rolling_force_n = model.rolling_friction * cap_normal;  // the engine applies −F·R_k·ω̂_k per particle
    } else if (model.choice.rolling == RollingLaw::constant_torque) {
      rolling = contact::constant_rolling_torque(omega_roll, torque_limit);
    } else {
      Vec3& m_k = history.rolling_spring_torque_nm;
      m_k = contact::rotated_onto_tangent_plane(m_k, n);
      rolling = contact::epsd_rolling_torque(m_k, omega_roll, model.two_e_eff_pa * a, model.rolling_friction,
                                             k.r_eff_m, dt_s, torque_limit, model.rolling_damping_ratio,
                                             k.rolling_inertia_kg_m2);
    }
  }
  out.normal_force_n = f_n;
  out.tangential_force_n = f_t;
  out.force_n = n * f_n + f_t;
  out.rolling_torque_nm = rolling;
  return true;
}

}  // namespace auger::dem
