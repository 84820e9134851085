// Simulation::remove_particles / remove_particles_if: counts and mass, survivors' ids and histories, the
// neighbour list after removal, trajectories unchanged by removing a particle that never interacted, bad ids.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <string>

#include "auger/core/error.hpp"
#include "auger/dem/simulation.hpp"
#include "auger/dem/walls.hpp"
#include "small_bed.hpp"

using namespace auger::dem;
using auger::dem::test_beds::SmallBedSpec;

namespace {

InteractionProperties frictional() {
  InteractionProperties props;
  props.restitution = 0.4;
  props.friction = 0.5;
  return props;
}

/// Pairs of survivors that overlap (Hertz: a contact exists iff the overlap is positive), by brute force.
std::size_t overlapping_pairs(const Simulation& sim) {
  const ParticleArrays& p = sim.particles();
  const Box& box = sim.settings().box;
  std::size_t count = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      if (norm(box.minimum_image(p.position_m[i] - p.position_m[j])) < p.radius_m[i] + p.radius_m[j]) ++count;
    }
  }
  return count;
}

}  // namespace

TEST(RemoveParticles, CountMassIdsHistoriesAndNeighbourList) {
  SmallBedSpec spec;  // 4 x 4 x 3 = 48 spheres on a floor, x and y periodic
  auto sim = test_beds::make_small_bed(SimulationSettings{}, spec, frictional());
  sim->initialize();
  while (sim->time_s() < 0.06) sim->step();  // the bed has landed: pair and wall histories exist
  const ParticleArrays& p = sim->particles();
  const std::size_t n = p.size();
  double mass_before = 0.0;
  for (double m : p.mass_kg) mass_before += m;
  // Remove the ids 3, 17, 20 and 40 (some of them touching others) and remember a surviving contact.
  const std::vector<std::uint32_t> doomed{17, 3, 40, 20, 3};  // order and a duplicate do not matter
  double doomed_mass = 0.0;
  std::map<std::uint32_t, double> mass_by_id;
  for (std::size_t i = 0; i < n; ++i) mass_by_id[p.id[i]] = p.mass_kg[i];
  for (std::uint32_t id : std::set<std::uint32_t>(doomed.begin(), doomed.end())) doomed_mass += mass_by_id[id];
  std::uint32_t keep_a = 0, keep_b = 0;
  ContactHistory kept_history;
  bool found = false;
  for (std::uint32_t a = 0; a < n && !found; ++a) {
    for (std::uint32_t b = a + 1; b < n && !found; ++b) {
      if (std::count(doomed.begin(), doomed.end(), a) || std::count(doomed.begin(), doomed.end(), b)) continue;
      const std::optional<ContactHistory> h = sim->pair_history(a, b);
      if (h.has_value() && norm2(h->tangential_spring_m) > 0.0) {
        keep_a = a;
        keep_b = b;
        kept_history = *h;
        found = true;
      }
    }
  }
  ASSERT_TRUE(found) << "no surviving contact with a tangential spring";
  bool doomed_had_contact = false;
  for (std::uint32_t other = 0; other < n; ++other) {
    const std::optional<ContactHistory> h = sim->pair_history(17, other);
    if (other != 17 && h.has_value() && !history_is_empty(*h)) doomed_had_contact = true;
  }
  ASSERT_TRUE(doomed_had_contact) << "pick a removed particle that touches another";

  EXPECT_EQ(sim->remove_particles(doomed), 4u);
  EXPECT_EQ(p.size(), n - 4);
  double mass_after = 0.0;
  for (double m : p.mass_kg) mass_after += m;
  // Mass: the sum of the survivors equals the old sum minus the removed particles' masses (round-off only).
  EXPECT_NEAR(mass_after, mass_before - doomed_mass, 1e-12 * mass_before);
  EXPECT_NEAR(sim->removed_mass_kg(), doomed_mass, 1e-15 * mass_before);
  EXPECT_EQ(sim->removed_count(), 4u);
  // Ids: the survivors are exactly the old ids minus the removed ones.
  std::set<std::uint32_t> ids(p.id.begin(), p.id.end());
  EXPECT_EQ(ids.size(), n - 4);
  for (std::uint32_t id = 0; id < n; ++id)
    EXPECT_EQ(ids.count(id), std::count(doomed.begin(), doomed.end(), id) ? 0u : 1u);
  // Histories: the survivors' contact kept its spring bit for bit; none is left for a removed id.
  const std::optional<ContactHistory> h = sim->pair_history(keep_a, keep_b);
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(h->tangential_spring_m, kept_history.tangential_spring_m);
  for (std::uint32_t other = 0; other < n; ++other) EXPECT_FALSE(sim->pair_history(17, other).has_value());
  // The list is valid: after a step every overlapping pair of survivors is an active contact.
  sim->step();
  EXPECT_EQ(sim->active_pair_contacts(), overlapping_pairs(*sim));
  while (sim->time_s() < 0.08) sim->step();
  EXPECT_EQ(sim->active_pair_contacts(), overlapping_pairs(*sim));
  // A new particle gets a fresh id: ids are never reused.
  EXPECT_EQ(sim->add_particle({1e-3, 1e-3, 0.02}, {}, 0.9e-3, 0), n);
}

