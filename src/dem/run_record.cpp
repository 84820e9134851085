// The flat record of one conveyor run.
#include "auger/dem/run_record.hpp"

#include "auger/core/error.hpp"

namespace auger::dem {

double RunRecord::value(const std::string& key) const {
  for (const auto& [k, v] : values) {
    if (k == key) return v;
  }
  std::vector<std::string> names;
  for (const auto& kv : values) names.push_back(kv.first);
  throw InputError("run record", "no column '" + key + "'", "use one of the record's columns");
}

std::vector<std::string> RunRecord::header() const {
  std::vector<std::string> h;
  for (const auto& kv : labels) h.push_back(kv.first);
  for (const auto& kv : values) h.push_back(kv.first);
  return h;
}

RunRecord make_run_record(const ConveyorCase& c, const ConveyorResult& r) {
  RunRecord rec;
  const bool periodic = c.mode == ConveyorMode::periodic;
  rec.labels = {{"case", c.name},
                {"mode", periodic ? "periodic" : "full"},
                {"handedness", c.screw.handedness == Handedness::Right ? "right" : "left"}};
  const auto& pp = c.contacts.particle_particle;
  const auto& pw = c.contacts.particle_wall;
  const double bound = r.plug_flow_bound_kg_s;
  rec.values = {
      {"rpm", c.speed_rpm},
      {"signed_rpm", r.signed_speed_rpm},
      {"pitch_m", c.screw.pitch_m},
      {"shaft_diameter_m", c.screw.shaft_diameter_m},
      {"flight_outer_diameter_m", c.screw.flight_outer_diameter_m},
      {"tube_inner_diameter_m", c.tube_inner_diameter_m},
      {"feed_length_m", periodic ? 0.0 : c.feed_length_m},
      {"periodic_pitches", periodic ? static_cast<double>(c.periodic_pitches) : 0.0},
      {"fill_level", periodic ? r.achieved_fill_level : 0.0},
      {"particle_radius_min_m", c.particles.radius_min_m},
      {"particle_radius_max_m", c.particles.radius_max_m},
      {"particle_density_kg_m3", c.particles.material.density_kg_m3},
      {"particle_youngs_modulus_pa", c.particles.material.youngs_modulus_pa},
      {"particle_poisson_ratio", c.particles.material.poisson_ratio},
      {"bulk_density_kg_m3", c.bulk_density_kg_m3},
      {"restitution_pp", pp.restitution},
      {"friction_pp", pp.friction},
      {"rolling_friction_pp", pp.rolling_friction},
      {"surface_energy_pp_j_m2", pp.surface_energy_j_m2},
      {"restitution_pw", pw.restitution},
      {"friction_pw", pw.friction},
      {"rolling_friction_pw", pw.rolling_friction},
      {"surface_energy_pw_j_m2", pw.surface_energy_j_m2},
      {"duration_s", c.duration_s},
      {"time_step_s", r.time_step_s},
      {"seed", static_cast<double>(c.seed)},
      {"mass_flow_kg_s", r.mass_flow_kg_s},
      {"mass_flow_ci_kg_s", r.mass_flow_ci_kg_s},
      {"steady_start_s", r.steady_start_s},
      {"fill_ratio", r.fill_ratio.mean},
      {"fill_ratio_ci", r.fill_ratio.ci_half_width},
      {"axial_velocity_m_s", r.axial_velocity_m_s.mean},
      {"axial_velocity_ci_m_s", r.axial_velocity_m_s.ci_half_width},
      {"backflow_kg_s", r.backflow_kg_s.mean},
      {"backflow_ci_kg_s", r.backflow_kg_s.ci_half_width},
      {"torque_Nm", r.torque_nm.mean},
      {"torque_ci_Nm", r.torque_nm.ci_half_width},
      {"power_W", r.power_w.mean},
      {"power_ci_W", r.power_w.ci_half_width},
      {"residence_time_s", r.residence_time_mean_s},
      {"residence_time_sd_s", r.residence_time_sd_s},
      {"plug_flow_bound_kg_s", bound},
      {"volumetric_efficiency", bound > 0.0 ? r.mass_flow_kg_s / bound : 0.0},
      {"inserted_count", static_cast<double>(r.ledger.inserted_count())},
      {"discharged_count", static_cast<double>(r.ledger.discharged_count())},
      {"in_system_count", static_cast<double>(r.in_system_count)},
      {"inserted_mass_kg", r.ledger.inserted_mass_kg()},
      {"discharged_mass_kg", r.ledger.discharged_mass_kg()},
      {"in_system_mass_kg", r.in_system_mass_kg},
      {"particles", static_cast<double>(r.particles_total)},
      {"steps", static_cast<double>(r.steps)},
      {"batches", static_cast<double>(r.mass_flow.estimate.batches)},
      {"confidence", c.confidence},
      {"lag1_batch_correlation", r.mass_flow.estimate.lag1_batch_correlation},
      {"mean_overlap_ratio", r.mean_overlap_ratio},
      {"max_overlap_ratio", r.max_overlap_ratio},
      {"hopper_level", r.hopper_level.mean},
      {"hopper_level_min", r.hopper_level_min},
  };
  return rec;
}

}  // namespace auger::dem
