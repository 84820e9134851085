// The batched Hertz–Mindlin kernel (pair_batch.hpp) against the scalar contact law, bit for bit: lane by lane
// against evaluate_contact, and a whole run through the batched force pass against the same run through the
// scalar one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "auger/dem/contact_laws.hpp"
#include "auger/dem/contact_model.hpp"
#include "auger/dem/packed_bed.hpp"  // set_dem_threads
#include "auger/dem/pair_batch.hpp"
#include "auger/dem/simulation.hpp"
#include "auger/dem/walls.hpp"
#include "small_bed.hpp"

using namespace auger::dem;

namespace {

// Equal including the sign of zero and NaN payloads (the kernel promises the scalar path's bits).
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

struct LaneCase {
  Vec3 d, dv, wi, wj, spring;
  double ri = 0.0, rj = 0.0, mi = 0.0, mj = 0.0;
  std::uint32_t touching = 0;     // JKR history
  double contact_radius_m = 0.0;  // JKR history (the Newton solve's start)
};

struct ScalarResult {
  std::int64_t state = detail::lane_untouched;
  Vec3 force, torque_i, torque_j, spring;
  double contact_radius_m = 0.0;
};

// The scalar reference: the kinematics as force_pass's evaluate_pair forms them, then evaluate_contact, then the
// lever torques.
ScalarResult scalar_pair(const PairModel& model, const LaneCase& c, double dt) {
  const double dist = std::sqrt(norm2(c.d));
  ContactKinematics kin;
  kin.normal = c.d * (1.0 / dist);
  const double contact_distance = c.ri + c.rj;
  kin.overlap_m = contact_distance - dist;
  const double mass_sum = c.mi + c.mj;
  const double radius_product = c.ri * c.rj;
  if (model.cohesive()) {
    const double inverse_all = 1.0 / (radius_product * contact_distance * mass_sum);
    kin.r_eff_m = radius_product * radius_product * mass_sum * inverse_all;
    kin.inverse_r_eff_per_m = contact_distance * contact_distance * mass_sum * inverse_all;
    kin.m_eff_kg = c.mi * c.mj * radius_product * contact_distance * inverse_all;
    kin.cbrt_r_eff = std::cbrt(kin.r_eff_m);
  } else {
    const double inverse_sums = 1.0 / (contact_distance * mass_sum);
    kin.r_eff_m = radius_product * mass_sum * inverse_sums;
    kin.m_eff_kg = c.mi * c.mj * contact_distance * inverse_sums;
  }
  const double lever_i = c.ri - 0.5 * kin.overlap_m, lever_j = c.rj - 0.5 * kin.overlap_m;
  kin.velocity_m_s = c.dv - cross(c.wi * lever_i + c.wj * lever_j, kin.normal);
  ContactHistory history;
  history.tangential_spring_m = c.spring;
  history.touching = c.touching;
  history.contact_radius_m = c.contact_radius_m;
  const ContactHistory before = history;
  ContactForce out;
  ScalarResult r;
  if (!evaluate_contact(model, kin, dt, history, out)) {
    // No force: the history either stayed as it was (JKR, not yet touched) or was reset; from an empty history
    // the two cannot be told apart.
    const bool kept = history.touching == before.touching &&
                      history.tangential_spring_m == before.tangential_spring_m &&
                      history.contact_radius_m == before.contact_radius_m;
    if (kept) {
      r.state = history_is_empty(before) ? std::int64_t{-1} : std::int64_t{detail::lane_untouched};
    } else {
      EXPECT_TRUE(history_is_empty(history));
      r.state = detail::lane_separated;
    }
    return r;
  }
  r.state = detail::lane_contact;
  r.force = out.force_n;
  const Vec3 lever_torque = cross(kin.normal, out.tangential_force_n);
  r.torque_i = lever_torque * -lever_i;
  r.torque_j = lever_torque * -lever_j;
  r.spring = history.tangential_spring_m;
  r.contact_radius_m = history.contact_radius_m;
  EXPECT_EQ(history.touching, model.cohesive() ? 1u : c.touching);
  return r;
}

struct LaneCounts {
  std::size_t compared = 0, contact = 0, sliding = 0, no_force = 0, fresh_jkr_start = 0;
};

// Random pairs around touching (from `gap_min` apart to 2 % overlapping), polydisperse, with springs fresh, in
// the tangent plane, out of it, along the normal, small and large (sticking and sliding), at dt and at dt = 0;
// JKR histories touching or not, with the last contact radius kept, stale or none. Every lane must give the
// scalar path's bits.
LaneCounts compare_lanes(const PairModel& model, double gap_max) {
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), radius(0.8e-3, 1.2e-3), gap(-0.02, gap_max);
  std::uniform_real_distribution<double> stale(0.5, 1.5);
  std::uniform_int_distribution<int> spring_kind(0, 5), radius_kind(0, 2);
  const bool jkr = model.cohesive();
  LaneCounts counts;
  for (const double dt : {3.2e-6, 0.0}) {
    for (int round = 0; round < 200; ++round) {
      detail::PairBatch batch;
      std::vector<LaneCase> cases(detail::PairBatch::kLanes - static_cast<std::size_t>(round % 7));
      for (std::size_t l = 0; l < cases.size(); ++l) {
        LaneCase& c = cases[l];
        c.ri = radius(rng);
        c.rj = radius(rng);
        c.mi = 1320.0 * 4.18879 * c.ri * c.ri * c.ri;
        c.mj = 1320.0 * 4.18879 * c.rj * c.rj * c.rj;
        Vec3 direction{unit(rng), unit(rng), unit(rng)};
        direction = direction * (1.0 / norm(direction));
        c.d = direction * ((c.ri + c.rj) * (1.0 + gap(rng)));
        c.dv = Vec3{unit(rng), unit(rng), unit(rng)} * 0.05;
        c.wi = Vec3{unit(rng), unit(rng), unit(rng)} * 50.0;
        c.wj = Vec3{unit(rng), unit(rng), unit(rng)} * 50.0;
        const Vec3 random_spring = Vec3{unit(rng), unit(rng), unit(rng)} * 1e-6;
        switch (spring_kind(rng)) {
          case 0:
            c.spring = Vec3{};
            break;  // fresh contact
          case 1:
            c.spring = random_spring - direction * dot(direction, random_spring);
            break;  // in the plane
          case 2:
            c.spring = direction * 1e-7;
            break;  // along the normal
          case 3:
            c.spring = random_spring * 1e-4;
            break;  // small: sticks
          default:
            c.spring = random_spring * 20.0;
            break;  // large: slides
        }
        if (jkr) {
          c.touching = unit(rng) > -0.5 ? 1u : 0u;
          const int kind = radius_kind(rng);
          // The radius this overlap has (solved once), a stale one, or none.
          const double r_eff = c.ri * c.rj / (c.ri + c.rj);
          const double overlap = c.ri + c.rj - norm(c.d);
          const double solved = overlap > model.break_off_overlap(r_eff)
                                    ? jkr_contact_radius_nothrow(overlap, r_eff, model.e_eff_pa, model.gamma_j_m2)
                                    : 0.0;
          c.contact_radius_m = kind == 0 || !(solved > 0.0) ? 0.0 : (kind == 1 ? solved : solved * stale(rng));
          if (c.touching == 0) c.contact_radius_m = 0.0;
        }
        batch.dx[l] = c.d.x;
        batch.dy[l] = c.d.y;
        batch.dz[l] = c.d.z;
        batch.dist2[l] = norm2(c.d);
        batch.radius_i[l] = c.ri;
        batch.radius_j[l] = c.rj;
        batch.mass_i[l] = c.mi;
        batch.mass_j[l] = c.mj;
        batch.dvx[l] = c.dv.x;
        batch.dvy[l] = c.dv.y;
        batch.dvz[l] = c.dv.z;
        batch.wix[l] = c.wi.x;
        batch.wiy[l] = c.wi.y;
        batch.wiz[l] = c.wi.z;
        batch.wjx[l] = c.wj.x;
        batch.wjy[l] = c.wj.y;
        batch.wjz[l] = c.wj.z;
        batch.spring_x[l] = c.spring.x;
        batch.spring_y[l] = c.spring.y;
        batch.spring_z[l] = c.spring.z;
        batch.history_touching[l] = c.touching;
        batch.contact_radius[l] = c.contact_radius_m;
        const double contact_distance = c.ri + c.rj, mass_sum = c.mi + c.mj, radius_product = c.ri * c.rj;
        const double inverse_all = 1.0 / (radius_product * contact_distance * mass_sum);
        batch.cbrt_r_eff[l] = std::cbrt(radius_product * radius_product * mass_sum * inverse_all);
      }
      const detail::BatchConstants constants = detail::batch_constants(model, dt);
      if (jkr) {
        detail::evaluate_jkr_mindlin_batch(constants, batch, cases.size());
      } else {
        detail::evaluate_hertz_mindlin_batch(constants, batch, cases.size());
      }
      for (std::size_t l = 0; l < cases.size(); ++l) {
        const ScalarResult r = scalar_pair(model, cases[l], dt);
        ++counts.compared;
        if (r.state != detail::lane_contact) {
          ++counts.no_force;
          if (r.state >= 0) {
            EXPECT_EQ(batch.state[l], r.state) << "lane " << l;
          } else {
            EXPECT_NE(batch.state[l], detail::lane_contact) << "lane " << l;
          }
          if (::testing::Test::HasFailure()) return counts;
          continue;
        }
        EXPECT_EQ(batch.state[l], detail::lane_contact) << "lane " << l;
        if (::testing::Test::HasFailure()) return counts;
        ++counts.contact;
        if (jkr && cases[l].contact_radius_m == 0.0) ++counts.fresh_jkr_start;
        // The Coulomb cap cut the spring down (a sliding lane; the large springs slide, the small ones stick).
        counts.sliding += norm2(r.spring) < 0.25 * norm2(cases[l].spring) ? 1 : 0;
        const double lane[13] = {batch.fx[l],
                                 batch.fy[l],
                                 batch.fz[l],
                                 batch.tix[l],
                                 batch.tiy[l],
                                 batch.tiz[l],
                                 batch.tjx[l],
                                 batch.tjy[l],
                                 batch.tjz[l],
                                 batch.spring_x[l],
                                 batch.spring_y[l],
                                 batch.spring_z[l],
                                 jkr ? batch.contact_radius[l] : 0.0};
        const double scalar[13] = {r.force.x,
                                   r.force.y,
                                   r.force.z,
                                   r.torque_i.x,
                                   r.torque_i.y,
                                   r.torque_i.z,
                                   r.torque_j.x,
                                   r.torque_j.y,
                                   r.torque_j.z,
                                   r.spring.x,
                                   r.spring.y,
                                   r.spring.z,
                                   jkr ? r.contact_radius_m : 0.0};
        for (int q = 0; q < 13; ++q) {
          EXPECT_TRUE(same_bits(lane[q], scalar[q]))
              << "lane " << l << " component " << q << ": batch " << lane[q] << ", scalar " << scalar[q];
        }
        if (::testing::Test::HasFailure()) return counts;
      }
    }
  }
  return counts;
}

}  // namespace

