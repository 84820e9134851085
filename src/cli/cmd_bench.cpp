// `auger bench packed-bed`: DEM engine throughput on the settled packed bed of issue #3 (the same bed as the
// LAMMPS inputs in validation/benchmarks/packed_bed/lammps), with the settled bed cached as a checkpoint.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "auger/core/error.hpp"
#include "auger/dem/contact/registry.hpp"
#include "auger/dem/packed_bed.hpp"
#include "command.hpp"

namespace auger::cli {

namespace {

struct BenchPackedBedOptions {
  std::size_t particles = 20480;
  std::string model = "hertz";
  std::string tangential = "mindlin";
  bool keep_pair_forces = false;
  int threads = 1;
  std::size_t steps = 2000;
  std::size_t timed_runs = 1;
  std::size_t relax_steps = 1000;
  std::size_t settle_max_steps = 40000;
  std::uint64_t seed = 48271;
  std::string cache_dir;
  std::string lammps_data;
  bool no_cache = false;
  OutputOptions output;
};

std::string fmt(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", v);
  return buffer;
}

/// " (the fastest of N runs: a, b, ... s)" when there was more than one timed run, else "".
std::string runs_text(const std::vector<double>& run_wall_s) {
  if (run_wall_s.size() < 2) return "";
  std::string text = " (the fastest of " + std::to_string(run_wall_s.size()) + " runs:";
  for (std::size_t k = 0; k < run_wall_s.size(); ++k) text += (k == 0 ? " " : ", ") + fmt(run_wall_s[k]);
  return text + " s)";
}

/// $XDG_CACHE_HOME/auger/packed-bed, else <directory of the auger executable>/cache/packed-bed (the build
/// directory), else ./.auger-cache/packed-bed.
std::filesystem::path default_cache_dir() {
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg != nullptr && *xdg != '\0') {
    return std::filesystem::path(xdg) / "auger" / "packed-bed";
  }
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec && exe.has_parent_path()) return exe.parent_path() / "cache" / "packed-bed";
  return std::filesystem::path(".auger-cache") / "packed-bed";
}

void run_packed_bed(const BenchPackedBedOptions& o) {
  dem::PackedBedBenchmarkOptions b;
  b.spec.particles = o.particles;
  b.spec.model = o.model == "jkr" ? dem::PackedBedModel::jkr : dem::PackedBedModel::hertz;
  b.spec.tangential = dem::contact::law_from_name<dem::TangentialLaw>(o.tangential, "bench packed-bed --tangential");
  b.spec.seed = o.seed;
  b.spec.keep_pair_forces = o.keep_pair_forces;
  const dem::PackedBedLattice lattice = dem::packed_bed_lattice(o.particles);  // InputError for a bad count
  b.threads = o.threads;
  b.steps = o.steps;
  b.timed_runs = o.timed_runs;
  b.relax_steps = o.relax_steps;
  b.settle_max_steps = o.settle_max_steps;
  if (!o.no_cache) {
    const std::filesystem::path dir = o.cache_dir.empty() ? default_cache_dir() : std::filesystem::path(o.cache_dir);
    b.cache_file = (dir / ("settled_" + std::to_string(lattice.nx) + "x" + std::to_string(lattice.ny) + "x" +
                           std::to_string(lattice.nz) + "_seed" + std::to_string(o.seed) +
                           // The bed settles with the timed tangential slot (its springs are loads in N for
                           // mindlin_deresiewicz, displacements in m for mindlin): one cache per slot.
                           (o.tangential == "mindlin" ? "" : "_" + o.tangential) + ".ckpt"))
                       .string();
  }
  b.lammps_data_file = o.lammps_data;
  b.progress = [](const std::string& line) { progress("bench packed-bed: " + line); };
  const dem::PackedBedBenchmarkResult r = dem::run_packed_bed_benchmark(b);

  io::Json j{{"benchmark", "packed-bed"},
             {"model", o.model},
             {"tangential", o.tangential},
             {"keep_pair_forces", o.keep_pair_forces},
             {"particles", r.particles},
             {"lattice", {lattice.nx, lattice.ny, lattice.nz}},
             {"steps", r.steps},
             {"threads", r.threads},
             {"timed_runs", r.run_wall_s.size()},
             {"run_wall_s", r.run_wall_s},
             {"wall_s", io::json_number(r.wall_s)},
             {"particle_steps_per_s", io::json_number(r.particle_steps_per_s)},
             {"cpu_s", io::json_number(r.cpu_s)},
             {"particle_steps_per_cpu_s", io::json_number(r.particle_steps_per_cpu_s)},
             {"contacts_per_particle", io::json_number(r.contacts_per_particle)},
             {"neighbor_pairs_per_particle", io::json_number(r.neighbor_pairs_per_particle)},
             {"rebuilds", r.rebuilds},
             {"dt_s", r.time_step_s},
             {"relax_steps", r.relax_steps},
             {"settle_steps", r.settle.steps},
             {"settled", r.settle.settled},
             {"settled_from_cache", r.settled_from_cache},
             {"settle_kinetic_energy_per_particle_j", io::json_number(r.settle.kinetic_energy_per_particle_j)},
             {"kinetic_energy_per_particle_j", io::json_number(r.kinetic_energy_per_particle_j)},
             {"cache_file", b.cache_file},
             {"lammps_data_file", o.lammps_data}};
  std::ostringstream t;
  t << "packed bed " << lattice.nx << "x" << lattice.ny << "x" << lattice.nz << " = " << r.particles << " spheres, "
    << o.model << " + " << o.tangential << ", " << r.threads << " thread(s)\n"
    << "timed            " << r.steps << " steps in " << fmt(r.wall_s) << " s" << runs_text(r.run_wall_s) << " = "
    << fmt(r.particle_steps_per_s)
    << " particle-steps/s (" << fmt(r.particle_steps_per_cpu_s) << " per processor second)\n"
    << "contacts         " << fmt(r.contacts_per_particle) << " per particle (neighbour pairs "
    << fmt(r.neighbor_pairs_per_particle) << " per particle, " << r.rebuilds << " list rebuilds)\n"
    << "settling         " << r.settle.steps << " steps" << (r.settled_from_cache ? " (cached)" : "") << ", "
    << (r.settle.settled ? "settled" : "stopped at the cap") << " (KE per particle "
    << fmt(r.settle.kinetic_energy_per_particle_j) << " J)\n";
  emit(o.output, t.str(), j);
}

