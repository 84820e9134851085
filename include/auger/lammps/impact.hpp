#pragma once
// The single-contact experiment (auger/dem/impact.hpp) on LAMMPS: the input script (the same spheres, time step
// and number of steps as auger's engine, the contact from the parameter map), the run, and the trajectory read
// back into the engine-independent samples, so both engines' outcomes are defined the same way.
#include <filesystem>
#include <string>
#include <vector>

#include "auger/dem/impact.hpp"
#include "auger/lammps/parameter_map.hpp"

namespace auger::lammps {

struct LammpsImpactOptions {
  std::string executable = "lmp";
  std::filesystem::path keep_dir;  ///< write and keep the LAMMPS files here (empty: a temporary directory, removed)
  std::string where = "impact";    ///< the case and target, for messages
};

/// The contact of an impact as the parameter map needs it (E*, G*, R*, I_r; the EPSD reference radius is the
/// Hertz contact radius at the undamped maximum overlap of this impact).
ContactDescription impact_contact(const dem::ImpactSetup& setup, const dem::ImpactPlan& plan);
/// The LAMMPS input script of the impact; the trajectory goes to `trajectory.txt` (one line per step).
std::string impact_input(const dem::ImpactSetup& setup, const dem::ImpactPlan& plan,
                         const GranularCoefficients& contact, const std::string& title);
/// Reads trajectory.txt: one sample per step 1..plan.steps; ModelError naming `where` when lines are missing or
/// unreadable.
std::vector<dem::ImpactSample> parse_impact_trajectory(const std::string& text, const dem::ImpactSetup& setup,
                                                       const dem::ImpactPlan& plan, const std::string& where);
/// Maps the contact (InputError for what LAMMPS cannot represent), writes the input, runs LAMMPS, reads the samples.
std::vector<dem::ImpactSample> run_impact_samples_lammps(const dem::ImpactSetup& setup, const dem::ImpactPlan& plan,
                                                         const LammpsImpactOptions& options,
                                                         GranularCoefficients* mapped = nullptr);
dem::ImpactOutcome run_impact_lammps(const dem::ImpactSetup& setup, const LammpsImpactOptions& options);

}  // namespace auger::lammps
