#pragma once
// The packed-bed benchmark of issue #3: monodisperse spheres (R = 1 mm, ρ = 1320 kg/m³, E = 1.5e8 Pa, ν = 0.25,
// e = 0.3, μ = 0.5, JKR γ = 0.364 J/m²) on a jittered simple-cubic lattice of spacing 2.2 mm, x/y periodic,
// frictional floor at z = 0, dt = 3.2e-6 s, skin 0.2 mm, settled under gravity. The same bed as
// validation/benchmarks/packed_bed/lammps/settle.in, so that `auger bench packed-bed` and LAMMPS time the same work.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "auger/dem/simulation.hpp"

namespace auger::dem {

enum class PackedBedModel { hertz, jkr };

/// Lattice of the bed: nx × ny × nz sites (nx = ny, nz = 20).
struct PackedBedLattice {
  int nx = 0, ny = 0, nz = 0;
  std::size_t count() const noexcept { return static_cast<std::size_t>(nx) * ny * nz; }
};

/// The lattice for `particles` spheres: n²·20 with n >= 4 (20,480 = 32²·20, 100,820 = 71²·20). Throws
/// InputError (naming the nearest valid counts) otherwise.
PackedBedLattice packed_bed_lattice(std::size_t particles);

struct PackedBedSpec {
  std::size_t particles = 20480;
  PackedBedModel model = PackedBedModel::hertz;
  /// Tangential slot: `mindlin` (the bed, as LAMMPS `tangential mindlin`) or `mindlin_deresiewicz`.
  TangentialLaw tangential = TangentialLaw::mindlin;
  std::uint64_t seed = 48271;            ///< jitter and initial velocities
  double time_step_s = 3.2e-6;
  double skin_m = 2.0e-4;
  double lattice_spacing_m = 2.2e-3;
  double jitter_m = 0.8e-4;              ///< uniform in ±jitter per axis (LAMMPS displace_atoms random)
  double initial_speed_m_s = 0.1;        ///< uniform in ±speed per velocity component
  /// Loops over fewer items than this run on one thread (SimulationSettings::parallel_threshold).
  std::size_t parallel_threshold = 2048;
  /// SimulationSettings::keep_pair_forces: the bed removes no particle, so it need not store every pair's
  /// force (`auger bench packed-bed --keep-pair-forces` times the engine's default, which does).
  bool keep_pair_forces = false;
};

/// Material constants of the benchmark bed (SI).
struct PackedBedMaterial {
  static constexpr double radius_m = 1.0e-3;
  static constexpr double density_kg_m3 = 1320.0;
  static constexpr double youngs_modulus_pa = 1.5e8;
  static constexpr double poisson_ratio = 0.25;
  static constexpr double restitution = 0.3;
  static constexpr double friction = 0.5;
  static constexpr double surface_energy_j_m2 = 0.364;
};

/// Builds the simulation with the floor, the material and its model, without particles.
std::unique_ptr<Simulation> make_packed_bed_simulation(const PackedBedSpec& spec);
/// Adds the jittered lattice with random velocities (deterministic for a seed) to an empty simulation from
/// make_packed_bed_simulation.
void add_packed_bed_lattice(Simulation& simulation, const PackedBedSpec& spec);

/// Adds the spheres of a LAMMPS `write_data` file of atom style sphere (sections "Atoms # sphere": id type
/// diameter density x y z [ix iy iz], and "Velocities": id vx vy vz wx wy wz; image flags unwrap the
/// positions) to a simulation from make_packed_bed_simulation, in the file's id order, so that both codes time
/// the very same settled bed. Throws IoError for an unreadable or malformed file and InputError when its atom
/// count differs from `spec.particles` or its density from the bed's.
void add_lammps_sphere_data(Simulation& simulation, const PackedBedSpec& spec, const std::string& path);

struct SettleOutcome {
  std::size_t steps = 0;                 ///< steps run while settling
  double kinetic_energy_per_particle_j = 0.0;
  bool settled = false;                  ///< below the threshold before the cap
};

/// Steps in blocks of `check_every` until the mean kinetic energy per particle (translation + rotation) is
/// below `threshold_j` or `max_steps` have run (LAMMPS settle.in: fix halt every 1000 steps, 2.5e-12 J,
/// 40,000 steps). `progress` (may be empty) gets one line per block.
SettleOutcome settle_packed_bed(Simulation& simulation, double threshold_j = 2.5e-12, std::size_t max_steps = 40000,
                                std::size_t check_every = 1000,
                                const std::function<void(const std::string&)>& progress = {});

/// Number of particle–particle contacts with a force in the last evaluation, ×2 / N: the mean coordination
/// number (LAMMPS compute contact/atom averaged).
double packed_bed_coordination(const Simulation& simulation);

/// One timed run of the benchmark (what `auger bench packed-bed` does).
struct PackedBedBenchmarkOptions {
  PackedBedSpec spec;
  int threads = 1;                    ///< OpenMP threads (set for the whole process)
  std::size_t steps = 2000;           ///< timed steps per timed run
  /// Timed runs of `steps` steps each, one after the other; the fastest is reported (bench.in times two runs
  /// and run_vs_lammps.sh reports the faster: with 2 the two codes are measured alike).
  std::size_t timed_runs = 1;
  std::size_t relax_steps = 1000;     ///< untimed steps after loading the settled bed (bench.in: 1000)
  std::size_t settle_max_steps = 40000;
  double settle_threshold_j = 2.5e-12;
  /// Checkpoint of the settled bed: read when it exists, else written after settling; empty: settle, no cache.
  /// A side file `<cache_file>.settle` keeps the settling steps and final kinetic energy.
  std::string cache_file;
  /// A LAMMPS data file of the settled bed (settle.in's write_data): used instead of settling or the cache.
  std::string lammps_data_file;
  std::function<void(const std::string&)> progress;  ///< may be empty
};

struct PackedBedBenchmarkResult {
  PackedBedLattice lattice;
  std::size_t particles = 0, steps = 0, relax_steps = 0;
  int threads = 1;
  /// Wall time of each timed run, in order; the figures below are those of the fastest.
  std::vector<double> run_wall_s;
  double wall_s = 0.0;
  double particle_steps_per_s = 0.0;
  /// Processor time of the timed steps, all threads together (std::clock), and particle-steps per processor
  /// second: on a loaded machine this is the load-independent figure (compare with LAMMPS's "%CPU use").
  double cpu_s = 0.0;
  double particle_steps_per_cpu_s = 0.0;
  double contacts_per_particle = 0.0;        ///< mean particle–particle coordination number at the end
  double neighbor_pairs_per_particle = 0.0;  ///< Verlet-list pairs (half list) per particle
  std::size_t rebuilds = 0;                  ///< list rebuilds during the fastest timed run
  double time_step_s = 0.0;
  SettleOutcome settle;
  bool settled_from_cache = false;
  double kinetic_energy_per_particle_j = 0.0;  ///< at the end of the last timed run
};

/// Settles (Hertz, as LAMMPS settle.in does, whatever the timed normal law; with the spec's tangential slot, so
/// the cached springs mean what the timed slot expects) or loads the settled bed, relaxes it with the requested
/// model, and times `timed_runs` runs of `steps` steps. Throws InputError for a bad particle count or no timed
/// run, IoError for an unreadable cache.
PackedBedBenchmarkResult run_packed_bed_benchmark(const PackedBedBenchmarkOptions& options);

/// Sets the OpenMP thread count for the following runs (no-op without OpenMP); returns the count in effect.
int set_dem_threads(int threads);

}  // namespace auger::dem
