// Fill-and-scrape bulk density: the cap-volume formula, a settled packing of monodisperse spheres in the
// random-packing range, ρ_bulk ∝ ρ_p (packing independent of the particle density), and the Brent search
// converging to the target within its tolerance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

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

TEST(BulkDensity, FillTestReportsItsPhasesWithoutChangingTheResult) {
  // A 12 mm cup (about 50 spheres): the progress lines name each phase in order, the settling line shows the
  // simulated time and the stop level, and the test's outcome is bit-identical with and without a listener.
  const BulkDensityCase c = small_cup(0.012, 0.012);
  std::vector<std::string> lines;
  const BulkDensityResult with = run_fill_and_scrape(c, 1000.0, 5, [&](const std::string& l) { lines.push_back(l); },
                                                     0.0);
  const BulkDensityResult without = run_fill_and_scrape(c, 1000.0, 5);
  EXPECT_EQ(with.bulk_density_kg_m3, without.bulk_density_kg_m3);
  EXPECT_EQ(with.steps, without.steps);
  ASSERT_GE(lines.size(), 3u);
  EXPECT_EQ(lines.front().rfind("poured " + std::to_string(with.poured) + " spheres; settling", 0), 0u) << lines.front();
  EXPECT_NE(lines[1].find("settling: t = "), std::string::npos) << lines[1];
  EXPECT_NE(lines[1].find("settled below"), std::string::npos) << lines[1];
  EXPECT_EQ(lines.back().rfind("settled at t = ", 0), 0u) << lines.back();
  EXPECT_NE(lines.back().find("scraping"), std::string::npos);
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
  // The search stops either within the 1 % tolerance or, when the bracket is narrower than the pour-to-pour
  // noise, "within noise": then the single pour at the result scatters by that noise sd around the curve, and
  // the contract is |error| <= 2 sd (a change of round-off in the engine, 2026-12-22, gave this outcome: error
  // 6.7 kg/m^3 with sd 7.1 kg/m^3 after 4 fill tests).
  const double allowed = r.converged_within_noise ? std::max(0.01 * 500.13, 2.0 * r.search_noise_sd_kg_m3)
                                                  : 0.01 * 500.13;
  if (r.converged_within_noise) {
    EXPECT_GT(r.search_noise_sd_kg_m3, 0.0);
  }
  EXPECT_LE(std::abs(r.bulk_density_kg_m3 - 500.13), allowed)
      << r.status << ", noise sd " << r.search_noise_sd_kg_m3 << " kg/m^3, rho_p " << r.particle_density_kg_m3
      << ", " << r.evaluations << " fill tests";
  // Rigid spheres: ρ_p ≈ ρ_bulk/φ. The found density agrees with target/φ̄ within the seed spread plus the
  // tolerance (φ varies from pour to pour; the search used one seed).
  EXPECT_NEAR(r.particle_density_kg_m3, r.estimate_from_packing_kg_m3,
              3.0 * r.seed_sd_kg_m3 + 0.01 * r.particle_density_kg_m3 + 1e-9);
  // A bracketing search, not a grid: a handful of fill tests.
  EXPECT_LE(r.evaluations, 8);
  EXPECT_GT(r.standard_error_kg_m3, 0.0);
  EXPECT_FALSE(r.status.empty());
  DensitySearchOptions bad;
  bad.target_bulk_density_kg_m3 = -1.0;
  EXPECT_THROW(search_particle_density(c, bad), auger::InputError);
}

// The 12 mm cup (about 50 spheres) that the tolerance-only Brent search failed on: f(rho_p) jumps by several
// percent between neighbouring densities. The noise rule must end it converged — within the 1 % tolerance, or
// within noise with the error inside 3 sigma of the pour-to-pour noise it estimated.
TEST(BulkDensity, SearchInANoisySmallCupConvergesWithinTheNoise) {
  const BulkDensityCase c = small_cup(0.012, 0.012);
  DensitySearchOptions o;
  o.target_bulk_density_kg_m3 = 500.13;
  o.relative_tolerance = 0.01;
  o.seeds = 2;
  const DensitySearchResult r = search_particle_density(c, o);
  ASSERT_TRUE(r.converged) << r.status;
  EXPECT_EQ(r.converged_within_noise, r.status == "converged within noise");
  const double error = std::abs(r.bulk_density_kg_m3 - 500.13);
  if (r.converged_within_noise) {
    EXPECT_GT(r.search_noise_sd_kg_m3, 0.0);
    EXPECT_LE(error, 3.0 * r.search_noise_sd_kg_m3) << "noise sd " << r.search_noise_sd_kg_m3;
  } else {
    EXPECT_LE(error, 0.01 * 500.13);
  }
  EXPECT_LE(r.evaluations, 12);
}

// ---- The root-finding policy on cheap synthetic bulk(rho_p) functions (no DEM) ----
namespace {
constexpr double kPhi = 0.55;      // packing fraction of the synthetic pours
constexpr double kTarget = 500.0;  // kg/m^3
constexpr double kRoot = kTarget / kPhi;  // root of the smooth part

DensitySearchOptions policy_options(double tolerance) {
  DensitySearchOptions o;
  o.target_bulk_density_kg_m3 = kTarget;
  o.relative_tolerance = tolerance;
  o.max_evaluations = 12;
  return o;
}

// Deterministic value in [-1, 1] for an integer cell (splitmix64 finaliser): piecewise-constant "pour noise".
double cell_noise(long cell, std::uint64_t stream) {
  std::uint64_t z = static_cast<std::uint64_t>(cell) * 0x9E3779B97F4A7C15ull + stream * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return 2.0 * static_cast<double>(z >> 11) / 9007199254740992.0 - 1.0;
}
}  // namespace

