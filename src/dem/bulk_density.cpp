// Virtual fill-and-scrape test and the particle-density search (study §3.1).
#include "auger/dem/bulk_density.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <numbers>

#include "auger/core/error.hpp"
#include "auger/core/math.hpp"
#include "auger/core/progress.hpp"
#include "auger/dem/conveyor_walls.hpp"
#include "auger/dem/insertion.hpp"
#include "auger/dem/simulation.hpp"
#include "auger/dem/walls.hpp"

namespace auger::dem {

namespace {
constexpr double pi = std::numbers::pi;

void check_case(const BulkDensityCase& c) {
  auto bad = [](const std::string& key, double v, const std::string& fix) {
    throw InputError("bulk density case: " + key, "value " + format_value(v), fix);
  };
  if (!(c.container_radius_m > 0.0)) bad("container.radius_m", c.container_radius_m, "give > 0");
  if (!(c.container_height_m > 0.0)) bad("container.height_m", c.container_height_m, "give > 0");
  if (!(c.particles.radius_min_m > 0.0 && c.particles.radius_max_m >= c.particles.radius_min_m)) {
    bad("particles.radius_max_m", c.particles.radius_max_m, "give 0 < radius_min <= radius_max");
  }
  if (c.container_radius_m < 4.0 * c.particles.radius_max_m || c.container_height_m < 4.0 * c.particles.radius_max_m) {
    bad("container.radius_m", c.container_radius_m, "the container must be at least 4 particle radii wide and high");
  }
  if (!(c.fill_excess >= 1.0)) bad("fill.excess", c.fill_excess, "pour at least the container's worth (>= 1)");
  if (!(c.pour_solid_fraction > 0.0 && c.pour_solid_fraction <= 0.3)) {
    bad("fill.pour_solid_fraction", c.pour_solid_fraction, "use (0, 0.3]: random insertion cannot pack denser");
  }
  if (!(c.blade_speed_m_s > 0.0)) bad("scrape.blade_speed_m_s", c.blade_speed_m_s, "give > 0");
}
}  // namespace

double sphere_fraction_below(double centre_z_m, double radius_m, double plane_z_m) {
  const double cap = std::clamp(plane_z_m - centre_z_m + radius_m, 0.0, 2.0 * radius_m);
  return cap * cap * (3.0 * radius_m - cap) / (4.0 * radius_m * radius_m * radius_m);
}

BulkDensityResult run_fill_and_scrape(const BulkDensityCase& c, double particle_density_kg_m3, std::uint64_t seed,
                                      const FillTestProgress& progress, double progress_interval_s,
                                      ProgressSink* stages) {
  check_case(c);
  if (!(particle_density_kg_m3 > 0.0) || !std::isfinite(particle_density_kg_m3)) {
    throw InputError("fill-and-scrape", "particle density " + format_value(particle_density_kg_m3) + " kg/m^3",
                     "give a positive density");
  }
  const double R = c.container_radius_m, H = c.container_height_m, rmax = c.particles.radius_max_m;
  const double a = c.particles.radius_min_m, b = c.particles.radius_max_m;
  const double mean_r3 = b - a < 1e-15 * b ? a * a * a : (b * b * b * b - a * a * a * a) / (4.0 * (b - a));
  const double sphere_volume = 4.0 / 3.0 * pi * mean_r3;
  const double container_volume = pi * R * R * H;
  const auto count = static_cast<std::size_t>(std::ceil(c.fill_excess * 0.64 * container_volume / sphere_volume));
  const double column = count * sphere_volume / (c.pour_solid_fraction * pi * (R - rmax) * (R - rmax));
  const double collar = std::max(column - H, 2.0 * rmax) + 2.0 * rmax;

  SimulationSettings settings;
  const double side = R + 0.5 * R + 8.0 * rmax;
  settings.box.lo = {-side - 2.0 * R, -side, -4.0 * rmax};
  settings.box.hi = {side + 2.0 * R, side, H + collar + 4.0 * rmax};
  settings.rayleigh_fraction = c.rayleigh_fraction;
  settings.model = c.contacts.model;
  Simulation sim(settings);
  Material particle = c.particles.material;
  particle.density_kg_m3 = particle_density_kg_m3;
  const int pm = sim.add_material(particle);
  const int wm = sim.add_material(c.contacts.wall_material);
  sim.set_interaction(pm, pm, c.contacts.particle_particle);
  sim.set_interaction(pm, wm, c.contacts.particle_wall);
  // Floor (infinite: it also catches the scraped-off spheres), cup wall, removable collar.
  sim.add_wall(std::make_unique<PlaneWall>(Vec3{0, 0, 0}, Vec3{0, 0, 1}, wm));
  sim.add_wall(std::make_unique<ShellCylinderWall>(Vec3{0, 0, 0}, Vec3{0, 0, 1}, Vec3{1, 0, 0}, R, 0.0, H, wm));
  auto collar_owned = std::make_unique<ShellCylinderWall>(Vec3{0, 0, 0}, Vec3{0, 0, 1}, Vec3{1, 0, 0}, R, H,
                                                          H + collar, wm);
  ShellCylinderWall* collar_wall = collar_owned.get();
  sim.add_wall(std::move(collar_owned));

  InsertionRequest pour;
  pour.lo = {-R + rmax, -R + rmax, rmax};
  pour.hi = {R - rmax, R - rmax, H + collar - rmax};
  pour.count = count;
  pour.radius_min_m = c.particles.radius_min_m;
  pour.radius_max_m = c.particles.radius_max_m;
  pour.material = pm;
  pour.seed = seed;
  pour.accept = [R](const Vec3& centre, double radius) { return std::hypot(centre.x, centre.y) <= R - radius; };
  BulkDensityResult result;
  result.particle_density_kg_m3 = particle_density_kg_m3;
  ProgressStage fill_stage(stages, "fill", "spheres", static_cast<double>(count));
  result.poured = insert_random_spheres(sim, pour);
  fill_stage.finish_at(static_cast<double>(result.poured));
  if (result.poured < count) {
    throw ModelError("fill-and-scrape: only " + std::to_string(result.poured) + " of " + std::to_string(count) +
                     " spheres fit in the pour column; lower fill.pour_solid_fraction");
  }
  sim.initialize();
  const double g = 9.80665;
  const double fall_time = std::sqrt(2.0 * (H + collar) / g);
  const double check_every = 0.01;
  const auto steps_per_check = static_cast<std::size_t>(std::ceil(check_every / sim.time_step_s()));
  const double mean_mass = particle_density_kg_m3 * sphere_volume;
  const double mean_radius = 0.5 * (a + b);
  const double stop_energy_j = c.settle_energy_ratio * mean_mass * g * mean_radius;  // per sphere
  if (progress) {
    progress("poured " + std::to_string(result.poured) + " spheres; settling (at least " +
             format_value(1.5 * fall_time) + " s, at most " + format_value(c.settle_time_max_s) +
             " s simulated; dt " + format_value(sim.time_step_s()) + " s)");
  }
  using clock = std::chrono::steady_clock;
  auto last_report = clock::now();
  // Settle: at least the free-fall time of the column, then until the kinetic energy per sphere is small.
  ProgressStage settle_stage(stages, "settle", "s", c.settle_time_max_s, sim.time_s());
  while (sim.time_s() < c.settle_time_max_s) {
    sim.run_steps(steps_per_check);
    const double energy_per_sphere = sim.kinetic_energy_j() / static_cast<double>(result.poured);
    if (sim.time_s() > 1.5 * fall_time && energy_per_sphere < stop_energy_j) break;
    if (settle_stage.active()) {
      char detail[96];
      std::snprintf(detail, sizeof detail, "kinetic energy per sphere %.3g J, stops below %.3g J", energy_per_sphere,
                    stop_energy_j);
      settle_stage.update(sim.time_s(), detail);
    }
    if (!settle_stage.active() && progress &&
        std::chrono::duration<double>(clock::now() - last_report).count() >= progress_interval_s) {
      last_report = clock::now();
      progress("settling: t = " + format_value(sim.time_s()) + " s, kinetic energy per sphere " +
               format_value(energy_per_sphere) + " J (settled below " + format_value(stop_energy_j) + " J)");
    }
  }
  settle_stage.finish_at(sim.time_s(), "settled");
  if (progress) progress("settled at t = " + format_value(sim.time_s()) + " s; scraping the rim");
  // Scrape: remove the collar, sweep a blade from one side of the rim to the other, level with the rim.
  collar_wall->set_enabled(false);
  const double blade_half_height = 0.5 * (collar + 4.0 * rmax);
  const double x_start = -R - 2.0 * rmax - 0.5 * blade_half_height * 0.0, x_end = R + 2.0 * rmax;
  const double t_start = sim.time_s();
  const Vec3 velocity{c.blade_speed_m_s, 0.0, 0.0};
  // RectangleWall positions itself at centre0 + v·t (absolute time): place centre0 so it is at x_start now.
  sim.add_wall(std::make_unique<RectangleWall>(Vec3{x_start - c.blade_speed_m_s * t_start, 0.0, H + blade_half_height},
                                               Vec3{1, 0, 0}, Vec3{0, 1, 0}, R + 4.0 * rmax, blade_half_height, wm,
                                               velocity));
  const double sweep_time = (x_end - x_start) / c.blade_speed_m_s;
  while (sim.time_s() < t_start + sweep_time) sim.run_steps(steps_per_check);
  // Let the spheres cut by the blade come to rest (no further rearrangement inside the cup).
  sim.run_steps(2 * steps_per_check);
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3& x = p.position_m[i];
    if (std::hypot(x.x, x.y) > R || x.z < 0.0 || x.z > H + p.radius_m[i]) continue;
    if (x.z < H) ++result.inside;
    result.mass_inside_kg += p.mass_kg[i] * sphere_fraction_below(x.z, p.radius_m[i], H);
  }
  result.bulk_density_kg_m3 = result.mass_inside_kg / container_volume;
  // Core solid fraction: the share of grid points inside some sphere.
  const double core_r = R - 3.0 * rmax, core_lo = 3.0 * rmax, core_hi = H - 3.0 * rmax;
  if (core_r > 0.0 && core_hi > core_lo) {
    const double h = 0.25 * rmax;
    std::vector<std::size_t> near;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec3& x = p.position_m[i];
      if (std::hypot(x.x, x.y) < core_r + p.radius_m[i] && x.z > core_lo - p.radius_m[i] && x.z < core_hi + p.radius_m[i]) {
        near.push_back(i);
      }
    }
    std::size_t total = 0, solid = 0;
    // Probe lattice of spacing h, cell centres (integer counters: no drift of a summed float counter).
    const auto cells = [h](double extent) { return static_cast<long>(std::ceil(extent / h - 0.5)); };
    const long nz = cells(core_hi - core_lo), nxy = cells(2.0 * core_r);
    for (long kz = 0; kz < nz; ++kz) {
      const double z = core_lo + (static_cast<double>(kz) + 0.5) * h;
      for (long ky = 0; ky < nxy; ++ky) {
        const double y = -core_r + (static_cast<double>(ky) + 0.5) * h;
        for (long kx = 0; kx < nxy; ++kx) {
          const double x = -core_r + (static_cast<double>(kx) + 0.5) * h;
          if (x * x + y * y > core_r * core_r) continue;
          ++total;
          const Vec3 q{x, y, z};
          for (std::size_t i : near) {
            if (norm2(p.position_m[i] - q) < p.radius_m[i] * p.radius_m[i]) {
              ++solid;
              break;
            }
          }
        }
      }
    }
    if (total > 0) result.core_packing_fraction = static_cast<double>(solid) / static_cast<double>(total);
  }
  result.packing_fraction = result.bulk_density_kg_m3 / particle_density_kg_m3;
  result.simulated_time_s = sim.time_s();
  return result;
}

