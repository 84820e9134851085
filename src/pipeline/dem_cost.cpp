#include "auger/pipeline/dem_cost.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>

#include "auger/core/error.hpp"
#include "auger/core/progress.hpp"
#include "auger/dem/contact_laws.hpp"
#include "auger/dem/conveyor.hpp"

namespace auger::pipeline {

namespace {

std::string gib(double bytes) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g GiB", bytes / (1024.0 * 1024.0 * 1024.0));
  return buffer;
}

std::string sig(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", v);
  return buffer;
}

}  // namespace

double physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page_size = ::sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page_size <= 0) return 0.0;
  return static_cast<double>(pages) * static_cast<double>(page_size);
}

DemCostEstimate estimate_dem_cost(const DemCase& c, const DemCostModel& model) {
  const dem::ConveyorCase& cc = c.conveyor;
  DemCostEstimate e;
  const bool periodic = cc.mode == dem::ConveyorMode::periodic;
  e.mode = periodic ? "periodic" : "full";
  if (periodic) {
    e.spheres = dem::periodic_fill_sphere_count(cc);
    e.spheres_basis = "the periodic fill's count: fill_level x bulk density x free volume / mean sphere mass";
  } else {
    e.spheres = dem::full_conveyor_sphere_capacity(cc);
    e.spheres_basis = "feed section and hopper charged as the pre-fill does, conveying pitches at max(1, prefill fill)";
  }
  const auto& m = cc.particles.material;
  // The engine's automatic step (Simulation::initialize): rayleigh_fraction x the smallest sphere's Rayleigh time.
  e.time_step_s = cc.time_step_s > 0.0
                      ? cc.time_step_s
                      : cc.rayleigh_fraction * dem::rayleigh_time(cc.particles.radius_min_m, m.density_kg_m3,
                                                                  m.youngs_modulus_pa, m.poisson_ratio);
  e.duration_s = cc.duration_s;
  e.steps = std::ceil(cc.duration_s / e.time_step_s);
  e.memory_bytes = model.base_bytes + model.bytes_per_sphere * static_cast<double>(e.spheres);
  e.particle_steps_per_cpu_s = model.particle_steps_per_cpu_s;
  e.throughput_source = model.throughput_source;
  e.cpu_s = static_cast<double>(e.spheres) * e.steps / model.particle_steps_per_cpu_s;
  e.machine_memory_bytes = physical_memory_bytes();
  return e;
}

void check_dem_cost(const DemCostEstimate& e, const DemCostLimits& limits, const std::string& where) {
  const double memory_limit = limits.max_memory_bytes > 0.0 ? limits.max_memory_bytes : e.machine_memory_bytes;
  const std::string fix_tail =
      "; or run it anyway with --force (`auger dem run CASE --estimate` prints the estimate alone)";
  if (e.spheres > limits.max_spheres) {
    throw InputError(where,
                     "about " + std::to_string(e.spheres) + " spheres (" + e.spheres_basis + "), more than the limit " +
                         std::to_string(limits.max_spheres) + " (--max-spheres); estimated " + gib(e.memory_bytes) +
                         " and " + format_duration_s(e.cpu_s) + " of CPU time",
                     "use coarser spheres (particles.radius_min_m / radius_max_m) or a smaller case, or raise "
                     "--max-spheres" +
                         fix_tail);
  }
  if (memory_limit > 0.0 && e.memory_bytes > memory_limit) {
    throw InputError(where,
                     "estimated memory " + gib(e.memory_bytes) + " for " + std::to_string(e.spheres) +
                         " spheres is more than this machine's " + gib(memory_limit),
                     "use coarser spheres (particles.radius_min_m / radius_max_m) or a smaller case" + fix_tail);
  }
}

io::Json dem_cost_json(const DemCostEstimate& e) {
  io::Json j;
  j["mode"] = e.mode;
  j["spheres"] = e.spheres;
  j["spheres_basis"] = e.spheres_basis;
  j["time_step_s"] = io::json_number(e.time_step_s);
  j["duration_s"] = io::json_number(e.duration_s);
  j["steps"] = io::json_number(e.steps);
  j["memory_bytes"] = io::json_number(e.memory_bytes);
  j["machine_memory_bytes"] = io::json_number(e.machine_memory_bytes);
  j["cpu_s"] = io::json_number(e.cpu_s);
  j["particle_steps_per_cpu_s"] = io::json_number(e.particle_steps_per_cpu_s);
  j["throughput_source"] = e.throughput_source;
  return j;
}

std::string dem_cost_text(const DemCostEstimate& e) {
  return "estimate: " + std::to_string(e.spheres) + " spheres (" + e.spheres_basis + "), " + sig(e.steps) +
         " steps of " + sig(e.time_step_s) + " s for " + sig(e.duration_s) + " s simulated, memory " +
         gib(e.memory_bytes) + " (machine " + gib(e.machine_memory_bytes) + "), CPU time " +
         format_duration_s(e.cpu_s) + " at " + sig(e.particle_steps_per_cpu_s) + " particle-steps per CPU-second (" +
         e.throughput_source + ")";
}

}  // namespace auger::pipeline