TEST(RemoveParticles, RemovingAParticleThatNeverInteractedLeavesTheOthersUnchanged) {
  // Two identical beds in a box 3 lattices wide (x periodic over 0.03 m); bed A also has a sphere resting on the
  // floor at x = 0.02 m, 1 cm from the bed, added last (same ids for the bed). It is removed from A after 2500
  // steps while B rebuilds its list at the same step. The bed must then evolve bit for bit as in B: removal
  // touches nothing but the removed particle, and the lists are rebuilt at the same steps.
  SmallBedSpec spec;
  SimulationSettings settings;
  settings.box = Box{{0, 0, 0}, {0.03, spec.ny * spec.spacing_m, 0.03}, {true, true, false}};
  settings.sort_every_rebuilds = 0;
  settings.time_step_s = 2e-5;
  auto a = test_beds::make_small_bed(settings, spec, frictional());
  auto b = test_beds::make_small_bed(settings, spec, frictional());
  const std::uint32_t far = a->add_particle({0.02, 0.005, 0.95e-3}, {}, 0.95e-3, 0);
  a->initialize();
  b->initialize();
  for (int step = 0; step < 2500; ++step) {  // 0.05 s: the bed has landed
    a->step();
    b->step();
  }
  EXPECT_EQ(a->remove_particles({far}), 1u);
  b->request_rebuild(false);
  for (int step = 0; step < 2000; ++step) {
    a->step();
    b->step();
  }
  ASSERT_EQ(a->particles().size(), b->particles().size());
  std::map<std::uint32_t, std::size_t> index_b;
  for (std::size_t i = 0; i < b->particles().size(); ++i) index_b[b->particles().id[i]] = i;
  for (std::size_t i = 0; i < a->particles().size(); ++i) {
    const std::size_t j = index_b.at(a->particles().id[i]);
    EXPECT_EQ(a->particles().position_m[i], b->particles().position_m[j]) << "id " << a->particles().id[i];
    EXPECT_EQ(a->particles().velocity_m_s[i], b->particles().velocity_m_s[j]) << "id " << a->particles().id[i];
    EXPECT_EQ(a->particles().angular_velocity_rad_s[i], b->particles().angular_velocity_rad_s[j]);
  }
  EXPECT_GT(a->active_pair_contacts(), 10u);  // the bed is in contact: the comparison tests something
}

