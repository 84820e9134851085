// bench_packed_bed PARTICLES hertz|jkr THREADS STEPS [CACHE_FILE|LAMMPS.data [RELAX_STEPS]]: one timed run of the packed bed
// (the same code path as `auger bench packed-bed`), printed as one JSON line. For profiling the engine
// (valgrind --tool=callgrind) without building the whole CLI. The final kinetic energy is printed to 17
// digits: a fingerprint of the run (an engine change that is meant to keep every bit shows the same value).
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>

#include "auger/dem/packed_bed.hpp"

int main(int argc, char** argv) {
  if (argc < 5) {
    std::cerr << "usage: bench_packed_bed PARTICLES hertz|jkr THREADS STEPS [CACHE_FILE|LAMMPS.data [RELAX_STEPS]]\n";
    return 2;
  }
  try {
    auger::dem::PackedBedBenchmarkOptions o;
    o.spec.particles = std::stoul(argv[1]);
    o.spec.model = std::string(argv[2]) == "jkr" ? auger::dem::PackedBedModel::jkr : auger::dem::PackedBedModel::hertz;
    o.threads = std::stoi(argv[3]);
    o.steps = std::stoul(argv[4]);
    if (argc > 5) {
      const std::string bed = argv[5];
      if (bed.size() > 5 && bed.substr(bed.size() - 5) == ".data") o.lammps_data_file = bed;  // LAMMPS write_data
      else o.cache_file = bed;
    }
    if (argc > 6) o.relax_steps = std::stoul(argv[6]);
    o.progress = [](const std::string& line) { std::cerr << "bench_packed_bed: " << line << "\n"; };
    const auto r = auger::dem::run_packed_bed_benchmark(o);
    std::printf("{\"particles\": %zu, \"model\": \"%s\", \"threads\": %d, \"steps\": %zu, \"wall_s\": %.6g, "
                "\"particle_steps_per_s\": %.6g, \"cpu_s\": %.6g, \"particle_steps_per_cpu_s\": %.6g, \"contacts_per_particle\": %.4f, \"neighbor_pairs_per_particle\": "
                "%.4f, \"rebuilds\": %zu, \"settle_steps\": %zu, \"settled\": %s, "
                "\"kinetic_energy_per_particle_j\": %.17g}\n",
                r.particles, argv[2], r.threads, r.steps, r.wall_s, r.particle_steps_per_s, r.cpu_s, r.particle_steps_per_cpu_s,
                r.contacts_per_particle,
                r.neighbor_pairs_per_particle, r.rebuilds, r.settle.steps, r.settle.settled ? "true" : "false",
                r.kinetic_energy_per_particle_j);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "bench_packed_bed: " << e.what() << "\n";
    return 1;
  }
}
