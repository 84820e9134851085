// Hertz–Mindlin contacts several pairs at once: the lane loop below is evaluate_contact (contact_model.hpp) for
// a Hertz normal law (Hertz 1882; Johnson, Contact Mechanics 1985, §4.2), restitution damping on the elastic
// stiffness and the `mindlin` spring (Mindlin 1949) with the Coulomb cap, written branch-free so that the
// compiler vectorises it. Built with -fno-math-errno (src/dem/CMakeLists.txt): sqrt stays IEEE-exact, only the
// errno side effect goes, which is what lets it vectorise. No fused multiply–add is enabled in any variant, so
// every lane rounds as the scalar code does.
#include "auger/dem/pair_batch.hpp"

#include <cmath>

namespace auger::dem::detail {

bool batch_covers(const PairModel& model) noexcept {
  return model.choice.normal == NormalLaw::hertz && !model.cohesive() &&
         model.choice.tangential == TangentialLaw::mindlin &&
         (model.choice.rolling == RollingLaw::none || !(model.rolling_friction > 0.0));
}

HertzMindlinConstants hertz_mindlin_constants(const PairModel& model, double dt_s) noexcept {
  HertzMindlinConstants c;
  // The same products as evaluate_contact's left-to-right expressions (4.0 / 3.0 * E * a * δ, 2.0 * E * a, ...).
  c.four_thirds_e_eff_pa = 4.0 / 3.0 * model.e_eff_pa;
  c.two_e_eff_pa = 2.0 * model.e_eff_pa;
  c.eight_g_eff_pa = 8.0 * model.g_eff_pa;
  c.damping_prefactor = model.damping_prefactor;
  c.tangential_damping_factor = model.tangential_damping_factor;
  c.friction = model.friction;
  c.dt_s = dt_s;
  return c;
}

namespace {

#if defined(__GNUC__)
#define AUGER_BATCH_INLINE inline __attribute__((always_inline))
#else
#define AUGER_BATCH_INLINE inline
#endif

AUGER_BATCH_INLINE void hertz_mindlin_lanes(const HertzMindlinConstants& c, PairBatch& b, std::size_t count) noexcept {
  const double dt = c.dt_s;
#pragma omp simd
  for (std::size_t l = 0; l < count; ++l) {
    // Kinematics (force_pass's evaluate_pair): unit normal from j to i, overlap, R*, m*, contact-point velocity.
    const double dist = std::sqrt(b.dist2[l]);
    const double inverse_dist = 1.0 / dist;
    const double nx = b.dx[l] * inverse_dist, ny = b.dy[l] * inverse_dist, nz = b.dz[l] * inverse_dist;
    const double ri = b.radius_i[l], rj = b.radius_j[l], mi = b.mass_i[l], mj = b.mass_j[l];
    const double contact_distance = ri + rj;
    const double overlap = contact_distance - dist;
    const double mass_sum = mi + mj;
    const double radius_product = ri * rj;
    const double inverse_sums = 1.0 / (contact_distance * mass_sum);
    const double r_eff = radius_product * mass_sum * inverse_sums;
    const double m_eff = mi * mj * contact_distance * inverse_sums;
    const double lever_i = ri - 0.5 * overlap;
    const double lever_j = rj - 0.5 * overlap;
    const double sx = b.wix[l] * lever_i + b.wjx[l] * lever_j;
    const double sy = b.wiy[l] * lever_i + b.wjy[l] * lever_j;
    const double sz = b.wiz[l] * lever_i + b.wjz[l] * lever_j;
    const double ux = b.dvx[l] - (sy * nz - sz * ny);
    const double uy = b.dvy[l] - (sz * nx - sx * nz);
    const double uz = b.dvz[l] - (sx * ny - sy * nx);
    // Hertz: a = √(R*δ), F = (4/3)E*·a·δ; restitution damping on S_n = 2E*a.
    b.touching[l] = !(overlap <= 0.0) ? 1 : 0;
    const double a = std::sqrt(r_eff * overlap);
    const double elastic = c.four_thirds_e_eff_pa * a * overlap;
    const double v_n = ux * nx + uy * ny + uz * nz;
    const double eta_n = c.damping_prefactor * std::sqrt(c.two_e_eff_pa * a * m_eff);
    const double f_n = elastic - eta_n * v_n;
    const double cap_normal = elastic < 0.0 ? 0.0 : elastic;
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
    b.tix[l] = qx * -lever_i;
    b.tiy[l] = qy * -lever_i;
    b.tiz[l] = qz * -lever_i;
    b.tjx[l] = qx * -lever_j;
    b.tjy[l] = qy * -lever_j;
    b.tjz[l] = qz * -lever_j;
  }
}

#if defined(__GNUC__) && defined(__x86_64__)
__attribute__((target("avx2"))) void hertz_mindlin_lanes_avx2(const HertzMindlinConstants& c, PairBatch& b,
                                                               std::size_t count) noexcept {
  hertz_mindlin_lanes(c, b, count);
}
bool processor_has_avx2() noexcept {
  static const bool has = __builtin_cpu_supports("avx2") != 0;
  return has;
}
#endif

}  // namespace

void evaluate_hertz_mindlin_batch(const HertzMindlinConstants& constants, PairBatch& batch, std::size_t count) noexcept {
#if defined(__GNUC__) && defined(__x86_64__)
  if (processor_has_avx2()) {
    hertz_mindlin_lanes_avx2(constants, batch, count);
    return;
  }
#endif
  hertz_mindlin_lanes(constants, batch, count);
}

}  // namespace auger::dem::detail
