#pragma once
// Bulk-density calibration (study §3.1): a virtual fill-and-scrape test. Spheres are poured into a cylindrical
// container (the study's cup is 0.1 m radius × 0.1 m; tests use a smaller one) through a collar that extends the
// wall above the rim, left to settle, the collar is removed and a moving blade (a translating rectangle) scrapes
// the heap off level with the rim. Bulk density = mass inside the container (spheres cut by the rim plane count
// with the volume fraction below it) / container volume.
//
// With rigid (stiff) spheres the packing fraction φ barely depends on the particle density: gravity sets both
// the driving and the inertial forces, so the pour is the same motion scaled in mass (only the small Hertz
// overlaps change, δ ∝ ρ^{2/3}). Hence ρ_bulk ≈ φ·ρ_p and the search can start at ρ_p = ρ_target/φ, after which
// the bracketing root finder needs only a few fill tests. `search_particle_density` exploits and reports this.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "auger/dem/contact_model.hpp"
#include "auger/dem/conveyor.hpp"

namespace auger {
class ProgressSink;  // auger/core/progress.hpp
}

namespace auger::dem {

struct BulkDensityCase {
  double container_radius_m = 0.1;
  double container_height_m = 0.1;
  ParticleSpec particles;
  ContactSpec contacts;
  double fill_excess = 1.35;        ///< spheres poured = excess × (0.64 × container volume / sphere volume)
  double pour_solid_fraction = 0.2; ///< solid fraction of the random pour column (sets the collar height)
  double settle_time_max_s = 2.0;   ///< settling stops earlier when the kinetic energy is small
  double settle_energy_ratio = 1e-4;///< stop when KE per sphere < ratio × m g r
  double blade_speed_m_s = 0.3;
  double rayleigh_fraction = 0.25;
  std::uint64_t seed = 1;
};

struct BulkDensityResult {
  double particle_density_kg_m3 = 0.0;
  double bulk_density_kg_m3 = 0.0;
  double packing_fraction = 0.0;     ///< bulk / particle density (whole container, wall effects included)
  /// Solid fraction of the core, three maximum radii clear of the side wall, the floor and the rim, from a grid
  /// of probe points (spacing r_max/4): the wall-free random packing. 0 when the container has no such core.
  double core_packing_fraction = 0.0;
  double mass_inside_kg = 0.0;
  std::size_t poured = 0;            ///< spheres poured
  std::size_t inside = 0;            ///< spheres with their centre inside the container
  double simulated_time_s = 0.0;
  std::size_t steps = 0;
};

/// Volume fraction of a sphere (radius a, centre height z_c) below the plane z = h: the spherical cap formula
/// V = π c² (3a − c)/3 with c = clamp(h − z_c + a, 0, 2a), divided by 4πa³/3.
double sphere_fraction_below(double centre_z_m, double radius_m, double plane_z_m);

/// Progress of a long fill test: one line per phase (pour, settle, scrape) and, while settling, at most one line
/// per `progress_interval_s` of wall time with the simulated time and the kinetic energy against the stop level.
using FillTestProgress = std::function<void(const std::string&)>;

/// One fill-and-scrape test at the given particle density (overrides the case's material density) and seed.
/// `progress` (optional) receives the phase lines described at FillTestProgress; `stages` (optional) the stages
/// "fill" (spheres poured) and "settle" (simulated seconds up to settle_time_max_s, the upper bound: settling
/// usually stops earlier, when the kinetic energy has dropped; the detail shows it against the stop level), in
/// which case the interval lines are left out. Neither changes the result.
BulkDensityResult run_fill_and_scrape(const BulkDensityCase& c, double particle_density_kg_m3, std::uint64_t seed,
                                      const FillTestProgress& progress = {}, double progress_interval_s = 10.0,
                                      ProgressSink* stages = nullptr);

struct DensitySearchOptions {
  double target_bulk_density_kg_m3 = 500.13;
  double relative_tolerance = 0.005;  ///< |ρ_bulk(ρ_p) − target| <= tolerance × target
  int seeds = 3;                      ///< repeated tests at the result for the uncertainty (>= 2)
  int max_evaluations = 12;           ///< fill tests of the search (the repeats at the result come on top)
  std::function<void(const std::string&)> progress;
  ProgressSink* progress_sink = nullptr;  ///< every fill test's stages, as "fill test N: settle" (may be null)
  /// Pour-to-pour standard deviation of the bulk density [kg/m³] when known (e.g. from an earlier search's
  /// repeats); 0: estimated from the search's own fill tests (see find_particle_density_root).
  double noise_sd_kg_m3 = 0.0;
};

/// Outcome of the root-finding policy of the density search (find_particle_density_root).
struct DensityRootResult {
  double particle_density_kg_m3 = 0.0;  ///< the accepted evaluated point
  double bulk_density_kg_m3 = 0.0;      ///< its bulk density
  bool within_tolerance = false;        ///< |bulk − target| <= tolerance × target
  /// The tolerance was not met, but the bracket became narrower than the pour-to-pour noise: the evaluations can
  /// no longer tell its points apart, so the best evaluated point in it was accepted ("converged within noise").
  bool within_noise = false;
  double noise_sd_kg_m3 = 0.0;          ///< noise of the bulk density used by the policy (given or estimated; 0: none)
  double bracket_lo_kg_m3 = 0.0;        ///< final sign-change bracket of bulk − target (0, 0 when none was needed)
  double bracket_hi_kg_m3 = 0.0;
  std::vector<double> evaluated_particle_density;  ///< every evaluation, in order
  std::vector<double> evaluated_bulk_density;
  std::string status;                   ///< "within tolerance", "converged within noise" or why it stopped
};

/// The root-finding policy of the density search on any increasing bulk(ρ_p) ≈ φ·ρ_p that may be step-noisy
/// (a DEM pour: a change of ρ_p changes the whole trajectory, so bulk(ρ_p) jumps by about the pour-to-pour
/// scatter between neighbouring densities). Start ρ₀ = target/0.6, then the rigid-sphere estimate ρ₁ = target/φ₀;
/// bracket the sign change of bulk − target around ρ₁ (widening up to 4 times), then shrink it by Illinois
/// regula falsi with a bisection safeguard. Stops at the first evaluation within the tolerance, or — the noise
/// rule — once the bracket is narrower than the noise, φ̄·(hi − lo) <= σ, where σ is the noise of bulk (options.noise_sd_kg_m3, or
/// target × the sample sd of φ_k = bulk_k/ρ_k over the evaluations, at least 3 of them: φ is independent of ρ_p
/// for rigid spheres, so its scatter is the noise), accepting the evaluated point in the bracket closest to the
/// target. Stops without success (both flags false, status says why) when max_evaluations is reached. Throws
/// NumericalError when no sign change is found, ModelError when the first test gives φ <= 0.05.
DensityRootResult find_particle_density_root(const std::function<double(double)>& bulk_of_particle_density,
                                             const DensitySearchOptions& options);

struct DensitySearchResult {
  double particle_density_kg_m3 = 0.0;   ///< the root: simulated bulk density matches the target
  double bulk_density_kg_m3 = 0.0;       ///< simulated at the root (first seed)
  double relative_error = 0.0;           ///< (bulk − target)/target at the root
  /// Relative error within the tolerance, or converged within noise (see converged_within_noise).
  bool converged = false;
  /// The tolerance is below the pour-to-pour noise: the search stopped once its bracket was narrower than the
  /// noise and took the best evaluated point (the relative error may then exceed the tolerance).
  bool converged_within_noise = false;
  double search_noise_sd_kg_m3 = 0.0;    ///< noise of the bulk density the search used (0: none estimated)
  std::string status;                    ///< "within tolerance", "converged within noise", or why it stopped
  double packing_fraction_mean = 0.0;    ///< over the repeated seeds at the root
  double packing_fraction_sd = 0.0;
  double estimate_from_packing_kg_m3 = 0.0;  ///< target / mean φ (the rigid-sphere estimate)
  double seed_sd_kg_m3 = 0.0;            ///< sd of target/φ over the seeds (spread of one test)
  double standard_error_kg_m3 = 0.0;     ///< seed_sd / √seeds (uncertainty of the reported density)
  std::vector<double> evaluated_particle_density;  ///< every fill test of the search, in order
  std::vector<double> evaluated_bulk_density;
  int evaluations = 0;
};

/// Searches ρ_p with find_particle_density_root on ρ_bulk(ρ_p) from fill-and-scrape tests, one seed throughout
/// (a deterministic but step-noisy function); then repeats the test at the result with further seeds for the
/// uncertainty. Throws NumericalError when no sign change of bulk − target is found.
DensitySearchResult search_particle_density(const BulkDensityCase& c, const DensitySearchOptions& options);

}  // namespace auger::dem
