#pragma once
// `auger dem impact`: one sphere against a sphere or a flat wall with a DEM case's materials and contact laws, on
// auger's engine or on LAMMPS, with the closed forms beside the outcome (auger/dem/impact.hpp, docs/lammps.md).
#include <filesystem>
#include <optional>
#include <string>

#include "auger/dem/impact.hpp"
#include "auger/io/json.hpp"
#include "auger/lammps/parameter_map.hpp"
#include "auger/pipeline/dem_case.hpp"
#include "auger/pipeline/dem_engine.hpp"

namespace auger::pipeline {

struct DemImpactOptions {
  dem::ImpactTarget target = dem::ImpactTarget::particle_particle;
  double speed_m_s = 0.0;
  double angle_deg = 0.0;
  DemEngine engine = DemEngine::auger;
  double radius_m = 0.0;  ///< 0: the mean of the case's particle radius range
  double steps_per_contact = 1000.0;
  double window_contact_times = 0.0;  ///< 0: automatic (dem::ImpactSetup)
  std::string lammps_executable = "lmp";
  std::filesystem::path lammps_dir;  ///< keep the LAMMPS files here (empty: temporary, removed)
};

/// The impact of the case's particles: particle–particle uses the case's particle_particle coefficients,
/// particle–wall its particle_wall coefficients and wall material; the contact model is the case's.
dem::ImpactSetup dem_impact_setup(const DemCase& c, const DemImpactOptions& options);

struct DemImpactResult {
  dem::ImpactSetup setup;
  dem::ImpactPlan plan;
  dem::ImpactOutcome outcome;
  std::optional<lammps::GranularCoefficients> lammps_coefficients;  ///< with the LAMMPS engine
  double hertz_max_overlap_m = 0.0;  ///< closed forms at the normal speed (no cohesion, no damping)
  double hertz_max_force_n = 0.0;
  double jkr_pull_off_force_n = 0.0;    ///< 3πγR* (0 without cohesion)
  double jkr_sticking_speed_m_s = 0.0;  ///< undamped, the case's break-off rule (0 without cohesion)
};

DemImpactResult run_dem_impact(const DemCase& c, const DemImpactOptions& options);
io::Json dem_impact_json(const DemCase& c, const DemImpactOptions& options, const DemImpactResult& r);
/// A short text report (the CLI's default output).
std::string dem_impact_text(const DemCase& c, const DemImpactOptions& options, const DemImpactResult& r);

}  // namespace auger::pipeline