const CommandRegistrar reg(80, [](CLI::App& app) {
  CLI::App* bench = subcommand_group(app, "bench", "Performance benchmarks of the engines");
  auto o = std::make_shared<BenchPackedBedOptions>();
  CLI::App* cmd = bench->add_subcommand(
      "packed-bed",
      "Time S steps of the settled packed bed of issue #3 (R = 1 mm, rho = 1320, E = 1.5e8, nu = 0.25, e = 0.3, "
      "mu = 0.5, JKR gamma = 0.364 J/m^2, dt = 3.2e-6 s, skin 0.2 mm, x/y periodic, floor at z = 0); the same bed "
      "as the LAMMPS inputs of validation/benchmarks/packed_bed");
  cmd->add_option("--particles", o->particles,
                  "number of spheres: n*n*20 with n >= 4 (20480 = 32x32x20, 100820 = 71x71x20)")
      ->capture_default_str();
  cmd->add_option("--model", o->model, "normal contact law (Mindlin friction in both)")
      ->check(CLI::IsMember({"hertz", "jkr"}))->capture_default_str();
  cmd->add_option("--tangential", o->tangential,
                  "tangential slot: mindlin (the issue's bed, LAMMPS tangential mindlin) or mindlin_deresiewicz "
                  "(partial slip; the bed is then settled and cached with it)")
      ->check(CLI::IsMember({"mindlin", "mindlin_deresiewicz"}))->capture_default_str();
  cmd->add_option("--threads", o->threads, "OpenMP threads")->check(CLI::Range(1, 1024))->capture_default_str();
  cmd->add_option("--steps", o->steps, "timed steps per timed run")
      ->check(CLI::Range(1, 100000000))
      ->capture_default_str();
  cmd->add_option("--timed-runs", o->timed_runs,
                  "timed runs of --steps steps, one after the other; the fastest is reported (LAMMPS bench.in "
                  "times 2 and run_vs_lammps.sh reports its faster: give 2 to measure both codes alike)")
      ->check(CLI::Range(1, 1000))->capture_default_str();
  cmd->add_option("--relax-steps", o->relax_steps, "untimed steps after loading the settled bed (as bench.in)")
      ->capture_default_str();
  cmd->add_option("--settle-max-steps", o->settle_max_steps,
                  "cap on the settling steps (stops earlier once KE per particle < 2.5e-12 J)")
      ->check(CLI::Range(1, 100000000))->capture_default_str();
  cmd->add_option("--seed", o->seed, "seed of the lattice jitter and initial velocities")->capture_default_str();
  cmd->add_option("--settled-cache", o->cache_dir,
                  "directory of the cached settled beds (default: $XDG_CACHE_HOME/auger/packed-bed, else "
                  "cache/packed-bed next to the auger executable)");
  cmd->add_option("--lammps-data", o->lammps_data,
                  "start from this LAMMPS write_data file of the settled bed (settle.in) instead of settling: both "
                  "codes then time the very same bed")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--no-cache", o->no_cache, "settle afresh and do not write the cache");
  cmd->add_flag("--keep-pair-forces", o->keep_pair_forces,
                "store every pair's force each step as the engine does by default (needed only to remove particles "
                "between steps; the bed removes none, so by default it does not)");
  add_output_options(cmd, o->output);
  cmd->callback([o] { run_packed_bed(*o); });
});

}  // namespace

}  // namespace auger::cli