DensityRootResult find_particle_density_root(const std::function<double(double)>& bulk_of_particle_density,
                                             const DensitySearchOptions& o) {
  const double target = o.target_bulk_density_kg_m3;
  if (!(target > 0.0) || !std::isfinite(target)) {
    throw InputError("--target", "target bulk density " + format_value(target) + " kg/m^3", "give a positive value");
  }
  if (!(o.relative_tolerance > 0.0 && o.relative_tolerance < 0.2)) {
    throw InputError("--tolerance", "relative tolerance " + format_value(o.relative_tolerance), "use (0, 0.2)");
  }
  if (!(o.noise_sd_kg_m3 >= 0.0) || !std::isfinite(o.noise_sd_kg_m3)) {
    throw InputError("density search noise", "noise sd " + format_value(o.noise_sd_kg_m3) + " kg/m^3",
                     "give >= 0 (0: estimate it from the fill tests)");
  }
  if (o.max_evaluations < 3) {
    throw InputError("density search", std::to_string(o.max_evaluations) + " evaluations",
                     "allow at least 3 fill tests (a start, the rigid-sphere estimate and one to bracket)");
  }
  const double tolerance = o.relative_tolerance * target;
  DensityRootResult r;
  struct Exhausted {};
  std::map<double, double> cache;  // ρ_p → ρ_bulk
  auto bulk = [&](double rho_p) {
    auto it = cache.find(rho_p);
    if (it != cache.end()) return it->second;
    if (static_cast<int>(r.evaluated_particle_density.size()) >= o.max_evaluations) throw Exhausted{};
    const double b = bulk_of_particle_density(rho_p);
    if (!std::isfinite(b)) {
      throw NumericalError("particle-density search: bulk density " + format_value(b) + " kg/m^3 at particle density " +
                           format_value(rho_p) + " kg/m^3");
    }
    r.evaluated_particle_density.push_back(rho_p);
    r.evaluated_bulk_density.push_back(b);
    cache[rho_p] = b;
    return b;
  };
  auto f = [&](double rho_p) { return bulk(rho_p) - target; };
  // Noise of bulk at the root: φ_k = bulk_k/ρ_k does not depend on ρ_p for rigid spheres (header comment), so its
  // scatter over the evaluations is pour-to-pour noise; σ_bulk = target · sd(φ)/mean(φ). Needs >= 3 evaluations.
  double phi_mean = 0.0;
  auto noise_sd = [&]() {
    const std::size_t n = r.evaluated_particle_density.size();
    double mean = 0.0;
    for (std::size_t k = 0; k < n; ++k) mean += r.evaluated_bulk_density[k] / r.evaluated_particle_density[k];
    mean /= static_cast<double>(n);
    phi_mean = mean;
    if (o.noise_sd_kg_m3 > 0.0) return o.noise_sd_kg_m3;
    if (n < 3) return 0.0;
    double ss = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      const double d = r.evaluated_bulk_density[k] / r.evaluated_particle_density[k] - mean;
      ss += d * d;
    }
    return target * std::sqrt(ss / static_cast<double>(n - 1)) / mean;
  };
  enum class Outcome { within_tolerance, within_noise, failed };
  auto accept = [&](double rho_p, Outcome outcome, const std::string& status) {
    r.particle_density_kg_m3 = rho_p;
    r.bulk_density_kg_m3 = bulk(rho_p);
    r.within_tolerance = outcome == Outcome::within_tolerance;
    r.within_noise = outcome == Outcome::within_noise;
    r.noise_sd_kg_m3 = noise_sd();
    r.status = status;
    return r;
  };
  // The evaluated point closest to the target within [lo, hi].
  auto best_in = [&](double lo, double hi) {
    double best = r.evaluated_particle_density.front(), best_error = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < r.evaluated_particle_density.size(); ++k) {
      const double x = r.evaluated_particle_density[k], e = std::abs(r.evaluated_bulk_density[k] - target);
      if (x >= lo && x <= hi && e < best_error) {
        best = x;
        best_error = e;
      }
    }
    return best;
  };
  const double inf = std::numeric_limits<double>::infinity();
  double lo = 0.0, hi = 0.0;
  try {
    // Rigid-sphere start: φ from a first test at ρ_target/0.6, then ρ_p = ρ_target/φ.
    const double rho0 = target / 0.6;
    const double f0 = f(rho0);
    const double phi0 = (f0 + target) / rho0;
    if (!(phi0 > 0.05)) {
      throw ModelError("fill-and-scrape gave packing fraction " + format_value(phi0) +
                       ": the spheres did not stay in the container; check the case");
    }
    if (std::abs(f0) <= tolerance) return accept(rho0, Outcome::within_tolerance, "within tolerance");
    const double rho1 = target / phi0;
    const double f1 = f(rho1);
    if (std::abs(f1) <= tolerance) return accept(rho1, Outcome::within_tolerance, "within tolerance");
    double width = (2.0 * o.relative_tolerance + 0.03) * rho1;
    lo = f1 < 0.0 ? rho1 : rho1 - width;
    hi = f1 < 0.0 ? rho1 + width : rho1;
    for (int widen = 0; f(lo) * f(hi) > 0.0; ++widen) {
      if (widen >= 4) {
        throw NumericalError("particle-density search: no sign change of bulk − target in [" + format_value(lo) + ", " +
                             format_value(hi) + "] kg/m^3 around the rigid-sphere estimate " + format_value(rho1) +
                             " kg/m^3; check the case");
      }
      width *= 2.0;
      if (f(lo) > 0.0) lo -= width; else hi += width;
    }
    for (double x : {lo, hi}) {
      if (std::abs(f(x)) <= tolerance) return accept(x, Outcome::within_tolerance, "within tolerance");
    }
    r.bracket_lo_kg_m3 = lo;
    r.bracket_hi_kg_m3 = hi;
    // Illinois regula falsi (Dowell & Jarratt, BIT 11 (1971) 168) with a bisection safeguard.
    double flo = f(lo), fhi = f(hi);
    int last_side = 0;
    for (;;) {
      const double sigma = noise_sd();
      if (sigma > 0.0 && phi_mean > 0.0 && phi_mean * (hi - lo) <= sigma) {
        return accept(best_in(lo, hi), Outcome::within_noise, "converged within noise");
      }
      if (hi - lo <= 1e-9 * hi) {
        return accept(best_in(lo, hi), Outcome::failed, "bracket collapsed onto a jump of bulk(rho_p)");
      }
      double x = lo - flo * (hi - lo) / (fhi - flo);
      if (!(x > lo + 0.1 * (hi - lo) && x < hi - 0.1 * (hi - lo))) x = 0.5 * (lo + hi);
      const double fx = f(x);
      if (std::abs(fx) <= tolerance) return accept(x, Outcome::within_tolerance, "within tolerance");
      if (fx < 0.0) {
        lo = x;
        flo = fx;
        if (last_side < 0) fhi *= 0.5;
        last_side = -1;
      } else {
        hi = x;
        fhi = fx;
        if (last_side > 0) flo *= 0.5;
        last_side = 1;
      }
      r.bracket_lo_kg_m3 = lo;
      r.bracket_hi_kg_m3 = hi;
    }
  } catch (const Exhausted&) {
    const bool bracketed = hi > lo;
    return accept(bracketed ? best_in(lo, hi) : best_in(-inf, inf), Outcome::failed,
                  "no fill test within the tolerance after " + std::to_string(o.max_evaluations) +
                      " evaluations (raise the tolerance or the evaluation limit)");
  }
}

