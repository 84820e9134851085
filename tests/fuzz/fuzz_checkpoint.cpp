// libFuzzer target: the DEM checkpoint reader auger::dem::Simulation::read_checkpoint (src/dem/checkpoint.cpp).
//
// A random byte string almost never gets past the magic bytes and the 64-bit FNV-1a checksum, so the input is a
// list of damages applied to a valid checkpoint of a small case (written once in LLVMFuzzerInitialize):
//   byte 0: bit 0 set: recompute the checksum after the damage (a damaged file whose checksum matches: the
//           reader's own checks must catch it); bit 1 set: truncate the file at a position from bytes 1-2;
//   then groups of 3 bytes: (offset high, offset low, value) overwrite one byte of the checkpoint (offset modulo
//           its length), and a trailing byte is appended as garbage.
// Properties on accepted files: the simulation continues with finite particle state, positive radii and
// masses, a finite positive time step and a finite time, and one step either succeeds or throws auger::Error.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "auger/core/error.hpp"
#include "auger/dem/simulation.hpp"
#include "auger/dem/walls.hpp"
#include "fuzz_common.hpp"

namespace {

using namespace auger::dem;

/// The case of every run: a periodic box with a floor, one cohesive material, a dozen spheres.
std::unique_ptr<Simulation> make_case() {
  SimulationSettings s;
  s.box = Box{{0, 0, 0}, {0.01, 0.01, 0.02}, {true, true, false}};
  s.model.normal = NormalLaw::jkr;
  s.model.rolling = RollingLaw::epsd;
  auto sim = std::make_unique<Simulation>(s);
  const int m = sim->add_material(Material{"soft", 2500.0, 5e6, 0.3});
  InteractionProperties props;
  props.restitution = 0.4;
  props.friction = 0.5;
  props.rolling_friction = 0.1;
  props.surface_energy_j_m2 = 0.02;
  sim->set_interaction(m, m, props);
  sim->add_wall(std::make_unique<PlaneWall>(Vec3{0, 0, 0}, Vec3{0, 0, 1}, m));
  return sim;
}

std::vector<unsigned char> valid_checkpoint;
std::string scratch_path;

std::uint64_t fnv1a(const unsigned char* data, std::size_t size) {  // as src/dem/checkpoint.cpp (FNV-1a 64)
  std::uint64_t hash = 14695981039346656037ULL;
  for (std::size_t k = 0; k < size; ++k) {
    hash ^= data[k];
    hash *= 1099511628211ULL;
  }
  return hash;
}

std::vector<unsigned char> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const char* dir = std::getenv("TMPDIR");
  scratch_path = std::string(dir ? dir : "/tmp") + "/auger-fuzz-checkpoint-" + std::to_string(::getpid()) + ".ckpt";
  auto sim = make_case();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k)  // touching neighbours, some on the floor: pair and wall histories exist
        sim->add_particle({(i + 0.5) * 1.9e-3, (j + 0.5) * 1.9e-3, (k + 0.5) * 1.9e-3}, {0.01 * i, 0, -0.01}, 1e-3, 0);
  sim->initialize();
  sim->run_steps(50);
  sim->write_checkpoint(scratch_path);
  valid_checkpoint = read_bytes(scratch_path);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using auger::fuzz::require;
  std::vector<unsigned char> bytes = valid_checkpoint;
  const unsigned mode = size > 0 ? data[0] : 0;
  std::size_t k = 1;
  if ((mode & 2U) && size >= 3) {
    bytes.resize((static_cast<std::size_t>(data[1]) << 8 | data[2]) % (bytes.size() + 1));
    k = 3;
  }
  for (; k + 3 <= size; k += 3) {
    if (bytes.empty()) break;
    bytes[(static_cast<std::size_t>(data[k]) << 8 | data[k + 1]) % bytes.size()] = data[k + 2];
  }
  if (k < size) bytes.push_back(data[k]);
  if ((mode & 1U) && bytes.size() >= 8) {
    const std::uint64_t h = fnv1a(bytes.data(), bytes.size() - 8);
    for (int b = 0; b < 8; ++b) bytes[bytes.size() - 8 + b] = static_cast<unsigned char>(h >> (8 * b));
  }
  {
    std::ofstream out(scratch_path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }
  auto sim = make_case();
  try {
    sim->read_checkpoint(scratch_path);
  } catch (const auger::Error&) {
    return 0;
  }
  const ParticleArrays& p = sim->particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    require(std::isfinite(p.position_m[i].x) && std::isfinite(p.position_m[i].y) && std::isfinite(p.position_m[i].z),
            "an accepted checkpoint has finite positions");
    require(std::isfinite(p.velocity_m_s[i].x) && std::isfinite(p.velocity_m_s[i].y) &&
                std::isfinite(p.velocity_m_s[i].z),
            "an accepted checkpoint has finite velocities");
    require(p.radius_m[i] > 0.0 && std::isfinite(p.radius_m[i]), "an accepted checkpoint has positive radii");
    require(p.mass_kg[i] > 0.0 && std::isfinite(p.mass_kg[i]), "an accepted checkpoint has positive masses");
  }
  require(std::isfinite(sim->time_s()), "an accepted checkpoint has a finite time");
  require(sim->time_step_s() > 0.0 && std::isfinite(sim->time_step_s()), "an accepted checkpoint has a positive step");
  try {
    sim->step();
  } catch (const auger::Error&) {
  }
  return 0;
}
