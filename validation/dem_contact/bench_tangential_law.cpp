// bench_tangential_law PARTICLES hertz|jkr mindlin|mindlin_deresiewicz STEPS [CACHE_DIR]: the packed bed of
// `auger bench packed-bed` (make_packed_bed_simulation of include/auger/dem/packed_bed.hpp with
// PackedBedSpec::tangential set: same material, lattice, floor, time step, skin), settled with that slot
// (cached as CACHE_DIR/tangential_<model>_<law>_<N>.ckpt), then STEPS timed steps in timed_steps() — the function to give callgrind's --toggle-collect, so that the
// instruction count covers the timed steps only. Prints one JSON line (wall and processor time, contacts).
// Single-threaded by design (per-contact cost).
#include <chrono>
#include <cstdio>
#include <ctime>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>

#include "auger/dem/packed_bed.hpp"

using namespace auger::dem;

[[gnu::noinline]] void timed_steps(Simulation& sim, std::size_t steps) { sim.run_steps(steps); }

int main(int argc, char** argv) {
  if (argc < 5) {
    std::cerr << "usage: bench_tangential_law PARTICLES hertz|jkr mindlin|mindlin_deresiewicz STEPS [CACHE_DIR]\n";
    return 2;
  }
  try {
    PackedBedSpec spec;
    spec.particles = std::stoul(argv[1]);
    const std::string model = argv[2], law_name = argv[3];
    spec.model = model == "jkr" ? PackedBedModel::jkr : PackedBedModel::hertz;
    spec.tangential = law_name == "mindlin_deresiewicz" ? TangentialLaw::mindlin_deresiewicz : TangentialLaw::mindlin;
    const std::size_t steps = std::stoul(argv[4]);
    const std::string cache_dir = argc > 5 ? argv[5] : ".";
    const std::string cache = (std::filesystem::path(cache_dir) / ("tangential_" + model + "_" + law_name + "_" +
                                                                  std::to_string(spec.particles) + ".ckpt"))
                                  .string();
    auto sim = make_packed_bed_simulation(spec);  // the tangential slot through the spec
    if (std::filesystem::exists(cache)) {
      sim->read_checkpoint(cache);
    } else {
      add_packed_bed_lattice(*sim, spec);
      sim->initialize();
      const SettleOutcome s = settle_packed_bed(*sim, 2.5e-12, 40000, 1000, [](const std::string& line) {
        std::cerr << "settle: " << line << "\n";
      });
      std::cerr << "settled in " << s.steps << " steps: " << (s.settled ? "yes" : "no (cap)") << "\n";
      sim->write_checkpoint(cache);
    }
    sim->run_steps(200);  // relax with this slot (a checkpoint need not carry every history field)
    const auto wall_start = std::chrono::steady_clock::now();
    const std::clock_t cpu_start = std::clock();
    timed_steps(*sim, steps);
    const double cpu_s = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    const double particle_steps = static_cast<double>(sim->particles().size()) * static_cast<double>(steps);
    std::printf("{\"particles\": %zu, \"model\": \"%s\", \"tangential\": \"%s\", \"steps\": %zu, \"wall_s\": %.6g, "
                "\"cpu_s\": %.6g, \"particle_steps_per_cpu_s\": %.6g, \"pair_contacts_per_particle\": %.4f, "
                "\"contact_history_bytes\": %zu}\n",
                sim->particles().size(), model.c_str(), law_name.c_str(), steps, wall_s, cpu_s,
                particle_steps / cpu_s, 2.0 * static_cast<double>(sim->active_pair_contacts()) /
                                            static_cast<double>(sim->particles().size()),
                sizeof(ContactHistory));
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "bench_tangential_law: " << e.what() << "\n";
    return 1;
  }
}
