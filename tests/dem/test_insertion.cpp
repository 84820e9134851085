// Random sequential insertion: no overlaps (brute force), inside the region and the acceptance test, seeded.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "auger/dem/insertion.hpp"

using namespace auger::dem;

namespace {

std::unique_ptr<Simulation> make(std::array<bool, 3> periodic) {
  SimulationSettings s;
  s.box = Box{{0, 0, 0}, {0.02, 0.02, 0.02}, periodic};
  auto sim = std::make_unique<Simulation>(s);
  const int m = sim->add_material(Material{"m", 1000.0, 1e7, 0.3});
  sim->set_interaction(m, m, InteractionProperties{});
  return sim;
}

}  // namespace

TEST(Insertion, NoOverlapsInsideRegionAndAccepted) {
  for (bool periodic : {false, true}) {
    auto sim = make({periodic, periodic, false});
    sim->add_particle({0.01, 0.01, 0.01}, {}, 2e-3, 0);  // an existing big sphere must be respected
    InsertionRequest request;
    request.lo = {0, 0, 0};
    request.hi = {0.02, 0.02, 0.02};
    request.count = 400;
    request.radius_min_m = 0.5e-3;
    request.radius_max_m = 0.8e-3;
    request.accept = [](const Vec3& c, double) { return c.z > 0.002; };
    const std::size_t inserted = insert_random_spheres(*sim, request);
    EXPECT_EQ(inserted, 400u);
    const auto& p = sim->particles();
    const Box& box = sim->settings().box;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (i > 0) {
        EXPECT_GT(p.position_m[i].z, 0.002);
        EXPECT_GE(p.radius_m[i], 0.5e-3);
        EXPECT_LE(p.radius_m[i], 0.8e-3);
      }
      for (std::size_t j = i + 1; j < p.size(); ++j) {
        const double reach = p.radius_m[i] + p.radius_m[j];
        ASSERT_GE(norm2(box.minimum_image(p.position_m[i] - p.position_m[j])), reach * reach)
            << "overlap " << i << " " << j << " periodic " << periodic;
      }
    }
  }
  // Same seed, same spheres.
  auto a = make({false, false, false});
  auto b = make({false, false, false});
  InsertionRequest request;
  request.lo = {0, 0, 0};
  request.hi = {0.02, 0.02, 0.02};
  request.count = 50;
  request.radius_min_m = request.radius_max_m = 1e-3;
  insert_random_spheres(*a, request);
  insert_random_spheres(*b, request);
  ASSERT_EQ(a->particles().size(), b->particles().size());
  for (std::size_t i = 0; i < a->particles().size(); ++i) EXPECT_EQ(a->particles().position_m[i], b->particles().position_m[i]);
}

TEST(Insertion, OverfullRegionReturnsFewer) {
  auto sim = make({false, false, false});
  InsertionRequest request;
  request.lo = {0.009, 0.009, 0.009};
  request.hi = {0.011, 0.011, 0.011};  // room for only a handful of 1 mm spheres
  request.count = 100;
  request.radius_min_m = request.radius_max_m = 1e-3;
  request.max_attempts = 5000;
  const std::size_t inserted = insert_random_spheres(*sim, request);
  EXPECT_LT(inserted, 100u);
  EXPECT_GE(inserted, 1u);
}

// ------------------------------------------------------------------------------------------------------------
// Size distributions in insert_random_spheres; the rate-driven particle factory.
#include <numbers>
#include <string>

#include "auger/core/error.hpp"
#include "auger/dem/walls.hpp"

namespace {

constexpr double density = 1000.0;

std::unique_ptr<Simulation> make_vessel(double side) {
  SimulationSettings s;
  s.box = Box{{0, 0, 0}, {side, side, side}, {false, false, false}};
  auto sim = std::make_unique<Simulation>(s);
  const int m = sim->add_material(Material{"m", density, 1e7, 0.3});
  sim->set_interaction(m, m, InteractionProperties{});
  sim->add_wall(std::make_unique<BoxWall>(Vec3{side / 2, side / 2, side / 2}, Vec3{1, 0, 0}, Vec3{0, 1, 0},
                                          Vec3{side / 2, side / 2, side / 2}, true, m));
  return sim;
}

/// Smallest gap (surface to surface) over all particle pairs and particle–wall contacts; brute force.
double min_gap(const Simulation& sim, std::size_t first_new = 0) {
  const auto& p = sim.particles();
  double gap = std::numeric_limits<double>::infinity();
  std::vector<WallContact> out;
  for (std::size_t i = first_new; i < p.size(); ++i) {
    for (std::size_t j = 0; j < p.size(); ++j) {
      if (j == i || (j >= first_new && j < i)) continue;
      gap = std::min(gap, norm(p.position_m[i] - p.position_m[j]) - p.radius_m[i] - p.radius_m[j]);
    }
    for (std::size_t w = 0; w < sim.wall_count(); ++w) {
      out.clear();
      sim.wall(w).find_contacts(p.position_m[i], p.radius_m[i], 1.0, out);
      for (const WallContact& c : out) gap = std::min(gap, c.distance - p.radius_m[i]);
    }
  }
  return gap;
}

}  // namespace

