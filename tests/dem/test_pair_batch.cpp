// The batched pair kernels (pair_batch.hpp: Hertz or JKR, Mindlin, rolling none / constant torque / EPSD)
// against the scalar contact law, bit for bit: lane by lane against evaluate_contact, and whole runs through the
// batched force pass (one material, several materials with different pair models, rolling resistance) against
// the same runs through the scalar one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <random>
#include <string>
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
  Vec3 d, dv, wi, wj, spring, rolling_spring;
  double rolling_inertia = 0.0;   // EPSD
  double ri = 0.0, rj = 0.0, mi = 0.0, mj = 0.0;
  std::uint32_t touching = 0;     // JKR history
  double contact_radius_m = 0.0;  // JKR history (the Newton solve's start)
};

struct ScalarResult {
  std::int64_t state = detail::lane_untouched;
  Vec3 force, torque_i, torque_j, spring, rolling_spring;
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
  kin.angular_velocity_rad_s = c.wi - c.wj;
  kin.rolling_inertia_kg_m2 = c.rolling_inertia;
  ContactHistory history;
  history.tangential_spring_m = c.spring;
  history.rolling_spring_torque_nm = c.rolling_spring;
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
                      history.contact_radius_m == before.contact_radius_m &&
                      history.rolling_spring_torque_nm == before.rolling_spring_torque_nm;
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
  // force_pass's evaluate_pair adds the rolling torque after the lever torque.
  r.torque_i += out.rolling_torque_nm;
  r.torque_j -= out.rolling_torque_nm;
  r.spring = history.tangential_spring_m;
  r.rolling_spring = history.rolling_spring_torque_nm;
  r.contact_radius_m = history.contact_radius_m;
  EXPECT_EQ(history.touching, model.cohesive() ? 1u : c.touching);
  return r;
}

struct LaneCounts {
  std::size_t compared = 0, contact = 0, sliding = 0, no_force = 0, fresh_jkr_start = 0, rolling_capped = 0;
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
  const bool epsd = model.choice.rolling == RollingLaw::epsd;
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
        // EPSD: rolling springs from none to beyond the cap (the cap μ_r R* F_cap is ~1e-7 N m here), I_r of
        // the two spheres.
        const int rolling_kind = spring_kind(rng);
        c.rolling_spring = rolling_kind == 0 ? Vec3{} : Vec3{unit(rng), unit(rng), unit(rng)} *
                                                            (rolling_kind < 3 ? 1e-10 : 2e-5);
        const double ii = 0.4 * c.mi * c.ri * c.ri + c.mi * c.ri * c.ri, ij = 0.4 * c.mj * c.rj * c.rj + c.mj * c.rj * c.rj;
        c.rolling_inertia = ii * ij / (ii + ij);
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
        batch.rolling_x[l] = c.rolling_spring.x;
        batch.rolling_y[l] = c.rolling_spring.y;
        batch.rolling_z[l] = c.rolling_spring.z;
        batch.rolling_inertia[l] = c.rolling_inertia;
        batch.history_touching[l] = c.touching;
        batch.contact_radius[l] = c.contact_radius_m;
        const double contact_distance = c.ri + c.rj, mass_sum = c.mi + c.mj, radius_product = c.ri * c.rj;
        const double inverse_all = 1.0 / (radius_product * contact_distance * mass_sum);
        batch.cbrt_r_eff[l] = std::cbrt(radius_product * radius_product * mass_sum * inverse_all);
      }
      const detail::BatchConstants constants = detail::batch_constants(model, dt);
      // Two calls on [0, split) and [split, n), as the force pass makes one per pair model of a run.
      const std::size_t split = static_cast<std::size_t>(round) % cases.size();
      detail::evaluate_pair_batch(constants, batch, 0, split);
      detail::evaluate_pair_batch(constants, batch, split, cases.size());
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
        counts.rolling_capped += norm2(r.rolling_spring) < 0.25 * norm2(cases[l].rolling_spring) ? 1 : 0;
        const double lane[16] = {batch.fx[l],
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
                                 jkr ? batch.contact_radius[l] : 0.0,
                                 epsd ? batch.rolling_x[l] : 0.0,
                                 epsd ? batch.rolling_y[l] : 0.0,
                                 epsd ? batch.rolling_z[l] : 0.0};
        const double scalar[16] = {r.force.x,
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
                                   jkr ? r.contact_radius_m : 0.0,
                                   epsd ? r.rolling_spring.x : 0.0,
                                   epsd ? r.rolling_spring.y : 0.0,
                                   epsd ? r.rolling_spring.z : 0.0};
        for (int q = 0; q < 16; ++q) {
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
  props.rolling_friction = 0.05;
  const Material m{"bed", 1320.0, 1.5e8, 0.25};
  for (const RollingLaw rolling : {RollingLaw::none, RollingLaw::constant_torque, RollingLaw::epsd}) {
    ContactModelChoice choice;
    choice.rolling = rolling;
    const PairModel model = build_pair_model(choice, m, m, props, "test");
    ASSERT_EQ(detail::batch_law(model), detail::BatchLaw::hertz_mindlin);
    // The widest variant this processor runs, then the baseline one (SSE2 on x86-64).
    for (const bool baseline : {false, true}) {
      detail::use_baseline_batch_kernels(baseline);
      const LaneCounts counts = compare_lanes(model, 0.012);
      // Every kind of lane was met (the test would prove little otherwise).
      EXPECT_GT(counts.contact, counts.compared / 2);
      EXPECT_GT(counts.no_force, counts.compared / 10);
      EXPECT_GT(counts.sliding, counts.contact / 20);
      if (rolling == RollingLaw::epsd) {
        EXPECT_GT(counts.rolling_capped, counts.contact / 20);
      }
    }
  }
  detail::use_baseline_batch_kernels(false);
}

