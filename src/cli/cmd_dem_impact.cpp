// `auger dem impact CASE --pair particle-particle|particle-wall --speed V [--angle DEG] [--engine auger|lammps]`:
// one sphere against a sphere or a flat wall with the case's materials and contact laws, on auger's engine or on
// LAMMPS (pipeline/dem_impact.hpp, docs/lammps.md).
#include <memory>
#include <string>
#include <vector>

#include "auger/pipeline/dem_case.hpp"
#include "auger/pipeline/dem_impact.hpp"
#include "command.hpp"

namespace auger::cli {

namespace {

struct DemImpactCliOptions {
  std::string card;
  std::string pair = "particle-particle";
  double speed_m_s = 0.0;
  double angle_deg = 0.0;
  std::string engine = "auger";
  double radius_m = 0.0;
  double steps_per_contact = 1000.0;
  double window = 0.0;
  std::string lammps = "lmp";
  std::string lammps_dir;
  std::vector<std::string> sets;
  OutputOptions output;
};

void run_impact(const DemImpactCliOptions& o) {
  pipeline::CardOverrides overrides;
  for (const std::string& s : o.sets) overrides.push_back(pipeline::parse_override(s));
  const pipeline::DemCase c = pipeline::load_dem_case(o.card, overrides);
  pipeline::DemImpactOptions options;
  options.target = dem::impact_target_from_name(o.pair, "--pair");
  options.engine = pipeline::dem_engine_from_name(o.engine, "--engine");
  options.speed_m_s = o.speed_m_s;
  options.angle_deg = o.angle_deg;
  options.radius_m = o.radius_m;
  options.steps_per_contact = o.steps_per_contact;
  options.window_contact_times = o.window;
  options.lammps_executable = o.lammps;
  options.lammps_dir = o.lammps_dir;
  progress("dem impact: " + o.pair + " at " + std::to_string(o.speed_m_s) + " m/s on " + o.engine);
  const pipeline::DemImpactResult r = pipeline::run_dem_impact(c, options);
  emit(o.output, pipeline::dem_impact_text(c, options, r), pipeline::dem_impact_json(c, options, r));
}

// After `auger dem run|density` (order 60), so that the dem group exists with its description.
const CommandRegistrar reg(62, [](CLI::App& app) {
  CLI::App* dem = subcommand_group(app, "dem", "DEM screw-conveyor experiment and bulk-density calibration");
  auto o = std::make_shared<DemImpactCliOptions>();
  CLI::App* cmd = dem->add_subcommand(
      "impact",
      "one sphere against a sphere or a flat wall with the case's materials and contact laws: restitution, "
      "contact duration, overlap, force, JKR capture, rebound spin (auger's engine or LAMMPS)");
  cmd->add_option("case", o->card, "case card (models/cases/*.toml)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--pair", o->pair,
                  "particle-particle (two equal spheres) or particle-wall (a plane of the wall material)")
      ->check(CLI::IsMember({"particle-particle", "particle-wall"}));
  cmd->add_option("--speed", o->speed_m_s, "relative impact speed [m/s]")->required()->check(CLI::PositiveNumber);
  cmd->add_option("--angle", o->angle_deg,
                  "angle between the velocity and the contact normal [deg], 0 (head-on) to <90")
      ->check(CLI::Range(0.0, 89.999));
  cmd->add_option("--engine", o->engine, "auger (default) or lammps (needs lmp: apt-get install lammps)")
      ->check(CLI::IsMember(pipeline::dem_engine_names()));
  cmd->add_option("--radius", o->radius_m, "sphere radius [m] (default: the mean of the case's radius range)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--steps-per-contact", o->steps_per_contact,
                  "time step = Hertz contact duration / this (default 1000, at least 20)");
  cmd->add_option("--window", o->window,
                  "simulated time after the touch in Hertz contact durations (default 4; 40 with JKR cohesion)");
  cmd->add_option("--set", o->sets, "KEY=VALUE card override (repeatable), e.g. model.break_off=load_controlled");
  cmd->add_option("--lammps", o->lammps, "LAMMPS executable (default: lmp in PATH)");
  cmd->add_option(
      "--lammps-dir", o->lammps_dir,
      "write and keep the LAMMPS input, log and trajectory in DIR (default: a temporary directory, removed)");
  add_output_options(cmd, o->output);
  cmd->callback([o] { run_impact(*o); });
});

}  // namespace

}  // namespace auger::cli