TEST(DensityRootPolicy, NoiseFreeProportionalBulkIsSolvedByTheRigidSphereEstimate) {
  // bulk = phi·rho_p exactly: the first test gives phi, the second (target/phi) is the root to round-off.
  const auto r = find_particle_density_root([](double rho) { return kPhi * rho; }, policy_options(0.005));
  EXPECT_TRUE(r.within_tolerance);
  EXPECT_FALSE(r.within_noise);
  EXPECT_EQ(r.evaluated_particle_density.size(), 2u);
  EXPECT_NEAR(r.particle_density_kg_m3, kRoot, 1e-9 * kRoot);
  EXPECT_EQ(r.status, "within tolerance");
}

TEST(DensityRootPolicy, AStepLargerThanTheToleranceIsAcceptedWithinNoise) {
  // bulk jumps by 2A = 5 % of the target across the root, so no rho_p gives |bulk - target| <= 1 %:
  // |bulk - target| = |phi (rho - root) ± A| >= A = 2.5 % everywhere. A tolerance-only search (the former Brent
  // policy) can only end unconverged; the noise rule must stop once the bracket is narrower than sigma/phi.
  const double A = 0.025 * kTarget;
  auto bulk = [A](double rho) { return kPhi * rho + (rho >= kRoot ? A : -A); };
  const auto r = find_particle_density_root(bulk, policy_options(0.01));
  EXPECT_FALSE(r.within_tolerance);
  EXPECT_TRUE(r.within_noise);
  EXPECT_EQ(r.status, "converged within noise");
  // The estimated noise is the step's half height (phi_k = phi ± A/rho_k, scaled to the target): within a factor
  // 2 either way for the 4–8 points of a search (sample sd of ±1 values split unevenly between the sides).
  EXPECT_GT(r.noise_sd_kg_m3, 0.5 * A);
  EXPECT_LT(r.noise_sd_kg_m3, 2.0 * A);
  // The bracket holds the jump and is narrower than sigma/phi; the accepted point lies in it.
  EXPECT_LE(r.bracket_lo_kg_m3, kRoot);
  EXPECT_GE(r.bracket_hi_kg_m3, kRoot);
  EXPECT_LE(r.bracket_hi_kg_m3 - r.bracket_lo_kg_m3, r.noise_sd_kg_m3 / (kPhi * 0.97));
  EXPECT_GE(r.particle_density_kg_m3, r.bracket_lo_kg_m3);
  EXPECT_LE(r.particle_density_kg_m3, r.bracket_hi_kg_m3);
  EXPECT_LE(r.evaluated_particle_density.size(), 12u);
}

TEST(DensityRootPolicy, PseudoRandomStepNoiseConvergesForEveryStream) {
  // bulk = phi·rho + A·u(cell), u piecewise constant in [-1, 1] on 1 kg/m^3 cells (sd A/√3): a pour whose
  // packing changes from one particle density to the next, twice the tolerance in amplitude. For 40 noise
  // streams the policy must end converged (within the tolerance or within noise) in <= 12 evaluations, at a
  // density whose smooth part is within (A + sigma) of the target: any sign change of bulk - target lies
  // within A/phi of the root and the accepted bracket is at most sigma/phi wide.
  const double A = 0.02 * kTarget;
  int within_noise = 0;
  for (std::uint64_t stream = 1; stream <= 40; ++stream) {
    auto bulk = [A, stream](double rho) { return kPhi * rho + A * cell_noise(static_cast<long>(std::floor(rho)), stream); };
    const auto r = find_particle_density_root(bulk, policy_options(0.01));
    ASSERT_TRUE(r.within_tolerance || r.within_noise) << "stream " << stream << ": " << r.status;
    EXPECT_LE(r.evaluated_particle_density.size(), 12u);
    EXPECT_LE(std::abs(r.particle_density_kg_m3 - kRoot), (A + r.noise_sd_kg_m3) / kPhi + 1.0)
        << "stream " << stream;
    if (r.within_tolerance) {
      EXPECT_LE(std::abs(r.bulk_density_kg_m3 - kTarget), 0.01 * kTarget);
    }
    if (r.within_noise) ++within_noise;
  }
  // With noise twice the tolerance the noise rule is needed in a share of the streams (not vacuous).
  EXPECT_GT(within_noise, 0);
}

TEST(DensityRootPolicy, AGivenNoiseIsUsedAndAnExhaustedBudgetIsReportedNotThrown) {
  const double A = 0.025 * kTarget;
  auto bulk = [A](double rho) { return kPhi * rho + (rho >= kRoot ? A : -A); };
  DensitySearchOptions o = policy_options(0.01);
  o.noise_sd_kg_m3 = 7.0;
  const auto known = find_particle_density_root(bulk, o);
  EXPECT_DOUBLE_EQ(known.noise_sd_kg_m3, 7.0);
  EXPECT_TRUE(known.within_noise);
  EXPECT_LE(known.bracket_hi_kg_m3 - known.bracket_lo_kg_m3, 7.0 / (kPhi * 0.97));
  // Three evaluations cannot narrow the bracket below the noise: unconverged, with the reason, no exception.
  o = policy_options(0.01);
  o.max_evaluations = 3;
  const auto short_budget = find_particle_density_root(bulk, o);
  EXPECT_FALSE(short_budget.within_tolerance);
  EXPECT_FALSE(short_budget.within_noise);
  EXPECT_NE(short_budget.status.find("no fill test within the tolerance"), std::string::npos) << short_budget.status;
  o.max_evaluations = 2;
  EXPECT_THROW(find_particle_density_root(bulk, o), auger::InputError);
  o = policy_options(0.01);
  o.noise_sd_kg_m3 = -1.0;
  EXPECT_THROW(find_particle_density_root(bulk, o), auger::InputError);
}
