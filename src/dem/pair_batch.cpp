// Hertz–Mindlin and JKR–Mindlin contacts several pairs at once: the lane loops below are evaluate_contact
// (contact_model.hpp) for a Hertz normal law (Hertz 1882; Johnson, Contact Mechanics 1985, §4.2) or JKR (Johnson,
// Kendall & Roberts 1971, the contact radius from the overlap by the same safeguarded Newton solve), restitution
// damping on the elastic stiffness and the `mindlin` spring (Mindlin 1949) with the Coulomb cap, written
// branch-free so that the compiler vectorises them. Built with -fno-math-errno -fno-trapping-math
// (src/dem/CMakeLists.txt): sqrt stays IEEE-exact, only errno and the ban on speculating an operation go, which
// is what lets the loops vectorise. No fused multiply–add is enabled in any variant, so every lane rounds as the
// scalar code does.
#include "auger/dem/pair_batch.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>

namespace auger::dem::detail {

BatchLaw batch_law(const PairModel& model) noexcept {
  if (model.choice.tangential != TangentialLaw::mindlin) return BatchLaw::none;
  if (model.choice.rolling != RollingLaw::none && model.rolling_friction > 0.0) return BatchLaw::none;
  // evaluate_contact takes the cohesive branch exactly when model.cohesive() (JKR with γ > 0).
  return model.cohesive() ? BatchLaw::jkr_mindlin : BatchLaw::hertz_mindlin;
}

BatchConstants batch_constants(const PairModel& model, double dt_s) noexcept {
  BatchConstants c;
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
  return c;
}

namespace {

#if defined(__GNUC__)
#define AUGER_BATCH_INLINE inline __attribute__((always_inline))
#else
#define AUGER_BATCH_INLINE inline
#endif

// Unit normal, relative contact-point velocity and levers of lane l (force_pass's evaluate_pair).
struct LaneKinematics {
  double nx, ny, nz, ux, uy, uz, overlap, lever_i, lever_j;
};
AUGER_BATCH_INLINE LaneKinematics lane_normal_and_velocity(const PairBatch& b, std::size_t l, double dist,
                                                           double contact_distance) noexcept {
  LaneKinematics k;
  const double inverse_dist = 1.0 / dist;
  k.nx = b.dx[l] * inverse_dist;
  k.ny = b.dy[l] * inverse_dist;
  k.nz = b.dz[l] * inverse_dist;
  k.overlap = contact_distance - dist;
  k.lever_i = b.radius_i[l] - 0.5 * k.overlap;
  k.lever_j = b.radius_j[l] - 0.5 * k.overlap;
  const double sx = b.wix[l] * k.lever_i + b.wjx[l] * k.lever_j;
  const double sy = b.wiy[l] * k.lever_i + b.wjy[l] * k.lever_j;
  const double sz = b.wiz[l] * k.lever_i + b.wjz[l] * k.lever_j;
  k.ux = b.dvx[l] - (sy * k.nz - sz * k.ny);
  k.uy = b.dvy[l] - (sz * k.nx - sx * k.nz);
  k.uz = b.dvz[l] - (sx * k.ny - sy * k.nx);
  return k;
}

// Damping, the Mindlin spring with its Coulomb cap, the force on i and the lever torques, from the normal law's
// result (evaluate_contact after the normal law, through the same kernels).
template <bool Cohesive, bool ThorntonCap>
AUGER_BATCH_INLINE void lane_damping_tangential_and_output(const BatchConstants& c, PairBatch& b, std::size_t l,
                                                           const LaneKinematics& k, double m_eff, double r_eff,
                                                           const contact::NormalForce& normal) noexcept {
  const Vec3 n{k.nx, k.ny, k.nz}, u{k.ux, k.uy, k.uz};
  const double a = normal.contact_radius_m;
  const double v_n = dot(u, n);
  const double eta_n = contact::normal_damping_coefficient(c.damping_prefactor, c.two_e_eff_pa, a, m_eff);
  const double f_n = normal.elastic_n - eta_n * v_n;
  const double cap_normal =
      contact::friction_cap_normal(normal, Cohesive, ThorntonCap, c.cap_offset_per_radius, r_eff);
  Vec3 spring = contact::rotated_onto_tangent_plane(Vec3{b.spring_x[l], b.spring_y[l], b.spring_z[l]}, n);
  const Vec3 v_t = u - n * v_n;
  const Vec3 f_t = contact::mindlin_spring_force(spring, v_t, c.dt_s, c.eight_g_eff_pa * a,
                                                 eta_n * c.tangential_damping_factor, c.friction * cap_normal);
  b.spring_x[l] = spring.x;
  b.spring_y[l] = spring.y;
  b.spring_z[l] = spring.z;
  // Force on i, and the torques −l_i n × F_t and −l_j n × F_t.
  const Vec3 f = n * f_n + f_t;
  b.fx[l] = f.x;
  b.fy[l] = f.y;
  b.fz[l] = f.z;
  const Vec3 q = cross(n, f_t);
  b.tix[l] = q.x * -k.lever_i;
  b.tiy[l] = q.y * -k.lever_i;
  b.tiz[l] = q.z * -k.lever_i;
  b.tjx[l] = q.x * -k.lever_j;
  b.tjy[l] = q.y * -k.lever_j;
  b.tjz[l] = q.z * -k.lever_j;
}

AUGER_BATCH_INLINE void hertz_mindlin_lanes(const BatchConstants& c, PairBatch& b, std::size_t count) noexcept {
#pragma omp simd
  for (std::size_t l = 0; l < count; ++l) {
    // R* = r_i r_j/(r_i + r_j), m* = m_i m_j/(m_i + m_j) from one shared division, as evaluate_pair.
    const double dist = std::sqrt(b.dist2[l]);
    const double ri = b.radius_i[l], rj = b.radius_j[l], mi = b.mass_i[l], mj = b.mass_j[l];
    const double contact_distance = ri + rj;
    const LaneKinematics k = lane_normal_and_velocity(b, l, dist, contact_distance);
    const double mass_sum = mi + mj;
    const double radius_product = ri * rj;
    const double inverse_sums = 1.0 / (contact_distance * mass_sum);
    const double r_eff = radius_product * mass_sum * inverse_sums;
    const double m_eff = mi * mj * contact_distance * inverse_sums;
    // Hertz; no contact (history reset) at δ <= 0.
    b.state[l] = contact::hertz_state(k.overlap);
    const contact::NormalForce normal = contact::hertz_normal(k.overlap, r_eff, c.four_thirds_e_eff_pa);
    lane_damping_tangential_and_output<false, true>(c, b, l, k, m_eff, r_eff, normal);
  }
}

// JKR force 4E*a³/(3R*) − 4√(πγE*)a^{3/2} from the solved √a, the friction cap (Thornton's offset or the
// repulsive part), damping and the tangential spring.
template <bool ThorntonCap>
AUGER_BATCH_INLINE void jkr_force_lanes(const BatchConstants& c, PairBatch& b, std::size_t count) noexcept {
#pragma omp simd
  for (std::size_t l = 0; l < count; ++l) {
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
    lane_damping_tangential_and_output<true, ThorntonCap>(c, b, l, k, m_eff, b.r_eff[l], normal);
  }
}

AUGER_BATCH_INLINE void jkr_mindlin_lanes(const BatchConstants& c, PairBatch& b, std::size_t count) noexcept {
  // 1. The state of each lane and the start of the Newton solve on x = √a (jkr_sqrt_contact_radius).
  std::int64_t any_fallback = 0;
#pragma omp simd reduction(| : any_fallback)
  for (std::size_t l = 0; l < count; ++l) {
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
    for (std::size_t l = 0; l < count; ++l) {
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
    for (std::size_t l = 0; l < count; ++l) {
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
  // 3. JKR force, friction cap, damping and the tangential spring (one loop per cap: no branch inside).
  if (c.thornton_cap) {
    jkr_force_lanes<true>(c, b, count);
  } else {
    jkr_force_lanes<false>(c, b, count);
  }
}

#if defined(__GNUC__) && defined(__x86_64__)
__attribute__((target("avx2"))) void hertz_mindlin_lanes_avx2(const BatchConstants& c, PairBatch& b,
                                                              std::size_t count) noexcept {
  hertz_mindlin_lanes(c, b, count);
}
__attribute__((target("avx2"))) void jkr_mindlin_lanes_avx2(const BatchConstants& c, PairBatch& b,
                                                            std::size_t count) noexcept {
  jkr_mindlin_lanes(c, b, count);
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

void evaluate_hertz_mindlin_batch(const BatchConstants& constants, PairBatch& batch, std::size_t count) noexcept {
#if defined(__GNUC__) && defined(__x86_64__)
  if (processor_has_avx2()) {
    hertz_mindlin_lanes_avx2(constants, batch, count);
    return;
  }
#endif
  hertz_mindlin_lanes(constants, batch, count);
}

void evaluate_jkr_mindlin_batch(const BatchConstants& constants, PairBatch& batch, std::size_t count) noexcept {
#if defined(__GNUC__) && defined(__x86_64__)
  if (processor_has_avx2()) {
    jkr_mindlin_lanes_avx2(constants, batch, count);
    return;
  }
#endif
  jkr_mindlin_lanes(constants, batch, count);
}

}  // namespace auger::dem::detail