TEST(PairBatch, HertzLanesGiveTheScalarContactLawBitForBit) {
  InteractionProperties props;
  props.restitution = 0.3;
  props.friction = 0.5;
  const Material m{"bed", 1320.0, 1.5e8, 0.25};
  const PairModel model = build_pair_model(ContactModelChoice{}, m, m, props, "test");
  ASSERT_EQ(detail::batch_law(model), detail::BatchLaw::hertz_mindlin);
  // The widest variant this processor runs, then the baseline one (SSE2 on x86-64).
  for (const bool baseline : {false, true}) {
    detail::use_baseline_batch_kernels(baseline);
    const LaneCounts counts = compare_lanes(model, 0.012);
    // Every kind of lane was met (the test would prove little otherwise).
    EXPECT_GT(counts.contact, counts.compared / 2);
    EXPECT_GT(counts.no_force, counts.compared / 10);
    EXPECT_GT(counts.sliding, counts.contact / 20);
  }
  detail::use_baseline_batch_kernels(false);
}

TEST(PairBatch, JkrLanesGiveTheScalarContactLawBitForBit) {
  // The packed-bed JKR pair (γ = 0.364 J/m²): break-off at about −0.6 % of R*, so gaps to 1.2 % meet lanes
  // beyond it, between it and touching (kept or not yet touched) and overlapping; both friction caps.
  InteractionProperties props;
  props.restitution = 0.3;
  props.friction = 0.5;
  props.surface_energy_j_m2 = 0.364;
  const Material m{"bed", 1320.0, 1.5e8, 0.25};
  for (const FrictionCap cap : {FrictionCap::thornton_offset, FrictionCap::repulsive_part}) {
    ContactModelChoice choice;
    choice.normal = NormalLaw::jkr;
    choice.friction_cap = cap;
    const PairModel model = build_pair_model(choice, m, m, props, "test");
    ASSERT_EQ(detail::batch_law(model), detail::BatchLaw::jkr_mindlin);
    for (const bool baseline : {false, true}) {
      detail::use_baseline_batch_kernels(baseline);
      const LaneCounts counts = compare_lanes(model, 0.012);
      EXPECT_GT(counts.contact, counts.compared / 2);
      EXPECT_GT(counts.no_force, counts.compared / 20);
      EXPECT_GT(counts.sliding, counts.contact / 20);
      EXPECT_GT(counts.fresh_jkr_start, counts.contact / 10);
    }
  }
  detail::use_baseline_batch_kernels(false);
}

