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
  // The same products as evaluate_contact's left-to-right expressions (4.0 / 3.0 * E * a * δ, 2.0 * E * a, ...).
  c.four_thirds_e_eff_pa = 4.0 / 3.0 * model.e_eff_pa;
  c.two_e_eff_pa = 2.0 * model.e_eff_pa;
  c.eight_g_eff_pa = 8.0 * model.g_eff_pa;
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

// Damping, the Mindlin spring with its Coulomb cap, the force on i and the lever torques, from the contact
// radius a, the elastic normal force and the force that caps friction (evaluate_contact after the normal law).
AUGER_BATCH_INLINE void lane_damping_tangential_and_output(const BatchConstants& c, PairBatch& b, std::size_t l,
                                                           const LaneKinematics& k, double m_eff, double a,
                                                           double elastic, double cap_normal) noexcept {
  const double nx = k.nx, ny = k.ny, nz = k.nz, ux = k.ux, uy = k.uy, uz = k.uz;
  const double v_n = ux * nx + uy * ny + uz * nz;
  const double eta_n = c.damping_prefactor * std::sqrt(c.two_e_eff_pa * a * m_eff);
  const double f_n = elastic - eta_n * v_n;
  cap_normal = cap_normal < 0.0 ? 0.0 : cap_normal;
  // rotate_onto_tangent_plane (contact_laws.hpp), its early returns as selects.
  double xx = b.spring_x[l], xy = b.spring_y[l], xz = b.spring_z[l];
  const double out_of_plane = nx * xx + ny * xy + nz * xz;
  const double px = xx - nx * out_of_plane, py = xy - ny * out_of_plane, pz = xz - nz * out_of_plane;
  const double in_plane2 = px * px + py * py + pz * pz;
  const double ratio = out_of_plane * out_of_plane / in_plane2;
  const double stretch = ratio < 1e-8 ? 1.0 + 0.5 * ratio : std::sqrt(1.0 + ratio);
  const bool rotate = out_of_plane != 0.0;
  const bool rescale = in_plane2 > 0.0;
  xx = rotate ? (rescale ? px * stretch : px) : xx;
  xy = rotate ? (rescale ? py * stretch : py) : xy;
  xz = rotate ? (rescale ? pz * stretch : pz) : xz;
  // Spring increment, F_t = −8G*a ξ − η_t v_t, Coulomb cap μ·F_cap keeping only the spring that carries it.
  const double vtx = ux - nx * v_n, vty = uy - ny * v_n, vtz = uz - nz * v_n;
  const double dt = c.dt_s;
  xx += vtx * dt;
  xy += vty * dt;
  xz += vtz * dt;
  const double s_t = c.eight_g_eff_pa * a;
  const double eta_t = eta_n * c.tangential_damping_factor;
  double ftx = xx * -s_t - eta_t * vtx, fty = xy * -s_t - eta_t * vty, ftz = xz * -s_t - eta_t * vtz;
  const double limit = c.friction * cap_normal;
  const double ft2 = ftx * ftx + fty * fty + ftz * ftz;
  const bool sliding = ft2 > limit * limit;
  const double scale = limit / std::sqrt(ft2);
  ftx = sliding ? ftx * scale : ftx;
  fty = sliding ? fty * scale : fty;
  ftz = sliding ? ftz * scale : ftz;
  const double back = -1.0 / s_t;
  const bool stiff = s_t > 0.0;
  b.spring_x[l] = sliding ? (stiff ? ftx * back : 0.0) : xx;
  b.spring_y[l] = sliding ? (stiff ? fty * back : 0.0) : xy;
  b.spring_z[l] = sliding ? (stiff ? ftz * back : 0.0) : xz;
  // Force on i, and the torques −l_i n × F_t and −l_j n × F_t.
  b.fx[l] = nx * f_n + ftx;
  b.fy[l] = ny * f_n + fty;
  b.fz[l] = nz * f_n + ftz;
  const double qx = ny * ftz - nz * fty, qy = nz * ftx - nx * ftz, qz = nx * fty - ny * ftx;
  b.tix[l] = qx * -k.lever_i;
  b.tiy[l] = qy * -k.lever_i;
  b.tiz[l] = qz * -k.lever_i;
  b.tjx[l] = qx * -k.lever_j;
  b.tjy[l] = qy * -k.lever_j;
  b.tjz[l] = qz * -k.lever_j;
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
    // Hertz: a = √(R*δ), F = (4/3)E*·a·δ; no contact (history reset) at δ <= 0.
    b.state[l] = !(k.overlap <= 0.0) ? lane_contact : lane_separated;
    const double a = std::sqrt(r_eff * k.overlap);
    const double elastic = c.four_thirds_e_eff_pa * a * k.overlap;
    lane_damping_tangential_and_output(c, b, l, k, m_eff, a, elastic, elastic);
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
    const double x = b.sqrt_radius[l];
    const double a = x * x;
    b.contact_radius[l] = a;
    const double repulsive = c.four_thirds_e_eff_pa * a * a * a * b.inverse_r_eff[l];
    const double elastic = repulsive - c.jkr_adhesion_coefficient * a * x;
    const double offset_cap = elastic + c.cap_offset_per_radius * b.r_eff[l];
    const double cap_normal = ThorntonCap ? offset_cap : repulsive;
    lane_damping_tangential_and_output(c, b, l, k, m_eff, a, elastic, cap_normal);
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
    const bool untouched = b.history_touching[l] == 0 && overlap < 0.0;
    const bool separated = !untouched && overlap < c.break_off_coefficient * cbrt_r;
    b.state[l] = untouched ? lane_untouched : (separated ? lane_separated : lane_contact);
    const double x_turn = c.jkr_turn_coefficient * cbrt_r;
    const double guess = b.contact_radius[l];
    const double x = guess > 0.0 ? std::sqrt(guess) : 0.0;
    const bool fallback = !untouched && !separated && !(x >= 1.001 * x_turn);
    b.sqrt_radius[l] = x;
    b.sqrt_turn[l] = x_turn;
    b.solving[l] = (!untouched && !separated) ? (fallback ? 2 : 1) : 0;
    any_fallback |= fallback ? 1 : 0;
  }
  // A start above the root where the last radius is no good (fresh contacts): one cube root each.
  if (any_fallback != 0) {
    for (std::size_t l = 0; l < count; ++l) {
      if (b.solving[l] != 2) continue;
      b.solving[l] = 1;
      const double r = b.r_eff[l];
      b.sqrt_radius[l] = std::max(std::cbrt(2.0 * c.jkr_c * r), std::sqrt(std::sqrt(2.0 * r * std::abs(b.overlap[l]))));
    }
  }
  // 2. Newton steps, all lanes together, each lane stopping exactly where the scalar solve stops.
  const double jkr_c = c.jkr_c;
  for (int iteration = 0; iteration < 100; ++iteration) {
    std::int64_t still = 0;
#pragma omp simd reduction(| : still)
    for (std::size_t l = 0; l < count; ++l) {
      const double x = b.sqrt_radius[l], inv_r = b.inverse_r_eff[l], x_turn = b.sqrt_turn[l];
      const double x3 = x * x * x;
      const double f = x3 * x * inv_r - jkr_c * x - b.overlap[l];
      const double slope = 4.0 * x3 * inv_r - jkr_c;
      const bool flat = !(slope > 0.0);  // at the turning point to round-off: x stays
      const double inverse_slope = 1.0 / slope;
      const double correction = f * inverse_slope;
      const double step = x - correction;
      const bool clamp = step < x_turn;
      const double next = clamp ? x_turn : step;
      const double curvature_over_slope = 6.0 * x * x * inv_r * inverse_slope;
      const bool converged = !clamp && curvature_over_slope * correction * correction <= 1e-17 * x;
      const bool settled = std::abs(x - next) <= 1e-15 * x;
      const bool active = b.solving[l] != 0;
      b.sqrt_radius[l] = active && !flat ? next : x;
      const bool go_on = active && !flat && !converged && !settled;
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