TEST(RemoveParticles, SurvivorLosesTheRemovedNeighboursForce) {
  // Two touching spheres without gravity: after removing one, the other carries no force (its pair force is
  // subtracted exactly: x − x = 0), so it keeps its velocity.
  SimulationSettings settings;
  settings.box = Box{{-0.01, -0.01, -0.01}, {0.01, 0.01, 0.01}, {false, false, false}};
  settings.gravity_m_s2 = {0, 0, 0};
  Simulation sim(settings);
  const int m = sim.add_material(test_beds::soft_test_material());
  sim.set_interaction(m, m, frictional());
  const std::uint32_t left = sim.add_particle({-0.99e-3, 0, 0}, {0, 0.01, 0}, 1e-3, m);
  const std::uint32_t right = sim.add_particle({0.99e-3, 0, 0}, {}, 1e-3, m);
  sim.initialize();
  sim.step();
  ASSERT_GT(norm(sim.particles().force_n[0]), 0.0);
  sim.remove_particles({right});
  ASSERT_EQ(sim.particles().size(), 1u);
  EXPECT_EQ(sim.particles().id[0], left);
  EXPECT_EQ(norm(sim.particles().force_n[0]), 0.0);
  EXPECT_EQ(norm(sim.particles().torque_nm[0]), 0.0);
  const Vec3 v = sim.particles().velocity_m_s[0];
  sim.step();
  EXPECT_EQ(sim.particles().velocity_m_s[0], v);
}

TEST(RemoveParticles, PredicateEmptyListAndUnknownIds) {
  SmallBedSpec spec;
  auto sim = test_beds::make_small_bed(SimulationSettings{}, spec, frictional());
  sim->initialize();
  sim->step();
  const std::size_t n = sim->particles().size();
  const std::size_t rebuilds = sim->neighbor_rebuilds();
  // Nothing to remove: no rebuild, nothing changes.
  EXPECT_EQ(sim->remove_particles({}), 0u);
  EXPECT_EQ(sim->remove_particles_if([](const ParticleArrays&, std::size_t) { return false; }), 0u);
  EXPECT_EQ(sim->neighbor_rebuilds(), rebuilds);
  // Unknown id: InputError and nothing removed.
  EXPECT_THROW(sim->remove_particles({2, 1000}), auger::InputError);
  EXPECT_EQ(sim->particles().size(), n);
  // By predicate: the top layer (spheres started at z = 2.6 · 2.1 mm).
  const double cut = 2.0 * spec.layer_spacing_m;
  std::size_t above = 0;
  for (const Vec3& x : sim->particles().position_m) above += x.z > cut ? 1 : 0;
  EXPECT_EQ(above, 16u);
  EXPECT_EQ(sim->remove_particles_if([cut](const ParticleArrays& p, std::size_t i) { return p.position_m[i].z > cut; }),
            16u);
  EXPECT_EQ(sim->particles().size(), n - 16);
  for (const Vec3& x : sim->particles().position_m) EXPECT_LE(x.z, cut);
  // An id removed before is unknown now.
  const std::uint32_t gone = 47;  // last site: top layer
  EXPECT_THROW(sim->remove_particles({gone}), auger::InputError);
  // Removal before initialize(): no list yet, initialize() builds it.
  auto fresh = test_beds::make_small_bed(SimulationSettings{}, spec, frictional());
  EXPECT_EQ(fresh->remove_particles({0, 1}), 2u);
  fresh->initialize();
  fresh->run_steps(10);
  EXPECT_EQ(fresh->particles().size(), n - 2);
  // A simulation that does not keep the pair forces refuses once forces exist, naming the setting, and removes
  // nothing (before initialize() it can: there are no forces to correct).
  SimulationSettings without;
  without.keep_pair_forces = false;
  auto lean = test_beds::make_small_bed(without, spec, frictional());
  EXPECT_EQ(lean->remove_particles({0}), 1u);
  lean->initialize();
  lean->run_steps(10);
  try {
    lean->remove_particles({1});
    ADD_FAILURE() << "expected an InputError";
  } catch (const auger::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("keep_pair_forces"), std::string::npos) << e.what();
  }
  EXPECT_EQ(lean->particles().size(), n - 1);
  EXPECT_EQ(lean->removed_count(), 1u);
}
