#include "auger/pipeline/dem_impact.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "auger/dem/contact/registry.hpp"
#include "auger/lammps/impact.hpp"

namespace auger::pipeline {

namespace {

std::string short_number(double v) {
  if (!std::isfinite(v)) return "n/a";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

std::string where_of(const DemCase& c, const DemImpactOptions& o) {
  return "case " + c.name + ": " + std::string(dem::impact_target_name(o.target)) + " impact";
}

}  // namespace

dem::ImpactSetup dem_impact_setup(const DemCase& c, const DemImpactOptions& options) {
  const dem::ConveyorCase& k = c.conveyor;
  dem::ImpactSetup s;
  s.target = options.target;
  s.particle = k.particles.material;
  s.wall = k.contacts.wall_material;
  s.properties =
      options.target == dem::ImpactTarget::particle_wall ? k.contacts.particle_wall : k.contacts.particle_particle;
  s.model = k.contacts.model;
  s.radius_m = options.radius_m > 0.0 ? options.radius_m : 0.5 * (k.particles.radius_min_m + k.particles.radius_max_m);
  s.speed_m_s = options.speed_m_s;
  s.angle_deg = options.angle_deg;
  s.steps_per_contact = options.steps_per_contact;
  s.window_contact_times = options.window_contact_times;
  return s;
}

DemImpactResult run_dem_impact(const DemCase& c, const DemImpactOptions& options) {
  DemImpactResult r;
  r.setup = dem_impact_setup(c, options);
  r.plan = dem::plan_impact(r.setup);
  if (options.engine == DemEngine::lammps) {
    lammps::LammpsImpactOptions lo;
    lo.executable = options.lammps_executable;
    lo.keep_dir = options.lammps_dir;
    lo.where = where_of(c, options);
    lammps::GranularCoefficients mapped;
    const auto samples = lammps::run_impact_samples_lammps(r.setup, r.plan, lo, &mapped);
    r.lammps_coefficients = mapped;
    r.outcome = dem::impact_outcome(r.setup, r.plan, samples);
  } else {
    r.outcome = dem::impact_outcome(r.setup, r.plan, dem::run_impact_samples(r.setup, r.plan));
  }
  const dem::ImpactPlan& p = r.plan;
  r.hertz_max_overlap_m = dem::hertz_max_overlap(p.m_eff_kg, p.r_eff_m, p.e_eff_pa, p.normal_speed_m_s);
  r.hertz_max_force_n = dem::hertz_max_force(p.m_eff_kg, p.r_eff_m, p.e_eff_pa, p.normal_speed_m_s);
  const double gamma = r.setup.model.normal == dem::NormalLaw::jkr ? r.setup.properties.surface_energy_j_m2 : 0.0;
  if (gamma > 0.0) {
    r.jkr_pull_off_force_n = dem::jkr_pull_off_force(p.r_eff_m, gamma);
    r.jkr_sticking_speed_m_s =
        dem::jkr_sticking_speed(r.setup.model.break_off, p.m_eff_kg, p.r_eff_m, p.e_eff_pa, gamma);
  }
  return r;
}

io::Json dem_impact_json(const DemCase& c, const DemImpactOptions& options, const DemImpactResult& r) {
  const dem::ImpactOutcome& o = r.outcome;
  const dem::ImpactPlan& p = r.plan;
  io::Json j;
  j["case"] = c.name;
  j["engine"] = std::string(dem_engine_name(options.engine));
  j["pair"] = std::string(dem::impact_target_name(options.target));
  j["speed_m_s"] = r.setup.speed_m_s;
  j["angle_deg"] = r.setup.angle_deg;
  j["radius_m"] = r.setup.radius_m;
  j["restitution_normal"] = io::json_number(o.restitution_normal);
  j["restitution_tangential"] = io::json_number(o.restitution_tangential);
  j["contact_duration_s"] = io::json_number(o.contact_duration_s);
  j["max_overlap_m"] = o.max_overlap_m;
  j["max_force_N"] = o.max_force_n;
  j["max_tensile_force_N"] = o.max_tensile_force_n;
  j["stuck"] = o.stuck;
  j["touched"] = o.touched;
  j["rebound_spin_rad_s"] = o.rebound_spin_rad_s;
  io::Json contact;
  contact["normal"] = std::string(dem::contact::law_name(r.setup.model.normal));
  contact["damping"] = std::string(dem::contact::law_name(r.setup.model.damping));
  contact["tangential"] = std::string(dem::contact::law_name(r.setup.model.tangential));
  contact["rolling"] = std::string(dem::contact::law_name(r.setup.model.rolling));
  contact["break_off"] = std::string(dem::contact::law_name(r.setup.model.break_off));
  contact["restitution"] = r.setup.properties.restitution;
  contact["friction"] = r.setup.properties.friction;
  contact["rolling_friction"] = r.setup.properties.rolling_friction;
  contact["surface_energy_j_m2"] = r.setup.properties.surface_energy_j_m2;
  contact["e_eff_pa"] = p.e_eff_pa;
  contact["g_eff_pa"] = p.g_eff_pa;
  contact["r_eff_m"] = p.r_eff_m;
  contact["m_eff_kg"] = p.m_eff_kg;
  j["contact"] = contact;
  io::Json run;
  run["time_step_s"] = p.time_step_s;
  run["steps"] = p.steps;
  run["steps_per_contact"] = r.setup.steps_per_contact;
  j["run"] = run;
  io::Json closed;
  closed["hertz_contact_duration_s"] = p.hertz_contact_duration_s;
  closed["hertz_max_overlap_m"] = r.hertz_max_overlap_m;
  closed["hertz_max_force_N"] = r.hertz_max_force_n;
  closed["jkr_pull_off_force_N"] = r.jkr_pull_off_force_n;
  closed["jkr_sticking_speed_m_s"] = r.jkr_sticking_speed_m_s;
  j["closed_form"] = closed;
  if (r.lammps_coefficients) {
    const lammps::GranularCoefficients& g = *r.lammps_coefficients;
    io::Json l;
    l["granular_arguments"] = lammps::granular_arguments(g);
    l["notes"] = g.notes;
    j["lammps"] = l;
  }
  return j;
}

std::string dem_impact_text(const DemCase& c, const DemImpactOptions& options, const DemImpactResult& r) {
  const dem::ImpactOutcome& o = r.outcome;
  std::ostringstream t;
  t << "dem impact, case " << c.name << ", " << dem::impact_target_name(options.target) << " at "
    << short_number(r.setup.speed_m_s) << " m/s, " << short_number(r.setup.angle_deg) << " deg, engine "
    << dem_engine_name(options.engine) << "\n"
    << "  restitution normal " << short_number(o.restitution_normal) << ", tangential "
    << short_number(o.restitution_tangential) << "\n  contact duration " << short_number(o.contact_duration_s)
    << " s (Hertz closed form " << short_number(r.plan.hertz_contact_duration_s) << " s)\n"
    << "  max overlap " << short_number(o.max_overlap_m) << " m (Hertz " << short_number(r.hertz_max_overlap_m)
    << " m), max force " << short_number(o.max_force_n) << " N (Hertz " << short_number(r.hertz_max_force_n) << " N)\n"
    << "  max tensile force " << short_number(o.max_tensile_force_n) << " N";
  if (r.jkr_pull_off_force_n > 0.0) {
    t << " (pull-off 3 pi gamma R* " << short_number(r.jkr_pull_off_force_n) << " N; undamped sticking speed "
      << short_number(r.jkr_sticking_speed_m_s) << " m/s)";
  }
  t << "\n  stuck " << (o.stuck ? "yes" : "no") << ", rebound spin " << short_number(o.rebound_spin_rad_s)
    << " rad/s\n";
  if (r.lammps_coefficients) {
    t << "  LAMMPS contact: " << lammps::granular_arguments(*r.lammps_coefficients) << "\n";
    for (const std::string& n : r.lammps_coefficients->notes) t << "  approximation: " << n << "\n";
  }
  return t.str();
}

}  // namespace auger::pipeline