TEST(Insertion, SizeDistributionAndWallAvoidanceInRandomFill) {
  auto sim = make_vessel(0.02);
  sim->add_wall(std::make_unique<ConeWall>(Vec3{0.01, 0.01, 0.0}, Vec3{0, 0, 1}, 0.5, 0.002, 0.009, true, 0));
  InsertionRequest request;
  request.lo = {0, 0, 0};
  request.hi = {0.02, 0.02, 0.02};
  request.count = 300;
  request.sizes = SizeDistribution::log_normal(0.6e-3, 0.3, 0.3e-3, 1.0e-3);
  request.avoid_walls = true;
  EXPECT_EQ(insert_random_spheres(*sim, request), 300u);
  for (double r : sim->particles().radius_m) {
    EXPECT_GE(r, 0.3e-3);
    EXPECT_LE(r, 1.0e-3);
  }
  EXPECT_GE(min_gap(*sim), 0.0);
}

TEST(Insertion, MassRateIsMetWithinOneParticle) {
  auto sim = make_vessel(0.04);
  RateInsertionSettings f;
  f.region = InsertionRegion::box({0.0, 0.0, 0.02}, {0.04, 0.04, 0.04});
  f.sizes = SizeDistribution::normal(1e-3, 0.2e-3, 0.6e-3, 1.4e-3);
  f.mass_kg_per_s = 2e-3;  // ≈ 470 spheres per second of mean mass 4.3e-6 kg
  f.density_kg_m3 = density;
  f.start_s = 0.1;
  f.seed = 42;
  RateInserter inserter(*sim, f);
  const double m_max = density * 4.0 / 3.0 * std::numbers::pi * std::pow(1.4e-3, 3);
  std::size_t before = 0;
  for (int k = 0; k <= 60; ++k) {
    const double t = 0.01 * k;
    const InsertionReport report = inserter.update(*sim, t);
    EXPECT_EQ(report.not_placed, 0u);
    const double target = f.mass_kg_per_s * std::max(0.0, t - f.start_s);
    const double mass = inserter.total().inserted_mass_kg;
    // Granularity of one particle: target − m_max < inserted ≤ target (1e-12 relative round-off slack).
    EXPECT_LE(mass, target * (1.0 + 1e-12)) << "t = " << t;
    EXPECT_GT(mass, target - m_max) << "t = " << t;
    // Independent sum of the masses present.
    double present = 0.0;
    for (double m : sim->particles().mass_kg) present += m;
    EXPECT_NEAR(present, mass, 1e-12 * std::max(mass, 1e-12));
    ASSERT_GE(min_gap(*sim, before), 0.0) << "t = " << t;
    before = sim->particles().size();
  }
  EXPECT_GT(inserter.total().inserted, 150u);
  for (std::size_t i = 0; i < sim->particles().size(); ++i) {
    const Vec3& c = sim->particles().position_m[i];
    const double r = sim->particles().radius_m[i];
    EXPECT_GE(c.z - r, 0.02);  // whole sphere inside the region
    EXPECT_LE(c.z + r, 0.04);
  }
}

