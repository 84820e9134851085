#include "auger/lammps/impact.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "auger/core/error.hpp"
#include "auger/lammps/runner.hpp"

namespace auger::lammps {

namespace fs = std::filesystem;

namespace {

std::string number(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}
std::string vec(const dem::Vec3& v) { return number(v.x) + ' ' + number(v.y) + ' ' + number(v.z); }

/// `$(name[atom]:%.17g)` for each name: LAMMPS evaluates these at every print.
std::string printed(const std::vector<std::string>& names, int atom) {
  std::string s;
  for (const std::string& n : names) s += " $(" + n + "[" + std::to_string(atom) + "]:%.17g)";
  return s;
}

}  // namespace

ContactDescription impact_contact(const dem::ImpactSetup& setup, const dem::ImpactPlan& plan) {
  ContactDescription c;
  c.model = setup.model;
  c.properties = setup.properties;
  c.e_eff_pa = plan.e_eff_pa;
  c.g_eff_pa = plan.g_eff_pa;
  c.poisson_ratio = setup.particle.poisson_ratio;
  c.r_eff_m = plan.r_eff_m;
  const double r = setup.radius_m;
  const double inertia = 0.4 * plan.mass_kg * r * r;
  const double one = inertia + plan.mass_kg * r * r;  // I_k + m_k r_k² (Ai et al. 2011)
  c.rolling_inertia_kg_m2 = setup.target == dem::ImpactTarget::particle_wall ? one : 0.5 * one;
  const double overlap = dem::hertz_max_overlap(plan.m_eff_kg, plan.r_eff_m, plan.e_eff_pa, plan.normal_speed_m_s);
  c.rolling_reference_radius_m = std::sqrt(plan.r_eff_m * overlap);
  return c;
}

std::string impact_input(const dem::ImpactSetup& setup, const dem::ImpactPlan& plan,
                         const GranularCoefficients& contact, const std::string& title) {
  const bool wall = setup.target == dem::ImpactTarget::particle_wall;
  const double total_time = static_cast<double>(plan.steps) * plan.time_step_s;
  const double reach = 4.0 * setup.radius_m + 1.5 * setup.speed_m_s * total_time;  // as auger's run_impact_samples
  const std::string args = granular_arguments(contact);
  std::ostringstream in;
  in << "# " << title << "\n"
     << "# Written by auger (auger dem impact --engine lammps); the contact coefficients come from auger's\n"
     << "# parameter map (docs/lammps.md). Rerun by hand: lmp -in in.lammps\n";
  for (const std::string& note : contact.notes) in << "# approximation: " << note << "\n";
  in << "units si\natom_style sphere\natom_modify map array\nboundary f f f\nnewton off\ncomm_modify vel yes\n"
     << "region box block " << number(-reach) << ' ' << number(reach) << ' ' << number(-reach) << ' ' << number(reach)
     << ' ' << number(wall ? -setup.radius_m : -reach) << ' ' << number(reach) << "\n"
     << "create_box 1 box\n"
     << "create_atoms 1 single " << vec(plan.position_a_m) << " units box\n";
  if (!wall) in << "create_atoms 1 single " << vec(plan.position_b_m) << " units box\n";
  in << "set type 1 diameter " << number(2.0 * setup.radius_m) << "\n"
     << "set type 1 density " << number(setup.particle.density_kg_m3) << "\n"
     << "group a id 1\nvelocity a set " << vec(plan.velocity_a_m_s) << " units box\n";
  if (!wall) in << "group b id 2\nvelocity b set " << vec(plan.velocity_b_m_s) << " units box\n";
  in << "pair_style granular\n"
     << "pair_coeff * * " << args << "\n";
  if (wall) in << "fix wall all wall/gran granular " << args << " zplane 0.0 NULL\n";
  in << "fix integrate all nve/sphere\n"
     << "neighbor " << number(0.3 * setup.radius_m) << " bin\n"
     << "neigh_modify delay 0 every 1 check yes\n"
     << "timestep " << number(plan.time_step_s) << "\n"
     << "thermo_modify lost error\n";
  // Spins are not atom vectors of LAMMPS's variables: per-atom computes, referenced as c_name[atom].
  in << "compute wx all property/atom omegax\ncompute wy all property/atom omegay\ncompute wz all property/atom "
        "omegaz\n";
  const std::vector<std::string> state = {"x", "y", "z", "vx", "vy", "vz", "c_wx", "c_wy", "c_wz"};
  const std::vector<std::string> force = {"fx", "fy", "fz"};
  std::string line = "$(step)" + printed(state, 1) + printed(force, 1);
  if (!wall) line += printed(state, 2);
  in << "fix trajectory all print 1 \"" << line << "\" file trajectory.txt screen no\n"
     << "run " << plan.steps << "\n";
  return in.str();
}

std::vector<dem::ImpactSample> parse_impact_trajectory(const std::string& text, const dem::ImpactSetup& setup,
                                                       const dem::ImpactPlan& plan, const std::string& where) {
  const bool wall = setup.target == dem::ImpactTarget::particle_wall;
  const std::size_t fields = wall ? 13 : 22;
  std::vector<dem::ImpactSample> samples;
  samples.reserve(plan.steps);
  std::istringstream lines(text);
  std::string line;
  std::size_t line_number = 0;
  while (std::getline(lines, line)) {
    ++line_number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream values(line);
    std::vector<double> v;
    double x = 0.0;
    while (values >> x) v.push_back(x);
    if (line.find("nan") != std::string::npos || line.find("inf") != std::string::npos) {
      throw ModelError(where + ": LAMMPS's state is not finite at trajectory line " + std::to_string(line_number) +
                       ": '" + line +
                       "' (fix: read log.lammps, --lammps-dir DIR keeps it; docs/lammps.md lists what LAMMPS "
                       "20220106 gets wrong)");
    }
    if (v.size() != fields || !values.eof()) {
      throw ModelError(where + ": LAMMPS trajectory line " + std::to_string(line_number) + " has not the " +
                       std::to_string(fields) + " numbers expected: '" + line + "'");
    }
    const double step = v[0];
    if (step < 1.0) continue;  // fix print also writes the set-up (step 0)
    dem::ImpactSample s;
    s.time_s = step * plan.time_step_s;
    s.position_a_m = {v[1], v[2], v[3]};
    s.velocity_a_m_s = {v[4], v[5], v[6]};
    s.angular_velocity_a_rad_s = {v[7], v[8], v[9]};
    s.force_a_n = {v[10], v[11], v[12]};
    if (!wall) {
      s.position_b_m = {v[13], v[14], v[15]};
      s.velocity_b_m_s = {v[16], v[17], v[18]};
      s.angular_velocity_b_rad_s = {v[19], v[20], v[21]};
    }
    samples.push_back(s);
  }
  if (samples.size() != plan.steps) {
    throw ModelError(where + ": LAMMPS wrote " + std::to_string(samples.size()) + " of the " +
                     std::to_string(plan.steps) +
                     " trajectory samples (fix: read log.lammps, --lammps-dir DIR keeps it)");
  }
  return samples;
}

std::vector<dem::ImpactSample> run_impact_samples_lammps(const dem::ImpactSetup& setup, const dem::ImpactPlan& plan,
                                                         const LammpsImpactOptions& options,
                                                         GranularCoefficients* mapped) {
  const GranularSite site = setup.target == dem::ImpactTarget::particle_wall ? GranularSite::wall : GranularSite::pair;
  const GranularCoefficients contact = map_contact(impact_contact(setup, plan), site, options.where);
  if (mapped != nullptr) *mapped = contact;
  find_lammps_executable(options.executable, options.where);  // before writing anything
  const RunDirectory directory(options.keep_dir);
  {
    std::ofstream out(directory.path() / "in.lammps");
    out << impact_input(setup, plan, contact, options.where);
    if (!out) throw IoError("cannot write the LAMMPS input in '" + directory.path().string() + "'");
  }
  LammpsRun run;
  run.executable = options.executable;
  run.where = options.where;
  run_lammps(directory.path(), run);
  std::ifstream trajectory(directory.path() / "trajectory.txt");
  std::ostringstream text;
  text << trajectory.rdbuf();
  return parse_impact_trajectory(text.str(), setup, plan, options.where);
}

dem::ImpactOutcome run_impact_lammps(const dem::ImpactSetup& setup, const LammpsImpactOptions& options) {
  const dem::ImpactPlan plan = dem::plan_impact(setup);
  return dem::impact_outcome(setup, plan, run_impact_samples_lammps(setup, plan, options));
}

}  // namespace auger::lammps