DensitySearchResult search_particle_density(const BulkDensityCase& c, const DensitySearchOptions& o) {
  if (o.seeds < 2) throw InputError("--seeds", std::to_string(o.seeds) + " seeds", "use at least 2 for an uncertainty");
  DensitySearchResult r;
  // Lines from inside one fill test (minutes each with small spheres) carry the test's number.
  auto within_test = [&](const std::string& label) -> FillTestProgress {
    if (!o.progress) return {};
    return [&o, label](const std::string& line) { o.progress(label + ": " + line); };
  };
  auto fill_test = [&](double rho_p) {
    const std::string label = "fill test " + std::to_string(r.evaluations + 1);
    PrefixedProgressSink stages(o.progress_sink, label);
    const BulkDensityResult t =
        run_fill_and_scrape(c, rho_p, c.seed, within_test(label), 10.0, o.progress_sink != nullptr ? &stages : nullptr);
    ++r.evaluations;
    if (o.progress) {
      o.progress("fill test " + std::to_string(r.evaluations) + ": particle density " + format_value(rho_p) +
                 " kg/m^3 -> bulk " + format_value(t.bulk_density_kg_m3) + " kg/m^3 (phi " +
                 format_value(t.packing_fraction) + ")");
    }
    return t.bulk_density_kg_m3;
  };
  const DensityRootResult root = find_particle_density_root(fill_test, o);
  r.evaluated_particle_density = root.evaluated_particle_density;
  r.evaluated_bulk_density = root.evaluated_bulk_density;
  const double target = o.target_bulk_density_kg_m3;
  const double best = root.particle_density_kg_m3;
  r.particle_density_kg_m3 = best;
  r.bulk_density_kg_m3 = root.bulk_density_kg_m3;
  r.relative_error = (r.bulk_density_kg_m3 - target) / target;
  r.converged_within_noise = root.within_noise;
  r.converged = root.within_tolerance || root.within_noise;
  r.search_noise_sd_kg_m3 = root.noise_sd_kg_m3;
  r.status = root.status;
  if (o.progress) {
    std::string line = root.status + ": particle density " + format_value(best) + " kg/m^3, bulk " +
                       format_value(r.bulk_density_kg_m3) + " kg/m^3 (relative error " +
                       format_value(r.relative_error) + ", tolerance " + format_value(o.relative_tolerance) + ")";
    if (root.within_noise) {
      line += "; bracket [" + format_value(root.bracket_lo_kg_m3) + ", " + format_value(root.bracket_hi_kg_m3) +
              "] kg/m^3 narrower than the pour-to-pour noise (sd " + format_value(root.noise_sd_kg_m3) +
              " kg/m^3 of bulk density)";
    }
    o.progress(line);
  }
  // Uncertainty: repeat at the result with other seeds (the packing varies from pour to pour).
  std::vector<double> phi{r.bulk_density_kg_m3 / best};
  for (int s = 1; s < o.seeds; ++s) {
    const std::string label = "repeat " + std::to_string(s);
    PrefixedProgressSink stages(o.progress_sink, label);
    const BulkDensityResult t =
        run_fill_and_scrape(c, best, c.seed + 7919u * static_cast<std::uint64_t>(s), within_test(label), 10.0,
                            o.progress_sink != nullptr ? &stages : nullptr);
    phi.push_back(t.packing_fraction);
    if (o.progress) {
      o.progress("repeat " + std::to_string(s) + ": bulk " + format_value(t.bulk_density_kg_m3) + " kg/m^3 (phi " +
                 format_value(t.packing_fraction) + ")");
    }
  }
  double mean = 0.0;
  for (double v : phi) mean += v;
  mean /= static_cast<double>(phi.size());
  double ss = 0.0;
  for (double v : phi) ss += (v - mean) * (v - mean);
  r.packing_fraction_mean = mean;
  r.packing_fraction_sd = std::sqrt(ss / static_cast<double>(phi.size() - 1));
  r.estimate_from_packing_kg_m3 = target / mean;
  r.seed_sd_kg_m3 = r.estimate_from_packing_kg_m3 * r.packing_fraction_sd / mean;
  r.standard_error_kg_m3 = r.seed_sd_kg_m3 / std::sqrt(static_cast<double>(phi.size()));
  return r;
}

}  // namespace auger::dem