TEST(Insertion, NumberRateIntoACylinderWhileTheBedFalls) {
  SimulationSettings s;
  s.box = Box{{-0.012, -0.012, 0.0}, {0.012, 0.012, 0.06}, {false, false, false}};
  s.time_step_s = 1e-5;  // fixed: the automatic step needs particles; t_R = 4.4e-5 s for r = 0.8 mm
  Simulation sim(s);
  const int m = sim.add_material(Material{"m", density, 1e7, 0.3});
  sim.set_interaction(m, m, InteractionProperties{});
  sim.add_wall(std::make_unique<CylinderWall>(Vec3{0, 0, 0}, Vec3{0, 0, 1}, 0.012, 0.0, 0.06, true, m));
  sim.add_wall(std::make_unique<AnnulusWall>(Vec3{0, 0, 0}, Vec3{0, 0, 1}, 0.0, 0.012, m));
  RateInsertionSettings f;
  f.region = InsertionRegion::cylinder({0, 0, 0}, {0, 0, 1}, 0.011, 0.04, 0.055);
  f.sizes = SizeDistribution::uniform(0.8e-3, 1.0e-3);
  f.particles_per_s = 2000.0;
  f.velocity_m_s = {0, 0, -0.5};
  RateInserter inserter(sim, f);
  sim.initialize();
  std::size_t before = 0;
  for (int block = 0; block < 40; ++block) {
    inserter.update(sim);
    EXPECT_GE(min_gap(sim, before), 0.0) << "t = " << sim.time_s();
    for (std::size_t i = before; i < sim.particles().size(); ++i) {
      const Vec3& c = sim.particles().position_m[i];
      const double r = sim.particles().radius_m[i];
      EXPECT_LE(std::hypot(c.x, c.y) + r, 0.011 * (1 + 1e-12));
      EXPECT_GE(c.z - r, 0.04 * (1 - 1e-12));
      EXPECT_LE(c.z + r, 0.055 * (1 + 1e-12));
    }
    EXPECT_EQ(inserter.total().inserted + inserter.total().not_placed,
              static_cast<std::size_t>(std::floor(f.particles_per_s * sim.time_s() * (1 + 1e-12))));
    before = sim.particles().size();
    sim.run_steps(100);
  }
  EXPECT_EQ(inserter.total().not_placed, 0u);
  EXPECT_GT(inserter.total().inserted, 50u);
}

TEST(Insertion, FullRegionReportsParticlesNotPlaced) {
  auto sim = make_vessel(0.02);
  RateInsertionSettings f;
  f.region = InsertionRegion::box({0.008, 0.008, 0.008}, {0.012, 0.012, 0.012});  // a few 1 mm spheres
  f.particles_per_s = 100.0;
  f.attempts_per_particle = 50;
  RateInserter inserter(*sim, f);
  inserter.update(*sim, 1.0);
  EXPECT_EQ(inserter.total().inserted + inserter.total().not_placed, 100u);
  EXPECT_GT(inserter.total().not_placed, 50u);
  EXPECT_GE(inserter.total().inserted, 1u);
  EXPECT_GE(min_gap(*sim), 0.0);
  // Same seed, same positions.
  auto other = make_vessel(0.02);
  RateInserter again(*other, f);
  again.update(*other, 1.0);
  ASSERT_EQ(other->particles().size(), sim->particles().size());
  for (std::size_t i = 0; i < sim->particles().size(); ++i) {
    EXPECT_EQ(other->particles().position_m[i], sim->particles().position_m[i]);
  }
}

TEST(Insertion, BadFactoryInputThrowsWithKeyAndValue) {
  auto sim = make_vessel(0.02);
  auto expect_error = [&](RateInsertionSettings f, const std::string& fragment) {
    try {
      RateInserter inserter(*sim, f);
      ADD_FAILURE() << "no InputError for " << fragment;
    } catch (const auger::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  RateInsertionSettings f;
  f.region = InsertionRegion::box({0, 0, 0}, {0.02, 0.02, 0.03});
  f.particles_per_s = 10.0;
  expect_error(f, "[0, 0.03] m along z, outside the simulation box [0, 0.02] m");
  f.region = InsertionRegion::cylinder({0.01, 0.01, 0.0}, {0, 0, 1}, 0.015, 0.0, 0.01);
  expect_error(f, "along x, outside the simulation box");
  f.region = InsertionRegion::box({0, 0, 0}, {0.02, 0.02, 0.02});
  f.mass_kg_per_s = 1.0;
  expect_error(f, "particles_per_s = 10, mass_kg_per_s = 1");
  f.particles_per_s = 0.0;
  expect_error(f, "density_kg_m3 = 0");
  f.density_kg_m3 = 2000.0;  // the material has 1000
  RateInserter wrong_density(*sim, f);
  try {
    wrong_density.update(*sim, 1e-3);
    ADD_FAILURE() << "no InputError for a wrong density";
  } catch (const auger::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("density_kg_m3 = 2000"), std::string::npos) << e.what();
  }
  // A particle created overlapping a wall.
  try {
    add_particle_clear_of_walls(*sim, {0.0005, 0.01, 0.01}, {}, 1e-3, 0);
    ADD_FAILURE() << "no InputError for a particle in a wall";
  } catch (const auger::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("overlaps wall 0"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("by 0.0004999"), std::string::npos) << e.what();
  }
  const std::size_t count = sim->particles().size();
  add_particle_clear_of_walls(*sim, {0.0015, 0.01, 0.01}, {}, 1e-3, 0);
  EXPECT_EQ(sim->particles().size(), count + 1);
}