TEST(PairBatch, JkrLanesGiveTheScalarContactLawBitForBit) {
  // The packed-bed JKR pair (γ = 0.364 J/m²): break-off at about −0.6 % of R*, so gaps to 1.2 % meet lanes
  // beyond it, between it and touching (kept or not yet touched) and overlapping; both friction caps, every
  // batched rolling law.
  InteractionProperties props;
  props.restitution = 0.3;
  props.friction = 0.5;
  props.rolling_friction = 0.05;
  props.surface_energy_j_m2 = 0.364;
  const Material m{"bed", 1320.0, 1.5e8, 0.25};
  for (const FrictionCap cap : {FrictionCap::thornton_offset, FrictionCap::repulsive_part}) {
    for (const RollingLaw rolling : {RollingLaw::none, RollingLaw::constant_torque, RollingLaw::epsd}) {
      ContactModelChoice choice;
      choice.normal = NormalLaw::jkr;
      choice.friction_cap = cap;
      choice.rolling = rolling;
      const PairModel model = build_pair_model(choice, m, m, props, "test");
      ASSERT_EQ(detail::batch_law(model), detail::BatchLaw::jkr_mindlin);
      for (const bool baseline : {false, true}) {
        detail::use_baseline_batch_kernels(baseline);
        const LaneCounts counts = compare_lanes(model, 0.012);
        EXPECT_GT(counts.contact, counts.compared / 2);
        EXPECT_GT(counts.no_force, counts.compared / 20);
        EXPECT_GT(counts.sliding, counts.contact / 20);
        EXPECT_GT(counts.fresh_jkr_start, counts.contact / 10);
        if (rolling == RollingLaw::epsd) {
        EXPECT_GT(counts.rolling_capped, counts.contact / 20);
      }
      }
    }
  }
  detail::use_baseline_batch_kernels(false);
}

