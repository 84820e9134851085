// Set-up of the packed-bed benchmark (issue #3), mirroring
// validation/benchmarks/packed_bed/lammps/settle.in.
#include "auger/dem/packed_bed.hpp"

#include <cctype>
#include <chrono>
#include <ctime>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "auger/core/error.hpp"
#include "auger/dem/walls.hpp"

#include <unistd.h>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace auger::dem {
namespace {

constexpr int bed_layers = 20;

/// Uniform double in [0, 1) from the top 53 bits of a 64-bit draw (portable, unlike std::uniform_real_distribution).
double unit_uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace

PackedBedLattice packed_bed_lattice(std::size_t particles) {
  const std::size_t per_layer = particles / bed_layers;
  const auto side = static_cast<std::size_t>(std::llround(std::sqrt(static_cast<double>(per_layer))));
  if (particles % bed_layers != 0 || side * side != per_layer || side < 4) {
    const std::size_t below = side > 4 ? (side - 1) : 4;
    std::ostringstream fix;
    fix << "give n*n*20 particles with n >= 4, e.g. 20480 (32x32x20) or 100820 (71x71x20); nearest: "
        << below * below * bed_layers << " or " << (below + 1) * (below + 1) * bed_layers;
    throw InputError("packed bed", std::to_string(particles) + " particles do not fill an n x n x 20 lattice",
                     fix.str());
  }
  return {static_cast<int>(side), static_cast<int>(side), bed_layers};
}

std::unique_ptr<Simulation> make_packed_bed_simulation(const PackedBedSpec& spec) {
  const PackedBedLattice lattice = packed_bed_lattice(spec.particles);
  SimulationSettings settings;
  const double a = spec.lattice_spacing_m;
  settings.box.lo = {0.0, 0.0, 0.0};
  // x, y periodic over the lattice; z bounds the cell grid only (LAMMPS box: 2 nz lattice spacings).
  settings.box.hi = {lattice.nx * a, lattice.ny * a, 2.0 * lattice.nz * a};
  settings.box.periodic = {true, true, false};
  settings.gravity_m_s2 = {0.0, 0.0, -9.81};  // settle.in: fix gravity 9.81
  settings.time_step_s = spec.time_step_s;
  settings.skin_m = spec.skin_m;
  settings.parallel_threshold = spec.parallel_threshold;
  settings.adaptive_threads = false;  // the benchmark times a fixed thread count, as LAMMPS runs a fixed rank count
  settings.keep_pair_forces = spec.keep_pair_forces;
  settings.model.normal = spec.model == PackedBedModel::jkr ? NormalLaw::jkr : NormalLaw::hertz;
  settings.model.damping = DampingLaw::restitution_elastic;
  settings.model.tangential = spec.tangential;
  settings.model.rolling = RollingLaw::none;
  auto simulation = std::make_unique<Simulation>(settings);
  Material m;
  m.name = "bench-sphere";
  m.density_kg_m3 = PackedBedMaterial::density_kg_m3;
  m.youngs_modulus_pa = PackedBedMaterial::youngs_modulus_pa;
  m.poisson_ratio = PackedBedMaterial::poisson_ratio;
  const int material = simulation->add_material(m);
  InteractionProperties p;
  p.restitution = PackedBedMaterial::restitution;
  p.friction = PackedBedMaterial::friction;
  p.rolling_friction = 0.0;
  p.surface_energy_j_m2 = spec.model == PackedBedModel::jkr ? PackedBedMaterial::surface_energy_j_m2 : 0.0;
  simulation->set_interaction(material, material, p);
  // The floor has the particles' material (LAMMPS wall/gran takes the pair coefficients).
  simulation->add_wall(std::make_unique<PlaneWall>(Vec3{0.0, 0.0, 0.0}, Vec3{0.0, 0.0, 1.0}, material));
  return simulation;
}

void add_packed_bed_lattice(Simulation& simulation, const PackedBedSpec& spec) {
  const PackedBedLattice lattice = packed_bed_lattice(spec.particles);
  std::mt19937_64 rng(spec.seed);
  const double a = spec.lattice_spacing_m;
  simulation.particles().reserve(lattice.count());
  auto symmetric = [&](double half_width) { return half_width * (2.0 * unit_uniform(rng) - 1.0); };
  for (int k = 0; k < lattice.nz; ++k) {
    for (int j = 0; j < lattice.ny; ++j) {
      for (int i = 0; i < lattice.nx; ++i) {
        // LAMMPS `lattice sc a origin 0.5 0.5 0.5`: sites at (i + 1/2) a.
        Vec3 x{(i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a};
        x += Vec3{symmetric(spec.jitter_m), symmetric(spec.jitter_m), symmetric(spec.jitter_m)};
        const Vec3 v{symmetric(spec.initial_speed_m_s), symmetric(spec.initial_speed_m_s),
                     symmetric(spec.initial_speed_m_s)};
        simulation.add_particle(x, v, PackedBedMaterial::radius_m, 0);
      }
    }
  }
}

void add_lammps_sphere_data(Simulation& simulation, const PackedBedSpec& spec, const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot open LAMMPS data file '" + path + "'; check the path (settle.in writes data/settled_<tag>.data)");
  struct Atom {
    Vec3 x, v, w;
    double radius = 0.0;
    bool has_velocity = false;
  };
  std::vector<Atom> atoms;
  std::vector<long> index_of_id;
  std::size_t declared = 0;
  double length[3] = {0.0, 0.0, 0.0};
  std::string line;
  enum class Section { header, atom_lines, velocity_lines, other } section = Section::header;
  std::size_t line_number = 0;
  auto malformed = [&](const std::string& what) {
    return IoError("LAMMPS data file '" + path + "', line " + std::to_string(line_number) + ": " + what +
                   "; write it again with settle.in (atom_style sphere)");
  };
  while (std::getline(in, line)) {
    ++line_number;
    if (line_number == 1) continue;  // the title line
    const std::size_t hash = line.find('#');
    const std::string body = line.substr(0, hash);
    std::istringstream fields(body);
    std::vector<std::string> words;
    for (std::string word; fields >> word;) words.push_back(word);
    if (words.empty()) continue;
    if (words[0] == "Atoms") {
      if (line.find("sphere") == std::string::npos) throw malformed("the Atoms section is not of atom style sphere");
      section = Section::atom_lines;
      continue;
    }
    if (words[0] == "Velocities") { section = Section::velocity_lines; continue; }
    if (std::isalpha(static_cast<unsigned char>(words[0][0]))) { section = Section::other; continue; }
    try {
      if (section == Section::header) {
        if (words.size() == 2 && words[1] == "atoms") declared = std::stoul(words[0]);
        if (words.size() == 4 && words[2].size() == 3 && words[2][1] == 'l' && words[2][2] == 'o') {
          const int axis = words[2][0] - 'x';
          if (axis >= 0 && axis < 3) length[axis] = std::stod(words[1]) - std::stod(words[0]);
        }
      } else if (section == Section::atom_lines) {
        if (words.size() != 7 && words.size() != 10) throw malformed("an Atoms line needs 7 or 10 numbers");
        const long id = std::stol(words[0]);
        if (id <= 0 || static_cast<std::size_t>(id) > declared) throw malformed("atom id " + words[0] + " out of range");
        if (std::abs(std::stod(words[3]) - PackedBedMaterial::density_kg_m3) > 1e-9 * PackedBedMaterial::density_kg_m3) {
          throw InputError("LAMMPS data file '" + path + "'", "density " + words[3] + " kg/m^3",
                           "use the bed of settle.in (density 1320 kg/m^3)");
        }
        if (index_of_id.empty()) index_of_id.assign(declared + 1, -1);
        Atom a;
        a.radius = 0.5 * std::stod(words[2]);
        a.x = {std::stod(words[4]), std::stod(words[5]), std::stod(words[6])};
        if (words.size() == 10) {
          for (int axis = 0; axis < 3; ++axis) a.x[axis] += std::stod(words[7 + axis]) * length[axis];
        }
        index_of_id[static_cast<std::size_t>(id)] = static_cast<long>(atoms.size());
        atoms.push_back(a);
      } else if (section == Section::velocity_lines) {
        if (words.size() != 7) throw malformed("a Velocities line needs 7 numbers");
        const long id = std::stol(words[0]);
        if (id <= 0 || static_cast<std::size_t>(id) >= index_of_id.size() || index_of_id[static_cast<std::size_t>(id)] < 0) {
          throw malformed("velocity of unknown atom " + words[0]);
        }
        Atom& a = atoms[static_cast<std::size_t>(index_of_id[static_cast<std::size_t>(id)])];
        a.v = {std::stod(words[1]), std::stod(words[2]), std::stod(words[3])};
        a.w = {std::stod(words[4]), std::stod(words[5]), std::stod(words[6])};
        a.has_velocity = true;
      }
    } catch (const std::logic_error&) {  // std::stod / std::stoul on a non-number
      throw malformed("'" + body + "' is not a line of numbers");
    }
  }
  if (atoms.size() != declared || declared == 0) {
    throw malformed("the header declares " + std::to_string(declared) + " atoms, the Atoms section holds " +
                    std::to_string(atoms.size()));
  }
  if (declared != spec.particles) {
    throw InputError("LAMMPS data file '" + path + "'", std::to_string(declared) + " atoms",
                     "give --particles " + std::to_string(declared) + " or the data file of a " +
                         std::to_string(spec.particles) + "-sphere bed");
  }
  simulation.particles().reserve(declared);
  for (std::size_t id = 1; id <= declared; ++id) {
    if (index_of_id[id] < 0) throw malformed("atom id " + std::to_string(id) + " is missing");
    const Atom& a = atoms[static_cast<std::size_t>(index_of_id[id])];
    simulation.add_particle(a.x, a.v, a.radius, 0, a.w);
  }
}

SettleOutcome settle_packed_bed(Simulation& simulation, double threshold_j, std::size_t max_steps,
                                std::size_t check_every, const std::function<void(const std::string&)>& progress) {
  SettleOutcome outcome;
  const double n = static_cast<double>(simulation.particles().size());
  if (n == 0.0) throw InputError("packed bed", "no particles to settle", "add the lattice first");
  if (check_every == 0) check_every = 1;
  while (outcome.steps < max_steps) {
    const std::size_t block = std::min(check_every, max_steps - outcome.steps);
    simulation.run_steps(block);
    outcome.steps += block;
    outcome.kinetic_energy_per_particle_j = simulation.kinetic_energy_j() / n;
    if (progress) {
      std::ostringstream line;
      line << "settling: step " << outcome.steps << "/" << max_steps << ", KE per particle "
           << outcome.kinetic_energy_per_particle_j << " J (target " << threshold_j << ")";
      progress(line.str());
    }
    if (outcome.kinetic_energy_per_particle_j < threshold_j) {
      outcome.settled = true;
      break;
    }
  }
  return outcome;
}

double packed_bed_coordination(const Simulation& simulation) {
  const double n = static_cast<double>(simulation.particles().size());
  return n > 0.0 ? 2.0 * static_cast<double>(simulation.active_pair_contacts()) / n : 0.0;
}

PackedBedBenchmarkResult run_packed_bed_benchmark(const PackedBedBenchmarkOptions& o) {
  namespace fs = std::filesystem;
  PackedBedBenchmarkResult r;
  r.lattice = packed_bed_lattice(o.spec.particles);  // InputError for a bad count, before anything runs
  if (o.timed_runs == 0) {
    throw InputError("packed bed benchmark", "timed_runs = 0", "time at least one run (timed_runs >= 1)");
  }
  r.threads = set_dem_threads(o.threads);
  r.steps = o.steps;
  r.relax_steps = o.relax_steps;
  auto say = [&](const std::string& line) {
    if (o.progress) o.progress(line);
  };
  auto sim = make_packed_bed_simulation(o.spec);
  const std::string note_file = o.cache_file + ".settle";
  if (!o.lammps_data_file.empty()) {
    say("settled bed from the LAMMPS data file " + o.lammps_data_file);
    add_lammps_sphere_data(*sim, o.spec, o.lammps_data_file);
    r.settle.settled = true;  // as LAMMPS left it
  } else if (!o.cache_file.empty() && fs::exists(o.cache_file)) {
    say("settled bed from " + o.cache_file);
    sim->read_checkpoint(o.cache_file);
    std::ifstream note(note_file);
    int settled = 0;
    if (note >> r.settle.steps >> r.settle.kinetic_energy_per_particle_j >> settled) r.settle.settled = settled != 0;
    r.settled_from_cache = true;
  } else {
    PackedBedSpec settle_spec = o.spec;
    settle_spec.model = PackedBedModel::hertz;
    auto settler = make_packed_bed_simulation(settle_spec);
    add_packed_bed_lattice(*settler, settle_spec);
    r.settle = settle_packed_bed(*settler, o.settle_threshold_j, o.settle_max_steps, 1000, o.progress);
    if (!r.settle.settled) {
      std::ostringstream line;
      line << "not settled below " << o.settle_threshold_j << " J within the cap of " << r.settle.steps
           << " steps (KE per particle " << r.settle.kinetic_energy_per_particle_j
           << " J; LAMMPS settle.in stops at its cap the same way); timing this bed";
      say(line.str());
    }
    // The timed model reads the bed through a checkpoint (particles, springs), as bench.in reads the data file.
    fs::path file = o.cache_file;
    if (file.empty()) {
      file = fs::temp_directory_path() /
             ("auger-packed-bed-" + std::to_string(static_cast<unsigned long>(::getpid())) + ".ckpt");
    } else if (file.has_parent_path()) {
      fs::create_directories(file.parent_path());
    }
    settler->write_checkpoint(file.string());
    sim->read_checkpoint(file.string());
    if (o.cache_file.empty()) {
      std::error_code ec;
      fs::remove(file, ec);
    } else {
      std::ofstream note(note_file);
      note.precision(17);
      note << r.settle.steps << " " << r.settle.kinetic_energy_per_particle_j << " " << (r.settle.settled ? 1 : 0)
           << "\n";
      say("cached the settled bed in " + o.cache_file);
    }
  }
  if (o.relax_steps > 0) {
    say("relaxing " + std::to_string(o.relax_steps) + " steps (untimed)");
    sim->run_steps(o.relax_steps);
  }
  const std::string what = std::to_string(o.steps) + " steps of " + std::to_string(sim->particles().size()) +
                           " particles (" + (o.spec.model == PackedBedModel::jkr ? "jkr" : "hertz") + ", " +
                           std::to_string(r.threads) + " thread(s))";
  for (std::size_t run = 0; run < o.timed_runs; ++run) {
    const std::size_t rebuilds_before = sim->neighbor_rebuilds();
    say(o.timed_runs > 1 ? "timing run " + std::to_string(run + 1) + " of " + std::to_string(o.timed_runs) + ": " + what
                         : "timing " + what);
    const std::clock_t cpu_start = std::clock();
    const auto start = std::chrono::steady_clock::now();
    sim->run_steps(o.steps);
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double cpu_s = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
    r.run_wall_s.push_back(wall_s);
    if (run == 0 || wall_s < r.wall_s) {
      r.wall_s = wall_s;
      r.cpu_s = cpu_s;
      r.rebuilds = sim->neighbor_rebuilds() - rebuilds_before;
    }
  }
  r.particles = sim->particles().size();
  const double n = static_cast<double>(r.particles);
  r.particle_steps_per_s = r.wall_s > 0.0 ? n * static_cast<double>(o.steps) / r.wall_s : 0.0;
  r.particle_steps_per_cpu_s = r.cpu_s > 0.0 ? n * static_cast<double>(o.steps) / r.cpu_s : 0.0;
  r.contacts_per_particle = packed_bed_coordination(*sim);
  r.neighbor_pairs_per_particle = static_cast<double>(sim->pair_count()) / n;
  r.time_step_s = sim->time_step_s();
  r.kinetic_energy_per_particle_j = sim->kinetic_energy_j() / n;
  return r;
}

int set_dem_threads(int threads) {
#ifdef _OPENMP
  if (threads > 0) omp_set_num_threads(threads);
  return omp_get_max_threads();
#else
  (void)threads;
  return 1;
#endif
}

}  // namespace auger::dem
