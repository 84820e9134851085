#pragma once
// One conveyor run as a flat record: the case's parameters and the averaged outputs, one named value per column,
// so that a set of runs becomes a table (the reduced model is calibrated on it). Written as JSON and CSV by
// auger::pipeline (dem_case.hpp).
#include <string>
#include <utility>
#include <vector>

#include "auger/dem/conveyor.hpp"

namespace auger::dem {

struct RunRecord {
  std::vector<std::pair<std::string, std::string>> labels;  ///< text columns (case, mode, handedness)
  std::vector<std::pair<std::string, double>> values;       ///< numeric columns, SI units named in the key
  /// Value of a numeric column; throws InputError naming the missing key.
  double value(const std::string& key) const;
  /// Column names: labels first, then values.
  std::vector<std::string> header() const;
};

/// The record of a run. Numeric columns (SI): rpm, signed_rpm, pitch_m, shaft_diameter_m, flight_outer_diameter_m,
/// tube_inner_diameter_m, feed_length_m, periodic_pitches, fill_level, particle_radius_min_m, particle_radius_max_m,
/// particle_density_kg_m3, particle_youngs_modulus_pa, particle_poisson_ratio, bulk_density_kg_m3, restitution_pp,
/// friction_pp, rolling_friction_pp, surface_energy_pp_j_m2, restitution_pw, friction_pw, rolling_friction_pw,
/// surface_energy_pw_j_m2, duration_s, time_step_s, seed, then the outputs mass_flow_kg_s, mass_flow_ci_kg_s,
/// steady_start_s, fill_ratio, fill_ratio_ci, axial_velocity_m_s, axial_velocity_ci_m_s, backflow_kg_s,
/// backflow_ci_kg_s, torque_Nm, torque_ci_Nm, power_W, power_ci_W, residence_time_s, residence_time_sd_s,
/// plug_flow_bound_kg_s, volumetric_efficiency, inserted_count, discharged_count, in_system_count,
/// inserted_mass_kg, discharged_mass_kg, in_system_mass_kg, particles, steps, batches, confidence,
/// lag1_batch_correlation, mean_overlap_ratio, max_overlap_ratio (δ/r over the steady samples), hopper_level,
/// hopper_level_min (full mode: the hopper's powder level over the steady samples, fraction of its height).
/// residence_time_* are NaN (null in JSON, empty in CSV) when nothing was discharged.
RunRecord make_run_record(const ConveyorCase& c, const ConveyorResult& r);

}  // namespace auger::dem