TEST(PairBatch, OwnSpinRollingAndPartialSlipTakeTheScalarLoop) {
  // What the lanes do not cover must not be sent to them.
  InteractionProperties props;
  props.rolling_friction = 0.05;
  const Material m{"bed", 1320.0, 1.5e8, 0.25};
  ContactModelChoice own_spin;
  own_spin.rolling = RollingLaw::own_spin;
  EXPECT_EQ(detail::batch_law(build_pair_model(own_spin, m, m, props, "test")), detail::BatchLaw::none);
  ContactModelChoice partial_slip;
  partial_slip.tangential = TangentialLaw::mindlin_deresiewicz;
  EXPECT_EQ(detail::batch_law(build_pair_model(partial_slip, m, m, props, "test")), detail::BatchLaw::none);
}

namespace {

// One whole-run configuration of the force-pass comparison.
struct RunCase {
  bool jkr = false;
  RollingLaw rolling = RollingLaw::none;
  bool two_materials = false;  // the particles alternate between two materials with different pair models
};

// The threaded test bed settled 0.05 s through the batched (`batched`) or the scalar force pass.
std::unique_ptr<Simulation> run_bed(const RunCase& c, bool batched, std::size_t threshold, bool keep_pair_forces) {
  SimulationSettings s;
  s.keep_pair_forces = keep_pair_forces;
  s.batched_pairs = batched;
  if (c.jkr) s.model.normal = NormalLaw::jkr;
  s.model.rolling = c.rolling;
  const double w = 0.012;
  s.box = Box{{0, 0, 0}, {w, w, 0.03}, {true, true, false}};
  s.parallel_threshold = threshold;
  s.sort_every_rebuilds = 1;
  InteractionProperties props;
  props.restitution = 0.4;
  props.friction = 0.5;
  props.rolling_friction = c.rolling == RollingLaw::none ? 0.0 : 0.1;
  if (c.jkr) props.surface_energy_j_m2 = 0.02;
  auto sim = std::make_unique<Simulation>(s);
  const int first = sim->add_material(test_beds::soft_test_material());
  sim->set_interaction(first, first, props);
  int second = first;
  if (c.two_materials) {
    // A stiffer, denser second material; the mixed pairs less cohesive and rougher, the second's own pairs
    // without cohesion (a Hertz pair among JKR ones when the law is JKR).
    second = sim->add_material(Material{"stiff", 3000.0, 2e7, 0.25});
    InteractionProperties mixed = props, own = props;
    mixed.friction = 0.7;
    mixed.restitution = 0.6;
    own.friction = 0.3;
    if (c.rolling != RollingLaw::none) mixed.rolling_friction = 0.05;
    if (c.jkr) {
      mixed.surface_energy_j_m2 = 0.01;
      own.surface_energy_j_m2 = 0.0;
    }
    sim->set_interaction(first, second, mixed);
    sim->set_interaction(second, second, own);
  }
  sim->add_wall(std::make_unique<PlaneWall>(Vec3{0, 0, 0}, Vec3{0, 0, 1}, first));
  // The threaded bed of add_small_bed, every other sphere of the second material.
  const test_beds::SmallBedSpec bed = test_beds::threaded_test_bed_spec(17);
  std::mt19937 rng(bed.seed);
  std::uniform_real_distribution<double> radius(bed.radius_min_m, bed.radius_max_m), speed(-bed.speed_m_s, bed.speed_m_s);
  int site = 0;
  for (int layer = 0; layer < bed.layers; ++layer) {
    for (int i = 0; i < bed.nx; ++i) {
      for (int j = 0; j < bed.ny; ++j) {
        const double r = radius(rng);
        const double vx = speed(rng), vy = speed(rng), vz = speed(rng);
        const Vec3 position{(i + bed.offset) * bed.spacing_m, (j + bed.offset) * bed.spacing_m,
                            (layer + bed.layer_offset) * bed.layer_spacing_m};
        sim->add_particle(position, {vx, vy, vz}, r, (site++ % 2 == 0) ? first : second);
      }
    }
  }
  sim->initialize();
  while (sim->time_s() < 0.05) sim->step();
  return sim;
}

}  // namespace