TEST(PairBatch, BatchedForcePassMatchesTheScalarForcePassExactly) {
  // The force pass batches the own pairs of a block when one Hertz– or JKR–Mindlin model serves every pair. A
  // second material with the very same properties sends the same bed through the scalar loop: the two runs must
  // agree bit for bit (positions, velocities, spins), on one thread and on several (cross pairs, incoming
  // pairs), polydisperse (the JKR kernel's R*^{1/3} memo).
  auto run = [](bool jkr, bool two_materials, std::size_t threshold, bool keep_pair_forces = true) {
    SimulationSettings s;
    s.keep_pair_forces = keep_pair_forces;
    if (jkr) s.model.normal = NormalLaw::jkr;
    const double w = 0.012;
    s.box = Box{{0, 0, 0}, {w, w, 0.03}, {true, true, false}};
    s.parallel_threshold = threshold;
    s.sort_every_rebuilds = 1;
    InteractionProperties props;
    props.restitution = 0.4;
    props.friction = 0.5;
    if (jkr) props.surface_energy_j_m2 = 0.02;
    const test_beds::SmallBedSpec bed = test_beds::threaded_test_bed_spec(17);
    auto sim = std::make_unique<Simulation>(s);
    const int wall_material = sim->add_material(test_beds::soft_test_material());
    const int particle_material = two_materials ? sim->add_material(test_beds::soft_test_material()) : wall_material;
    sim->set_interaction(wall_material, wall_material, props);
    if (two_materials) {
      sim->set_interaction(wall_material, particle_material, props);
      sim->set_interaction(particle_material, particle_material, props);
    }
    sim->add_wall(std::make_unique<PlaneWall>(Vec3{0, 0, 0}, Vec3{0, 0, 1}, wall_material));
    test_beds::add_small_bed(*sim, bed, particle_material);
    sim->initialize();
    while (sim->time_s() < 0.05) sim->step();
    return sim;
  };
  const int default_threads = set_dem_threads(0);
  for (const bool jkr : {false, true}) {
    for (const int threads : {1, default_threads, 3}) {
      set_dem_threads(threads);
      const std::size_t threshold = threads == 1 ? std::size_t(-1) : 0;
      const auto batched = run(jkr, false, threshold);
      const auto scalar = run(jkr, true, threshold, false);  // without the own pairs' records: the same run
      EXPECT_GT(batched->neighbor_rebuilds(), 2u);
      EXPECT_GT(batched->active_pair_contacts(), 20u);
      const auto& a = batched->particles();
      const auto& b = scalar->particles();
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t i = 0; i < a.size(); ++i) {
        ASSERT_EQ(a.id[i], b.id[i]);
        EXPECT_EQ(a.position_m[i], b.position_m[i]) << "particle " << i << ", " << threads << " threads, jkr " << jkr;
        EXPECT_EQ(a.velocity_m_s[i], b.velocity_m_s[i])
            << "particle " << i << ", " << threads << " threads, jkr " << jkr;
        EXPECT_EQ(a.angular_velocity_rad_s[i], b.angular_velocity_rad_s[i]) << "particle " << i;
      }
      // The histories too (a separated pair's spring reset, the JKR state), pair by pair of persistent ids.
      std::size_t listed = 0;
      for (std::uint32_t id_a = 0; id_a < a.size(); ++id_a) {
        for (std::uint32_t id_b = id_a + 1; id_b < a.size(); ++id_b) {
          const auto ha = batched->pair_history(id_a, id_b);
          const auto hb = scalar->pair_history(id_a, id_b);
          ASSERT_EQ(ha.has_value(), hb.has_value()) << "pair " << id_a << "-" << id_b;
          if (!ha) continue;
          ++listed;
          EXPECT_EQ(ha->tangential_spring_m, hb->tangential_spring_m) << "pair " << id_a << "-" << id_b << ", "
                                                                    << threads << " threads, jkr " << jkr;
          EXPECT_EQ(ha->touching, hb->touching) << "pair " << id_a << "-" << id_b;
          EXPECT_EQ(ha->contact_radius_m, hb->contact_radius_m) << "pair " << id_a << "-" << id_b;
        }
      }
      EXPECT_EQ(listed, batched->pair_count());
    }
  }
  set_dem_threads(default_threads);
}

