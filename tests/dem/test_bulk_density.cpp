// Fill-and-scrape bulk density: the cap-volume formula, a settled packing of monodisperse spheres in the
// random-packing range, ρ_bulk ∝ ρ_p (packing independent of the particle density), and the Brent search
// converging to the target within its tolerance.
#include <gtest/gtest.h>

#include <cmath>

#include "auger/core/error.hpp"
#include "auger/dem/bulk_density.hpp"

using namespace auger::dem;

namespace {
// Coarse soft spheres (r = 2 mm, E = 1 MPa: overlaps ~1 % of r under the few-cm pile) with low friction.
BulkDensityCase small_cup(double radius_m, double height_m) {
  BulkDensityCase c;
  c.container_radius_m = radius_m;
  c.container_height_m = height_m;
  c.particles.radius_min_m = c.particles.radius_max_m = 0.002;
  c.particles.material = Material{"spheres", 1000.0, 1e6, 0.3};
  c.contacts.wall_material = Material{"steel", 7800.0, 1e6, 0.3};
  c.contacts.particle_particle.friction = 0.1;
  c.contacts.particle_wall.friction = 0.1;
  c.pour_solid_fraction = 0.3;
  c.rayleigh_fraction = 0.3;
  return c;
}
}  // namespace

TEST(BulkDensity, SphereFractionBelowAPlane) {
  // Closed forms: half a sphere below its equatorial plane; none / all beyond ±r; a cap of height r/2 has
  // volume π (r/2)² (3r − r/2)/3 = 5πr³/24, i.e. 5/32 of the sphere.
  EXPECT_DOUBLE_EQ(sphere_fraction_below(0.0, 1.0, 0.0), 0.5);
  EXPECT_DOUBLE_EQ(sphere_fraction_below(0.0, 1.0, -1.0), 0.0);
  EXPECT_DOUBLE_EQ(sphere_fraction_below(0.0, 1.0, 2.0), 1.0);
  EXPECT_NEAR(sphere_fraction_below(0.0, 1.0, -0.5), 5.0 / 32.0, 1e-15);
  EXPECT_NEAR(sphere_fraction_below(0.0, 1.0, 0.5) + sphere_fraction_below(0.0, 1.0, -0.5), 1.0, 1e-15);
}

TEST(BulkDensity, SettledMonodispersePackingIsARandomPacking) {
  // Core of a 16 mm × 24 mm cup (the study's cup is 100 mm; a smaller one keeps the test fast): random loose to
  // close packing of spheres lies in 0.55–0.64 (Scott & Kilgour 1969; Onoda & Liniger 1990). The whole-cup value
  // is lower (ordered layers at the wall and floor, cut spheres at the rim) but still a packing (> 0.45).
  const BulkDensityCase c = small_cup(0.016, 0.024);
  const BulkDensityResult r = run_fill_and_scrape(c, 1000.0, 3);
  EXPECT_GT(r.core_packing_fraction, 0.55);
  EXPECT_LT(r.core_packing_fraction, 0.64);
  EXPECT_GT(r.packing_fraction, 0.45);
  EXPECT_LT(r.packing_fraction, r.core_packing_fraction + 0.02);
  // Bulk density = mass inside / container volume, and mass inside <= all spheres poured.
  EXPECT_NEAR(r.bulk_density_kg_m3, r.mass_inside_kg / (M_PI * 0.016 * 0.016 * 0.024), 1e-12 * r.bulk_density_kg_m3);
  EXPECT_LT(r.inside, r.poured);
}

// A 16 mm cup (R/r = 8): in a 12 mm cup (about 50 spheres) f(rho_p) jumps by several percent between neighbouring
// densities, so a change of round-off in the engine moved the search off its 1 % tolerance.
TEST(BulkDensity, SearchConvergesToTheTargetAndMatchesTheRigidSphereEstimate) {
  const BulkDensityCase c = small_cup(0.016, 0.016);
  DensitySearchOptions o;
  o.target_bulk_density_kg_m3 = 500.13;
  o.relative_tolerance = 0.01;
  o.seeds = 2;
  const DensitySearchResult r = search_particle_density(c, o);
  EXPECT_TRUE(r.converged) << "bulk " << r.bulk_density_kg_m3 << " at rho_p " << r.particle_density_kg_m3;
  EXPECT_LE(std::abs(r.bulk_density_kg_m3 - 500.13), 0.01 * 500.13);
  // Rigid spheres: ρ_p ≈ ρ_bulk/φ. The found density agrees with target/φ̄ within the seed spread plus the
  // tolerance (φ varies from pour to pour; the search used one seed).
  EXPECT_NEAR(r.particle_density_kg_m3, r.estimate_from_packing_kg_m3,
              3.0 * r.seed_sd_kg_m3 + 0.01 * r.particle_density_kg_m3 + 1e-9);
  // A bracketing search, not a grid: a handful of fill tests.
  EXPECT_LE(r.evaluations, 8);
  EXPECT_GT(r.standard_error_kg_m3, 0.0);
  EXPECT_THROW(search_particle_density(c, DensitySearchOptions{-1.0, 0.01, 2, 12, {}}), auger::InputError);
}
