// Hertz– and JKR–Mindlin contacts with rolling resistance several pairs at once: the lane loops below compose the
// contact kernels (contact/kernels.hpp) as evaluate_contact (contact_model.hpp) does, for a Hertz normal law or
// JKR (the contact radius from the overlap by the same safeguarded Newton steps), restitution damping on the
// elastic stiffness, the `mindlin` spring with the Coulomb cap and rolling resistance none, constant torque or
// EPSD; the kernels are branch-free, so the compiler vectorises the loops (AUGER_INDEPENDENT_LANES, i.e. `GCC
// ivdep`, on the force loops: with `omp simd` there GCC 12 privatises the kernels' Vec3 locals into per-lane
// arrays and gives up, "no vectype"; the state and Newton loops keep `omp simd` for their reductions). Built with
// -fno-math-errno -fno-trapping-math (src/dem/CMakeLists.txt): sqrt stays IEEE-exact, only errno and the ban on
// speculating an operation go, which is what lets the loops vectorise. No fused multiply–add is enabled in any
// variant, so every lane rounds as the scalar code does.
#include "auger/dem/pair_batch.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>

namespace auger::dem::detail {

BatchLaw batch_law(const PairModel& model) noexcept {
  if (model.choice.tangential != TangentialLaw::mindlin) return BatchLaw::none;
  if (model.choice.rolling == RollingLaw::own_spin && model.rolling_friction > 0.0) return BatchLaw::none;
  // evaluate_contact takes the cohesive branch exactly when model.cohesive() (JKR with γ > 0).
  return model.cohesive() ? BatchLaw::jkr_mindlin : BatchLaw::hertz_mindlin;
}

BatchConstants batch_constants(const PairModel& model, double dt_s) noexcept {
  BatchConstants c;
  c.law = batch_law(model);
  // evaluate_contact applies rolling resistance only with μ_r > 0.
  const bool rolling = model.choice.rolling != RollingLaw::none && model.rolling_friction > 0.0;
  c.rolling = !rolling
                  ? BatchRolling::none
                  : (model.choice.rolling == RollingLaw::epsd ? BatchRolling::epsd : BatchRolling::constant_torque);
  c.four_thirds_e_eff_pa = model.four_thirds_e_eff_pa;
  c.two_e_eff_pa = model.two_e_eff_pa;
  c.eight_g_eff_pa = model.eight_g_eff_pa;
  c.damping_prefactor = model.damping_prefactor;
  c.tangential_damping_factor = model.tangential_damping_factor;
  c.friction = model.friction;
  c.dt_s = dt_s;
  c.jkr_c = model.jkr_c;
  c.jkr_turn_coefficient = model.jkr_turn_coefficient;
  c.jkr_adhesion_coefficient = model.jkr_adhesion_coefficient;
  c.break_off_coefficient = model.break_off_coefficient;
  c.cap_offset_per_radius = model.cap_offset_per_radius;
  c.thornton_cap = model.choice.friction_cap == FrictionCap::thornton_offset;
  c.rolling_friction = model.rolling_friction;
  c.rolling_damping_ratio = model.rolling_damping_ratio;
  return c;
}

namespace {

#if defined(__GNUC__)
#define AUGER_BATCH_INLINE inline __attribute__((always_inline))
#else
#define AUGER_BATCH_INLINE inline
#endif
// The lanes are independent: no loop-carried dependence for the vectoriser to fear.
#if defined(__clang__)
#define AUGER_INDEPENDENT_LANES _Pragma("clang loop vectorize(enable)")
#elif defined(__GNUC__)
#define AUGER_INDEPENDENT_LANES _Pragma("GCC ivdep")
#else
#define AUGER_INDEPENDENT_LANES
#endif

// Unit normal, relative contact-point velocity and levers of lane l (force_pass's evaluate_pair).
struct LaneKinematics {
  Vec3 n, u;
  double overlap, lever_i, lever_j;
};
AUGER_BATCH_INLINE LaneKinematics lane_normal_and_velocity(const PairBatch& b, std::size_t l, double dist,
                                                           double contact_distance) noexcept {
  LaneKinematics k;
  const double inverse_dist = 1.0 / dist;
  k.n = Vec3{b.dx[l], b.dy[l], b.dz[l]} * inverse_dist;
  k.overlap = contact_distance - dist;
  k.lever_i = b.radius_i[l] - 0.5 * k.overlap;
  k.lever_j = b.radius_j[l] - 0.5 * k.overlap;
  // (v_i − v_j) − (l_i ω_i + l_j ω_j) × n: one cross product.
  const Vec3 s = Vec3{b.wix[l], b.wiy[l], b.wiz[l]} * k.lever_i + Vec3{b.wjx[l], b.wjy[l], b.wjz[l]} * k.lever_j;
  k.u = Vec3{b.dvx[l], b.dvy[l], b.dvz[l]} - cross(s, k.n);
  return k;
}

// Damping, the Mindlin spring with its Coulomb cap, rolling resistance, the force on i and the torques, from the
// normal law's result (evaluate_contact after the normal law, through the same kernels).
template <BatchRolling Rolling, bool Cohesive, bool ThorntonCap>
AUGER_BATCH_INLINE void lane_output(const BatchConstants& c, PairBatch& b, std::size_t l, const LaneKinematics& k,
                                    double m_eff, double r_eff, const contact::NormalForce& normal) noexcept {
  const Vec3& n = k.n;
  const double a = normal.contact_radius_m;
  const double v_n = dot(k.u, n);
  const double eta_n = contact::normal_damping_coefficient(c.damping_prefactor, c.two_e_eff_pa, a, m_eff);
  const double f_n = normal.elastic_n - eta_n * v_n;
  const double cap_normal = contact::friction_cap_normal(normal, Cohesive, ThorntonCap, c.cap_offset_per_radius, r_eff);
  Vec3 spring = contact::rotated_onto_tangent_plane(Vec3{b.spring_x[l], b.spring_y[l], b.spring_z[l]}, n);
  const Vec3 v_t = k.u - n * v_n;
  const Vec3 f_t = contact::mindlin_spring_force(spring, v_t, c.dt_s, c.eight_g_eff_pa * a,
                                                 eta_n * c.tangential_damping_factor, c.friction * cap_normal);
  b.spring_x[l] = spring.x;
  b.spring_y[l] = spring.y;
  b.spring_z[l] = spring.z;
  // Force on i, and the torques −l_i n × F_t + τ_roll on i and −l_j n × F_t − τ_roll on j.
  const Vec3 f = n * f_n + f_t;
  b.fx[l] = f.x;
  b.fy[l] = f.y;
  b.fz[l] = f.z;
  const Vec3 q = cross(n, f_t);
  Vec3 torque_i = q * -k.lever_i, torque_j = q * -k.lever_j;
  if constexpr (Rolling != BatchRolling::none) {
    const Vec3 relative_spin{b.wix[l] - b.wjx[l], b.wiy[l] - b.wjy[l], b.wiz[l] - b.wjz[l]};
    const Vec3 omega_roll = contact::rolling_velocity(relative_spin, n);
    const double torque_limit = c.rolling_friction * r_eff * cap_normal;
    Vec3 rolling;
    if constexpr (Rolling == BatchRolling::constant_torque) {
      rolling = contact::constant_rolling_torque(omega_roll, torque_limit);
    } else {
      Vec3 m_k = contact::rotated_onto_tangent_plane(Vec3{b.rolling_x[l], b.rolling_y[l], b.rolling_z[l]}, n);
      rolling = contact::epsd_rolling_torque(m_k, omega_roll, c.two_e_eff_pa * a, c.rolling_friction, r_eff, c.dt_s,
                                             torque_limit, c.rolling_damping_ratio, b.rolling_inertia[l]);
      b.rolling_x[l] = m_k.x;
      b.rolling_y[l] = m_k.y;
      b.rolling_z[l] = m_k.z;
    }
    torque_i += rolling;
    torque_j -= rolling;
  }
  b.tix[l] = torque_i.x;
  b.tiy[l] = torque_i.y;
  b.tiz[l] = torque_i.z;
  b.tjx[l] = torque_j.x;
  b.tjy[l] = torque_j.y;
  b.tjz[l] = torque_j.z;
}

template <BatchRolling Rolling, bool CohesiveKinematics>
AUGER_BATCH_INLINE void hertz_lanes(const BatchConstants& c, PairBatch& b, std::size_t begin,
                                    std::size_t end) noexcept {
  AUGER_INDEPENDENT_LANES
  for (std::size_t l = begin; l < end; ++l) {
    // R* = r_i r_j/(r_i + r_j), m* = m_i m_j/(m_i + m_j) from one shared division, as evaluate_pair.
    const double dist = std::sqrt(b.dist2[l]);
    const double ri = b.radius_i[l], rj = b.radius_j[l], mi = b.mass_i[l], mj = b.mass_j[l];
    const double contact_distance = ri + rj;
    const LaneKinematics k = lane_normal_and_velocity(b, l, dist, contact_distance);
    const double mass_sum = mi + mj;
    const double radius_product = ri * rj;
    double r_eff = 0.0, m_eff = 0.0;
    if constexpr (CohesiveKinematics) {
      const double inverse_all = 1.0 / (radius_product * contact_distance * mass_sum);
      r_eff = radius_product * radius_product * mass_sum * inverse_all;
      m_eff = mi * mj * radius_product * contact_distance * inverse_all;
    } else {
      const double inverse_sums = 1.0 / (contact_distance * mass_sum);
      r_eff = radius_product * mass_sum * inverse_sums;
      m_eff = mi * mj * contact_distance * inverse_sums;
    }
    // Hertz; no contact (history reset) at δ <= 0.
    b.state[l] = contact::hertz_state(k.overlap);
    const contact::NormalForce normal = contact::hertz_normal(k.overlap, r_eff, c.four_thirds_e_eff_pa);
    lane_output<Rolling, false, true>(c, b, l, k, m_eff, r_eff, normal);
  }
}

// JKR force from the solved √a, the friction cap (Thornton's offset or the repulsive part), damping, the
// tangential spring and rolling resistance.
template <BatchRolling Rolling, bool ThorntonCap>
AUGER_BATCH_INLINE void jkr_force_lanes(const BatchConstants& c, PairBatch& b, std::size_t begin,
                                        std::size_t end) noexcept {
  AUGER_INDEPENDENT_LANES
  for (std::size_t l = begin; l < end; ++l) {
    const double dist = std::sqrt(b.dist2[l]);
    const double contact_distance = b.radius_i[l] + b.radius_j[l];
    const LaneKinematics k = lane_normal_and_velocity(b, l, dist, contact_distance);
    const double mi = b.mass_i[l], mj = b.mass_j[l];
    const double radius_product = b.radius_i[l] * b.radius_j[l];
    const double inverse_all = 1.0 / (radius_product * contact_distance * (mi + mj));
    const double m_eff = mi * mj * radius_product * contact_distance * inverse_all;
    const contact::NormalForce normal =
        contact::jkr_normal(b.sqrt_radius[l], b.inverse_r_eff[l], c.four_thirds_e_eff_pa, c.jkr_adhesion_coefficient);
    b.contact_radius[l] = normal.contact_radius_m;
    lane_output<Rolling, true, ThorntonCap>(c, b, l, k, m_eff, b.r_eff[l], normal);
  }
}

template <BatchRolling Rolling>
AUGER_BATCH_INLINE void jkr_lanes(const BatchConstants& c, PairBatch& b, std::size_t begin, std::size_t end) noexcept {
  // 1. The state of each lane (break-off included) and the start of the Newton solve on x = √a.
  std::int64_t any_fallback = 0;
#pragma omp simd reduction(| : any_fallback)
  for (std::size_t l = begin; l < end; ++l) {
    const double dist = std::sqrt(b.dist2[l]);
    const double ri = b.radius_i[l], rj = b.radius_j[l], mi = b.mass_i[l], mj = b.mass_j[l];
    const double contact_distance = ri + rj;
    const double overlap = contact_distance - dist;
    const double mass_sum = mi + mj;
    const double radius_product = ri * rj;
    // R*, 1/R* and m* from one shared division (evaluate_pair's cohesive branch).
    const double inverse_all = 1.0 / (radius_product * contact_distance * mass_sum);
    b.r_eff[l] = radius_product * radius_product * mass_sum * inverse_all;
    b.inverse_r_eff[l] = contact_distance * contact_distance * mass_sum * inverse_all;
    b.overlap[l] = overlap;
    const double cbrt_r = b.cbrt_r_eff[l];
    const contact::ContactState state =
        contact::jkr_state(b.history_touching[l] != 0, overlap, c.break_off_coefficient * cbrt_r);
    b.state[l] = state;
    const double x_turn = c.jkr_turn_coefficient * cbrt_r;
    const double guess = b.contact_radius[l];
    const double x = guess > 0.0 ? std::sqrt(guess) : 0.0;
    const bool solve = state == contact::state_contact;
    const bool fallback = solve && contact::jkr_needs_fresh_start(x, x_turn);
    b.sqrt_radius[l] = x;
    b.sqrt_turn[l] = x_turn;
    b.solving[l] = solve ? (fallback ? 2 : 1) : 0;
    any_fallback |= fallback ? 1 : 0;
  }
  // A start above the root where the last radius is no good (fresh contacts): one cube root each.
  if (any_fallback != 0) {
    for (std::size_t l = begin; l < end; ++l) {
      if (b.solving[l] != 2) continue;
      b.solving[l] = 1;
      b.sqrt_radius[l] = contact::jkr_newton_start(b.overlap[l], b.r_eff[l], c.jkr_c);
    }
  }
  // 2. Newton steps, all lanes together, each lane stopping exactly where the scalar solve stops.
  const double jkr_c = c.jkr_c;
  for (int iteration = 0; iteration < 100; ++iteration) {
    std::int64_t still = 0;
#pragma omp simd reduction(| : still)
    for (std::size_t l = begin; l < end; ++l) {
      const double x = b.sqrt_radius[l];
      const contact::JkrNewtonStep step =
          contact::jkr_newton_step(x, b.inverse_r_eff[l], jkr_c, b.overlap[l], b.sqrt_turn[l]);
      const bool active = b.solving[l] != 0;
      b.sqrt_radius[l] = active ? step.sqrt_radius : x;
      const bool go_on = active && step.go_on;
      b.solving[l] = go_on ? 1 : 0;
      still |= go_on ? 1 : 0;
    }
    if (still == 0) break;
  }
  // 3. JKR force, friction cap, damping, the tangential spring, rolling (one loop per cap: no branch inside).
  if (c.thornton_cap) {
    jkr_force_lanes<Rolling, true>(c, b, begin, end);
  } else {
    jkr_force_lanes<Rolling, false>(c, b, begin, end);
  }
}

template <BatchRolling Rolling>
AUGER_BATCH_INLINE void law_lanes(const BatchConstants& c, PairBatch& b, std::size_t begin, std::size_t end) noexcept {
  if (c.law == BatchLaw::jkr_mindlin) {
    jkr_lanes<Rolling>(c, b, begin, end);
  } else if (c.cohesive_kinematics) {
    hertz_lanes<Rolling, true>(c, b, begin, end);
  } else {
    hertz_lanes<Rolling, false>(c, b, begin, end);
  }
}

AUGER_BATCH_INLINE void rolling_lanes(const BatchConstants& c, PairBatch& b, std::size_t begin,
                                      std::size_t end) noexcept {
  switch (c.rolling) {
    case BatchRolling::none:
      law_lanes<BatchRolling::none>(c, b, begin, end);
      break;
    case BatchRolling::constant_torque:
      law_lanes<BatchRolling::constant_torque>(c, b, begin, end);
      break;
    case BatchRolling::epsd:
      law_lanes<BatchRolling::epsd>(c, b, begin, end);
      break;
  }
}

// From lane 0 (a run with one pair model, the usual case) the loops start on the arrays' alignment: a copy with
// begin = 0 known saves the vectoriser's peeling for alignment (callgrind, 20k Hertz bed: 14 % of the kernel).
AUGER_BATCH_INLINE void all_lanes(const BatchConstants& c, PairBatch& b, std::size_t begin, std::size_t end) noexcept {
  if (begin == 0) {
    rolling_lanes(c, b, 0, end);
  } else {
    rolling_lanes(c, b, begin, end);
  }
}

#if defined(__GNUC__) && defined(__x86_64__)
__attribute__((target("avx2"))) void all_lanes_avx2(const BatchConstants& c, PairBatch& b, std::size_t begin,
                                                    std::size_t end) noexcept {
  all_lanes(c, b, begin, end);
}
std::atomic<bool> baseline_only{false};  // tests: run the baseline variant on an AVX2 processor too
bool processor_has_avx2() noexcept {
  static const bool has = __builtin_cpu_supports("avx2") != 0;
  return has && !baseline_only.load(std::memory_order_relaxed);
}
#endif

}  // namespace

bool use_baseline_batch_kernels(bool baseline) noexcept {
#if defined(__GNUC__) && defined(__x86_64__)
  baseline_only.store(baseline, std::memory_order_relaxed);
  return __builtin_cpu_supports("avx2") != 0;
#else
  (void)baseline;
  return false;
#endif
}

void evaluate_pair_batch(const BatchConstants& constants, PairBatch& batch, std::size_t begin,
                         std::size_t end) noexcept {
#if defined(__GNUC__) && defined(__x86_64__)
  if (processor_has_avx2()) {
    all_lanes_avx2(constants, batch, begin, end);
    return;
  }
#endif
  all_lanes(constants, batch, begin, end);
}

}  // namespace auger::dem::detail