TEST(ForceBalance, MeasuredBlockTimesMoveTheCostTowardsTheSlowBlock) {
  // Three blocks of 4, 3 and 5 particles; the first took twice the mean, the second the mean, the third a
  // third of it: their factors are scaled by the capped corrections 1.25, 1 and 0.8.
  std::vector<double> factor(12, 1.0);
  factor[11] = 0.26;  // the lower bound 1/4 holds
  const std::vector<std::size_t> start{0, 4, 7, 12};
  detail::correct_balance_factors(factor, start, {2.0, 1.0, 1.0 / 3.0});
  // mean = (2 + 1 + 1/3) / 3 = 10/9: ratios 1.8 -> 1.25, 0.9, 0.3 -> 0.8
  for (std::size_t i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(factor[i], 1.25);
  for (std::size_t i = 4; i < 7; ++i) EXPECT_DOUBLE_EQ(factor[i], 0.9);
  for (std::size_t i = 7; i < 11; ++i) EXPECT_DOUBLE_EQ(factor[i], 0.8);
  EXPECT_DOUBLE_EQ(factor[11], 0.25);
  // Repeated, the slow block's factor saturates at 4.
  for (int k = 0; k < 20; ++k) detail::correct_balance_factors(factor, start, {2.0, 1.0, 1.0 / 3.0});
  EXPECT_DOUBLE_EQ(factor[0], 4.0);
  // Nothing measured, one block, or sizes that do not match: no change.
  const std::vector<double> before = factor;
  detail::correct_balance_factors(factor, start, {0.0, 0.0, 0.0});
  detail::correct_balance_factors(factor, {0, 12}, {1.0});
  detail::correct_balance_factors(factor, {0, 4, 13}, {1.0, 2.0});
  EXPECT_EQ(factor, before);
}