TEST(PairBatch, BatchedForcePassMatchesTheScalarForcePassExactly) {
  // The force pass batches a block's pairs when the batch kernels cover every pair model, each lane with its
  // pair's model. The same bed through the scalar loop (batched_pairs = false) must agree bit for bit
  // (positions, velocities, spins, histories), on one thread and on several (cross pairs, incoming pairs),
  // polydisperse (the JKR kernel's R*^{1/3} memo): one material, Hertz and JKR; two materials with different
  // pair models (the lanes grouped by model, a Hertz pair model among JKR ones) with rolling resistance.
  const int default_threads = set_dem_threads(0);
  const std::vector<RunCase> cases{{false, RollingLaw::none, false},
                                   {true, RollingLaw::none, false},
                                   {true, RollingLaw::constant_torque, true},
                                   {false, RollingLaw::epsd, true},
                                   {true, RollingLaw::epsd, true}};
  for (const RunCase& c : cases) {
    const bool base = c.rolling == RollingLaw::none && !c.two_materials;
    const std::vector<int> thread_counts = base ? std::vector<int>{1, default_threads, 3} : std::vector<int>{1, 3};
    for (const int threads : thread_counts) {
      set_dem_threads(threads);
      const std::size_t threshold = threads == 1 ? std::size_t(-1) : 0;
      const auto batched = run_bed(c, true, threshold, true);
      const auto scalar = run_bed(c, false, threshold, false);  // without the own pairs' records: the same run
      const std::string label = std::to_string(threads) + " threads, jkr " + std::to_string(c.jkr) + ", rolling " +
                                std::to_string(static_cast<int>(c.rolling)) + ", two materials " +
                                std::to_string(c.two_materials);
      EXPECT_GT(batched->neighbor_rebuilds(), 2u) << label;
      EXPECT_GT(batched->active_pair_contacts(), 20u) << label;
      const auto& a = batched->particles();
      const auto& b = scalar->particles();
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t i = 0; i < a.size(); ++i) {
        ASSERT_EQ(a.id[i], b.id[i]);
        EXPECT_EQ(a.position_m[i], b.position_m[i]) << "particle " << i << ", " << label;
        EXPECT_EQ(a.velocity_m_s[i], b.velocity_m_s[i]) << "particle " << i << ", " << label;
        EXPECT_EQ(a.angular_velocity_rad_s[i], b.angular_velocity_rad_s[i]) << "particle " << i << ", " << label;
      }
      // The histories too (a separated pair's spring reset, the JKR state, the EPSD spring), pair by pair of
      // persistent ids.
      std::size_t listed = 0, rolling_springs = 0;
      for (std::uint32_t id_a = 0; id_a < a.size(); ++id_a) {
        for (std::uint32_t id_b = id_a + 1; id_b < a.size(); ++id_b) {
          const auto ha = batched->pair_history(id_a, id_b);
          const auto hb = scalar->pair_history(id_a, id_b);
          ASSERT_EQ(ha.has_value(), hb.has_value()) << "pair " << id_a << "-" << id_b;
          if (!ha) continue;
          ++listed;
          EXPECT_EQ(ha->tangential_spring_m, hb->tangential_spring_m) << "pair " << id_a << "-" << id_b << ", "
                                                                    << label;
          EXPECT_EQ(ha->touching, hb->touching) << "pair " << id_a << "-" << id_b;
          EXPECT_EQ(ha->contact_radius_m, hb->contact_radius_m) << "pair " << id_a << "-" << id_b;
          EXPECT_EQ(ha->rolling_spring_torque_nm, hb->rolling_spring_torque_nm) << "pair " << id_a << "-" << id_b;
          rolling_springs += norm2(ha->rolling_spring_torque_nm) > 0.0 ? 1 : 0;
        }
      }
      EXPECT_EQ(listed, batched->pair_count());
      if (c.rolling == RollingLaw::epsd) {
        EXPECT_GT(rolling_springs, 10u) << label;
      }
      if (::testing::Test::HasFailure()) break;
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
