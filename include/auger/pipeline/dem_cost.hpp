#pragma once
// What a DEM run of a case will cost, from the case alone (before any sphere is built): spheres, memory, steps
// and CPU time, and the refusal of a run above a limit (docs/conveyor.md, "Cost estimate and limits").
//
//  * spheres: periodic slice, the count the fill places (dem::periodic_fill_sphere_count); full conveyor, the
//    tube and the hopper full at the bulk density (dem::full_conveyor_sphere_capacity, an upper bound);
//  * steps: run.duration_s / time step (the card's, or rayleigh_fraction × the Rayleigh time of the smallest
//    sphere, the engine's automatic rule); the periodic fill's settling rounds (at most 30 × 0.03 s) come on top;
//  * memory: base + bytes per sphere × spheres, both from peak resident sizes of real runs (DemCostModel);
//  * CPU time: spheres × steps / throughput (particle-steps per CPU-second; default the conveyor slice's figure
//    of record in docs/benchmarks.md).
#include <cstddef>
#include <string>

#include "auger/io/json.hpp"
#include "auger/pipeline/dem_case.hpp"

namespace auger::pipeline {

struct DemCostModel {
  /// docs/benchmarks.md, "The conveyor slice": study_flood_slice, one thread, CPU time, 3.06e6 particle-steps/s.
  double particle_steps_per_cpu_s = 3.06e6;
  std::string throughput_source = "docs/benchmarks.md, conveyor slice (study_flood_slice, 1 thread)";
  /// Peak resident size of `auger dem run` against spheres: study_flood_slice (JKR, fill 1.2) at radii 3, 2 and
  /// 1.5 mm, 3564 to 28514 spheres, the slope and intercept of the line through them (docs/conveyor.md, "Cost
  /// estimate and limits"). Hertz spheres at 30 % fill need less (about 1850 bytes a sphere).
  double bytes_per_sphere = 3200.0;
  double base_bytes = 31.0e6;
};

struct DemCostEstimate {
  std::string mode;  ///< "periodic" or "full"
  std::size_t spheres = 0;
  std::string spheres_basis;  ///< how the count was found
  double time_step_s = 0.0;
  double duration_s = 0.0;
  double steps = 0.0;
  double memory_bytes = 0.0;
  double cpu_s = 0.0;
  double particle_steps_per_cpu_s = 0.0;
  std::string throughput_source;
  double machine_memory_bytes = 0.0;  ///< physical memory of this machine (0: unknown)
};

/// Physical memory of this machine [bytes] (sysconf); 0 when it cannot be read.
double physical_memory_bytes();

/// The estimate for the case as it would run (rpm override included: the speed changes nothing here).
DemCostEstimate estimate_dem_cost(const DemCase& c, const DemCostModel& model = {});

struct DemCostLimits {
  std::size_t max_spheres = 2000000;  ///< `auger dem run --max-spheres`
  double max_memory_bytes = 0.0;      ///< 0: the machine's physical memory
};

/// Throws InputError (where: `where`; what: the estimate against the limit; fix: coarser spheres, a smaller case,
/// the limit option, or --force) when the estimate exceeds a limit.
void check_dem_cost(const DemCostEstimate& e, const DemCostLimits& limits, const std::string& where);

io::Json dem_cost_json(const DemCostEstimate& e);
/// One paragraph for people.
std::string dem_cost_text(const DemCostEstimate& e);

}  // namespace auger::pipeline
