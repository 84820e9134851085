// `auger dem run|sweep|density`: the screw-conveyor DEM experiment from a case card, a speed sweep, and the
// bulk-density calibration.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "auger/core/error.hpp"
#include "auger/core/speed_list.hpp"
#include "auger/core/text.hpp"
#include "auger/pipeline/dem_case.hpp"
#include "auger/pipeline/dem_cost.hpp"
#include "command.hpp"

namespace auger::cli {

namespace {

/// The cost estimate's options, shared by `dem run` and `dem sweep`.
struct CostCliOptions {
  bool force = false;
  std::size_t max_spheres = pipeline::DemCostLimits{}.max_spheres;
  double particle_steps_per_cpu_s = 0.0;  // 0: the figure of record (docs/benchmarks.md)
};

void add_cost_options(CLI::App* cmd, CostCliOptions& o) {
  cmd->add_flag("--force", o.force, "run even when the cost estimate is above --max-spheres or the machine's memory");
  cmd->add_option("--max-spheres", o.max_spheres,
                  "refuse a run whose estimated sphere count is above this (unless --force)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--particle-steps-per-cpu-s", o.particle_steps_per_cpu_s,
                  "throughput behind the CPU-time estimate (default: the conveyor slice's figure in "
                  "docs/benchmarks.md)")
      ->check(CLI::PositiveNumber);
}

/// The estimate of case `c`; refused (InputError) above a limit unless --force.
pipeline::DemCostEstimate estimate_cost(const pipeline::DemCase& c, const CostCliOptions& o, const std::string& where,
                                        bool check, double parallel_runs = 1.0) {
  pipeline::DemCostModel model;
  if (o.particle_steps_per_cpu_s > 0.0) {
    model.particle_steps_per_cpu_s = o.particle_steps_per_cpu_s;
    model.throughput_source = "--particle-steps-per-cpu-s";
  }
  pipeline::DemCostEstimate e = pipeline::estimate_dem_cost(c, model);
  if (check && !o.force) {
    pipeline::DemCostEstimate together = e;  // parallel runs share the machine's memory
    together.memory_bytes *= parallel_runs;
    pipeline::DemCostLimits limits;
    limits.max_spheres = o.max_spheres;
    pipeline::check_dem_cost(together, limits, where);
  }
  return e;
}

struct DemRunCliOptions {
  std::string card;
  double rpm = 0.0;
  bool has_rpm = false;
  std::string out;
  int vtk_every = 0;
  std::string format = "text";
  std::vector<std::string> sets;
  int checkpoint_every = 0;
  std::string resume;
  int threads = 0;
  CostCliOptions cost;
  bool estimate_only = false;
};

struct DemSweepCliOptions {
  std::string card;
  std::string rpms;
  int jobs = 1;
  int threads = 0;
  double revolutions = 0.0;
  std::vector<std::string> sets;
  std::string out;
  std::string format = "text";
  CostCliOptions cost;
};

pipeline::CardOverrides parse_sets(const std::vector<std::string>& sets) {
  pipeline::CardOverrides out;
  for (const auto& s : sets) out.push_back(pipeline::parse_override(s));
  return out;
}

struct DemDensityCliOptions {
  std::string card;
  std::vector<std::string> sets;
  double target = 0.0;
  double tolerance = 0.0;  // 0: the card's
  int seeds = 0;           // 0: the card's
  OutputOptions output;
};

std::string fmt(double v) {  // five significant digits for the human-readable summary (JSON keeps all digits)
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.5g", v);
  return buffer;
}

void run_dem(const DemRunCliOptions& o) {
  const pipeline::DemCase c = pipeline::load_dem_case(o.card, parse_sets(o.sets));
  const pipeline::DemCostEstimate cost = estimate_cost(c, o.cost, "dem run " + o.card, !o.estimate_only);
  if (o.estimate_only) {
    OutputOptions out;
    out.format = o.format;
    emit(out, pipeline::dem_cost_text(cost) + "\n", pipeline::dem_cost_json(cost));
    return;
  }
  progress("dem run: " + pipeline::dem_cost_text(cost));
  pipeline::DemRunOptions opts;
  if (o.has_rpm) opts.rpm = o.rpm;
  opts.out_dir = o.out;
  opts.vtk_every = o.vtk_every;
  opts.checkpoint_every = o.checkpoint_every;
  opts.resume_dir = o.resume;
  opts.threads = o.threads;
  opts.progress = [](const std::string& line) { progress("dem run: " + line); };
  opts.progress_sink = &progress_sink();
  const auto outcome = pipeline::run_dem_case(c, opts);
  const auto& r = outcome.result;
  const io::Json j = pipeline::run_record_json(outcome.record, r);
  std::ostringstream t;
  t << "Case " << c.name << " (" << (c.conveyor.mode == dem::ConveyorMode::periodic ? "periodic slice" : "full conveyor")
    << "), " << fmt(o.has_rpm ? o.rpm : c.conveyor.speed_rpm) << " r/min, " << fmt(r.simulated_time_s) << " s simulated in "
    << r.steps << " steps of " << fmt(r.time_step_s) << " s\n"
    << "mass flow        " << fmt(r.mass_flow_kg_s) << " +- " << fmt(r.mass_flow_ci_kg_s) << " kg/s ("
    << fmt(100.0 * c.conveyor.confidence) << " % CI, batch means after t = " << fmt(r.steady_start_s) << " s";
  if (r.mass_flow.period_s > 0.0) {
    t << "; " << r.mass_flow.estimate.batches << " batches of " << r.mass_flow.estimate.batch_size
      << " revolution(s) of " << fmt(r.mass_flow.period_s) << " s, lag-1 correlation "
      << fmt(r.mass_flow.estimate.lag1_batch_correlation);
  }
  t << ")\n";
  if (r.prefill_count > 0) {
    t << "pre-fill         " << r.prefill_count << " spheres, conveying-section fill ratio "
      << fmt(r.prefill_fill_ratio) << " at t = 0\n";
  }
  t
    << "plug-flow bound  " << fmt(r.plug_flow_bound_kg_s) << " kg/s\n"
    << "fill ratio       " << fmt(r.fill_ratio.mean) << "\n"
    << "axial velocity   " << fmt(r.axial_velocity_m_s.mean) << " m/s\n"
    << "back-flow        " << fmt(r.backflow_kg_s.mean) << " kg/s (clearance annulus)\n"
    << "torque           " << fmt(r.torque_nm.mean) << " N m, power " << fmt(r.power_w.mean) << " W\n"
    << "mass balance     inserted " << r.ledger.inserted_count() << " = in system " << r.in_system_count
    << " + discharged " << r.ledger.discharged_count() << " (checked " << r.ledger.checks() << " times)\n";
  if (r.mean_overlap_ratio > 0.0) {
    t << "overlap          mean " << fmt(100.0 * r.mean_overlap_ratio) << " % of the radius, largest "
      << fmt(100.0 * r.max_overlap_ratio) << " %\n";
  }
  for (const auto& f : outcome.files) t << "wrote " << f.string() << "\n";
  OutputOptions out;
  out.format = o.format;
  emit(out, t.str(), j);
}

void run_sweep(const DemSweepCliOptions& o) {
  const pipeline::DemCase c = pipeline::load_dem_case(o.card, parse_sets(o.sets));
  const std::vector<double> rpms = parse_speed_list_rpm(o.rpms);
  const double parallel = static_cast<double>(std::min<std::size_t>(static_cast<std::size_t>(o.jobs), rpms.size()));
  const pipeline::DemCostEstimate cost = estimate_cost(c, o.cost, "dem sweep " + o.card, true, parallel);
  progress("dem sweep: per run at the card's duration, " + pipeline::dem_cost_text(cost));
  pipeline::DemSweepOptions opts;
  opts.out_dir = o.out;
  opts.jobs = o.jobs;
  opts.threads_per_run = o.threads;
  opts.revolutions = o.revolutions;
  opts.progress = [](const std::string& line) { progress("dem sweep: " + line); };
  opts.progress_sink = &progress_sink();
  const pipeline::DemSweepResult sweep = pipeline::run_dem_sweep(c, rpms, opts);
  std::ostringstream t;
  t << "Speed sweep of " << c.name << " (" << rpms.size() << " speeds, " << sweep.jobs << " parallel runs, "
    << fmt(sweep.wall_time_s) << " s)\n"
    << "   rpm   mass flow +- CI [kg/s]   bound [kg/s]   vol. eff.   fill   axial v [m/s]   torque [N m]   wall [s]   run [s]   batches\n";
  for (const auto& row : sweep.rows) {
    char line[256];
    std::snprintf(line, sizeof line, "%6.4g   %9.4g +- %-9.3g   %12.4g   %9.4g   %5.3g   %13.4g   %12.4g   %8.3g   %7.4g   %7zu%s\n",
                  row.rpm, row.mass_flow_kg_s, row.mass_flow_ci_kg_s, row.plug_flow_bound_kg_s,
                  row.volumetric_efficiency, row.fill_ratio, row.axial_velocity_m_s, row.torque_nm, row.wall_time_s,
                  row.duration_s, row.batches, row.enough_data ? "" : " (fewer than the card's batches)");
    t << line;
  }
  for (const auto& f : sweep.files) t << "wrote " << f.string() << "\n";
  OutputOptions out;
  out.format = o.format;
  emit(out, t.str(), pipeline::sweep_json(c, sweep));
}

void run_density(const DemDensityCliOptions& o) {
  const pipeline::DemCase c = pipeline::load_dem_case(o.card, parse_sets(o.sets));
  dem::DensitySearchOptions opts;
  opts.target_bulk_density_kg_m3 = o.target;
  opts.relative_tolerance = o.tolerance > 0.0 ? o.tolerance : c.density_tolerance;
  opts.seeds = o.seeds > 0 ? o.seeds : c.density_seeds;
  opts.progress = [](const std::string& line) { progress("dem density: " + line); };
  opts.progress_sink = &progress_sink();
  const auto r = dem::search_particle_density(c.density, opts);
  std::ostringstream t;
  t << "Particle density " << fmt(r.particle_density_kg_m3) << " +- " << fmt(r.standard_error_kg_m3)
    << " kg/m^3 (standard error over " << opts.seeds << " pours; one pour's spread " << fmt(r.seed_sd_kg_m3) << ")\n"
    << "simulated bulk density " << fmt(r.bulk_density_kg_m3) << " kg/m^3 for the target " << fmt(o.target)
    << " (relative error " << fmt(r.relative_error) << ", tolerance " << fmt(opts.relative_tolerance) << ", "
    << (r.converged ? "converged" : "NOT converged") << ": " << r.status << ") after " << r.evaluations
    << " fill tests\n"
    << "packing fraction " << fmt(r.packing_fraction_mean) << " +- " << fmt(r.packing_fraction_sd)
    << " (sd); rigid-sphere estimate target/phi = " << fmt(r.estimate_from_packing_kg_m3) << " kg/m^3\n";
  emit(o.output, t.str(), pipeline::density_search_json(c, r, o.target));
  if (!r.converged) {
    throw NumericalError("density search did not reach the tolerance (" + r.status +
                         "); raise --tolerance or use more particles");
  }
}

const CommandRegistrar reg(60, [](CLI::App& app) {
  CLI::App* dem = subcommand_group(app, "dem", "DEM screw-conveyor experiment and bulk-density calibration");
  {
    auto o = std::make_shared<DemRunCliOptions>();
    CLI::App* cmd = dem->add_subcommand(
        "run", "Run a conveyor case card (periodic slice or full conveyor); prints and writes the averaged outputs");
    cmd->add_option("case", o->card, "case card (models/cases/*.toml)")->required()->check(CLI::ExistingFile);
    cmd->add_option("--rpm", o->rpm, "screw speed [r/min], overrides the card")
        ->each([o](const std::string&) { o->has_rpm = true; });
    cmd->add_option("--out", o->out, "output directory: run.json, run.csv, samples.csv, VTK frames");
    cmd->add_option("--vtk-every", o->vtk_every, "write VTK frames every N-th output step (needs --out; 0: none)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--format", o->format, "text or json on standard output")
        ->check(CLI::IsMember({"text", "json"}))->capture_default_str();
    cmd->add_option("--set", o->sets,
                    "KEY=VALUE: set a case, material or geometry card key (e.g. particle_particle.friction=0.3); "
                    "repeatable, validated like the card");
    cmd->add_option("--checkpoint-every", o->checkpoint_every,
                    "write a restart checkpoint to OUT/checkpoint every N-th output step (needs --out; 0: none)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--resume", o->resume, "continue the run from the checkpoint in DIR (same case and --set)");
    cmd->add_option("--threads", o->threads,
                    "OpenMP threads of the run (default 0: OMP_NUM_THREADS if set, else every core; the result does "
                    "not depend on it)")
        ->check(CLI::Range(0, 4096));
    cmd->add_flag("--estimate", o->estimate_only,
                  "print the cost estimate (spheres, memory, steps, CPU time) and exit without running");
    add_cost_options(cmd, o->cost);
    cmd->callback([o] {
      if (o->vtk_every > 0 && o->out.empty()) {
        throw InputError("--vtk-every", "VTK frames need an output directory", "add --out DIR");
      }
      if (o->checkpoint_every > 0 && o->out.empty()) {
        throw InputError("--checkpoint-every", "checkpoints need an output directory", "add --out DIR");
      }
      run_dem(*o);
    });
  }
  {
    auto o = std::make_shared<DemSweepCliOptions>();
    CLI::App* cmd = dem->add_subcommand(
        "sweep", "Run a case at several screw speeds (parallel runs); writes sweep.csv, sweep.json and a PNG chart");
    cmd->add_option("case", o->card, "case card (models/cases/*.toml)")->required()->check(CLI::ExistingFile);
    cmd->add_option("--rpm", o->rpms,
                    "speeds [r/min]: a list 60,80,100,120,140, a range START:STOP:STEP such as 60:140:20, or both")
        ->required();
    cmd->add_option("--jobs", o->jobs, "runs at the same time (each deterministic; default 1)")
        ->check(CLI::Range(1, 64))->capture_default_str();
    cmd->add_option("--threads", o->threads,
                    "OpenMP threads of each run (default: OMP_NUM_THREADS if set, else cores/jobs); on a loaded "
                    "machine use 1")
        ->check(CLI::Range(0, 4096));
    cmd->add_option("--revolutions", o->revolutions,
                    "run every speed for this many screw revolutions (run.duration_s = N*60/rpm; the same number "
                    "of one-revolution batches at every speed; default: the card's run.duration_s)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--set", o->sets, "KEY=VALUE card override for every run (repeatable)");
    add_cost_options(cmd, o->cost);
    cmd->add_option("--out", o->out, "output directory: sweep.csv, sweep.json, mass_flow_vs_speed.png, rpm_*/")
        ->required();
    cmd->add_option("--format", o->format, "text or json on standard output")
        ->check(CLI::IsMember({"text", "json"}))->capture_default_str();
    cmd->callback([o] { run_sweep(*o); });
  }
  {
    auto o = std::make_shared<DemDensityCliOptions>();
    CLI::App* cmd = dem->add_subcommand(
        "density", "Search the particle density whose fill-and-scrape bulk density matches --target (regula falsi in a bracket; stops within the tolerance or within the pour-to-pour noise)");
    cmd->add_option("case", o->card, "case card with a [density] table")->required()->check(CLI::ExistingFile);
    cmd->add_option("--target", o->target, "measured bulk density [kg/m^3], e.g. 500.13")->required()
        ->check(CLI::PositiveNumber);
    cmd->add_option("--tolerance", o->tolerance, "relative tolerance on the bulk density (default: the card's)")
        ->check(CLI::Range(1e-4, 0.2));
    cmd->add_option("--seeds", o->seeds, "repeated pours for the uncertainty (default: the card's)")
        ->check(CLI::Range(2, 100));
    cmd->add_option("--set", o->sets, "KEY=VALUE card override (repeatable)");
    add_output_options(cmd, o->output);
    cmd->callback([o] { run_density(*o); });
  }
});

}  // namespace

}  // namespace auger::cli
