// The batched Hertz–Mindlin kernel (pair_batch.hpp) against the scalar contact law, bit for bit: lane by lane
// against evaluate_contact, and a whole run through the batched force pass against the same run through the
// scalar one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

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
};

// The scalar reference: the kinematics as force_pass's evaluate_pair forms them, then evaluate_contact, then the
// lever torques. Returns false where evaluate_contact reports no contact.
bool scalar_pair(const PairModel& model, const LaneCase& c, double dt, Vec3& force, Vec3& torque_i, Vec3& torque_j,
                 Vec3& spring) {
  const double dist = std::sqrt(norm2(c.d));
  ContactKinematics kin;
  kin.normal = c.d * (1.0 / dist);
  const double contact_distance = c.ri + c.rj;
  kin.overlap_m = contact_distance - dist;
  const double mass_sum = c.mi + c.mj;
  const double inverse_sums = 1.0 / (contact_distance * mass_sum);
  kin.r_eff_m = c.ri * c.rj * mass_sum * inverse_sums;
  kin.m_eff_kg = c.mi * c.mj * contact_distance * inverse_sums;
  const double lever_i = c.ri - 0.5 * kin.overlap_m, lever_j = c.rj - 0.5 * kin.overlap_m;
  kin.velocity_m_s = c.dv - cross(c.wi * lever_i + c.wj * lever_j, kin.normal);
  ContactHistory history;
  history.tangential_spring_m = c.spring;
  ContactForce out;
  if (!evaluate_contact(model, kin, dt, history, out)) return false;
  force = out.force_n;
  const Vec3 lever_torque = cross(kin.normal, out.tangential_force_n);
  torque_i = lever_torque * -lever_i;
  torque_j = lever_torque * -lever_j;
  spring = history.tangential_spring_m;
  return true;
}

}  // namespace

TEST(PairBatch, LanesGiveTheScalarContactLawBitForBit) {
  // Random pairs around touching (from 1.2 % apart to 2 % overlapping), polydisperse, with springs fresh, in the
  // tangent plane, out of it, along the normal, small and large (sticking and sliding), at dt and at dt = 0.
  ContactModelChoice choice;
  InteractionProperties props;
  props.restitution = 0.3;
  props.friction = 0.5;
  const Material m{"bed", 1320.0, 1.5e8, 0.25};
  const PairModel model = build_pair_model(choice, m, m, props, "test");
  ASSERT_TRUE(detail::batch_covers(model));
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), radius(0.8e-3, 1.2e-3), gap(-0.02, 0.012);
  std::uniform_int_distribution<int> spring_kind(0, 5);
  std::size_t compared = 0, touching = 0, sliding = 0, apart = 0;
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
          case 0: c.spring = Vec3{}; break;                                            // fresh contact
          case 1: c.spring = random_spring - direction * dot(direction, random_spring); break;  // in the plane
          case 2: c.spring = direction * 1e-7; break;                                  // along the normal
          case 3: c.spring = random_spring * 1e-4; break;                              // small: sticks
          default: c.spring = random_spring * 20.0; break;                             // large: slides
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
      }
      detail::evaluate_hertz_mindlin_batch(detail::hertz_mindlin_constants(model, dt), batch, cases.size());
      for (std::size_t l = 0; l < cases.size(); ++l) {
        Vec3 force, torque_i, torque_j, spring;
        const bool contact = scalar_pair(model, cases[l], dt, force, torque_i, torque_j, spring);
        ASSERT_EQ(contact, batch.touching[l] != 0) << "lane " << l;
        ++compared;
        if (!contact) {
          ++apart;
          continue;
        }
        ++touching;
        // The Coulomb cap cut the spring down (a sliding lane; the large springs slide, the small ones stick).
        sliding += norm2(spring) < 0.25 * norm2(cases[l].spring) ? 1 : 0;
        const double lane[12] = {batch.fx[l],  batch.fy[l],  batch.fz[l],  batch.tix[l],      batch.tiy[l],
                                 batch.tiz[l], batch.tjx[l], batch.tjy[l], batch.tjz[l],      batch.spring_x[l],
                                 batch.spring_y[l], batch.spring_z[l]};
        const double scalar[12] = {force.x,    force.y,    force.z,    torque_i.x, torque_i.y, torque_i.z,
                                   torque_j.x, torque_j.y, torque_j.z, spring.x,   spring.y,   spring.z};
        for (int q = 0; q < 12; ++q) {
          ASSERT_TRUE(same_bits(lane[q], scalar[q]))
              << "lane " << l << " component " << q << ": batch " << lane[q] << ", scalar " << scalar[q];
        }
      }
    }
  }
  // Every kind of lane was met (the test would prove little otherwise).
  EXPECT_GT(touching, compared / 2);
  EXPECT_GT(apart, compared / 10);
  EXPECT_GT(sliding, touching / 20);
}

TEST(PairBatch, BatchedForcePassMatchesTheScalarForcePassExactly) {
  // The force pass batches the own pairs of a block when one Hertz–Mindlin model serves every pair. A second
  // material with the very same properties sends the same bed through the scalar loop: the two runs must agree
  // bit for bit (positions, velocities, spins), on one thread and on several (cross pairs, incoming pairs).
  auto run = [](bool two_materials, std::size_t threshold) {
    SimulationSettings s;
    const double w = 0.012;
    s.box = Box{{0, 0, 0}, {w, w, 0.03}, {true, true, false}};
    s.parallel_threshold = threshold;
    s.sort_every_rebuilds = 1;
    InteractionProperties props;
    props.restitution = 0.4;
    props.friction = 0.5;
    test_beds::SmallBedSpec bed;
    bed.nx = bed.ny = 5;
    bed.layers = 4;
    bed.spacing_m = 2.4e-3;
    bed.layer_spacing_m = 2.2e-3;
    bed.vertical_speed = true;
    bed.seed = 17;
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
  for (const int threads : {1, default_threads, 3}) {
    set_dem_threads(threads);
    const std::size_t threshold = threads == 1 ? std::size_t(-1) : 0;
    const auto batched = run(false, threshold);
    const auto scalar = run(true, threshold);
    EXPECT_GT(batched->neighbor_rebuilds(), 2u);
    EXPECT_GT(batched->active_pair_contacts(), 20u);
    const auto& a = batched->particles();
    const auto& b = scalar->particles();
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(a.id[i], b.id[i]);
      EXPECT_EQ(a.position_m[i], b.position_m[i]) << "particle " << i << ", " << threads << " threads";
      EXPECT_EQ(a.velocity_m_s[i], b.velocity_m_s[i]) << "particle " << i << ", " << threads << " threads";
      EXPECT_EQ(a.angular_velocity_rad_s[i], b.angular_velocity_rad_s[i]) << "particle " << i;
    }
  }
  set_dem_threads(default_threads);
}
