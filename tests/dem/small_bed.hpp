#pragma once
// Shared test helper: a small jittered lattice bed of spheres (the few-dozen-particle beds the DEM tests settle,
// checkpoint, thread and cut). Header-only; tests include it as "small_bed.hpp".
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "auger/dem/simulation.hpp"
#include "auger/dem/walls.hpp"

namespace auger::dem::test_beds {

/// A lattice of nx × ny × layers spheres: site (i, j, layer) at ((i + offset)·spacing, (j + offset)·spacing,
/// (layer + layer_offset)·layer_spacing) with radius uniform in [radius_min, radius_max] and velocity components
/// uniform in ±speed (z only when `vertical_speed`). Draws per site, in this order: radius, v_x, v_y, v_z.
struct SmallBedSpec {
  int nx = 4, ny = 4, layers = 3;
  double spacing_m = 2.5e-3;
  double layer_spacing_m = 2.1e-3;
  double offset = 0.5;
  double layer_offset = 0.6;
  double radius_min_m = 0.8e-3, radius_max_m = 1.0e-3;
  double speed_m_s = 0.1;
  bool vertical_speed = false;
  unsigned seed = 5;
};

/// The bed of the threaded force-pass tests: 5 × 5 × 4 spheres (2.4 mm apart, layers 2.2 mm apart, falling with
/// vertical speeds too) in a 12 mm periodic box, with pairs across every block boundary of the force pass.
inline SmallBedSpec threaded_test_bed_spec(unsigned seed) {
  SmallBedSpec bed;
  bed.nx = bed.ny = 5;
  bed.layers = 4;
  bed.spacing_m = 2.4e-3;
  bed.layer_spacing_m = 2.2e-3;
  bed.vertical_speed = true;
  bed.seed = seed;
  return bed;
}

/// The spheres added by add_small_bed.
struct SmallBed {
  std::vector<std::uint32_t> ids;
  double mass_kg = 0.0;
};

/// Adds the lattice of `spec` made of `material` to `sim`.
inline SmallBed add_small_bed(Simulation& sim, const SmallBedSpec& spec, int material) {
  std::mt19937 rng(spec.seed);
  std::uniform_real_distribution<double> radius(spec.radius_min_m, spec.radius_max_m);
  std::uniform_real_distribution<double> speed(-spec.speed_m_s, spec.speed_m_s);
  SmallBed bed;
  for (int layer = 0; layer < spec.layers; ++layer) {
    for (int i = 0; i < spec.nx; ++i) {
      for (int j = 0; j < spec.ny; ++j) {
        const double r = radius(rng);
        const double vx = speed(rng), vy = speed(rng);
        const double vz = spec.vertical_speed ? speed(rng) : 0.0;
        const Vec3 position{(i + spec.offset) * spec.spacing_m, (j + spec.offset) * spec.spacing_m,
                            (layer + spec.layer_offset) * spec.layer_spacing_m};
        bed.ids.push_back(sim.add_particle(position, {vx, vy, vz}, r, material));
        bed.mass_kg = bed.mass_kg + sim.particles().mass_kg.back();
      }
    }
  }
  return bed;
}

/// The usual soft cohesive test material: ρ = 2500 kg/m³, E = 5 MPa, ν = 0.3.
inline Material soft_test_material() { return Material{"soft", 2500.0, 5e6, 0.3}; }

/// A simulation with one material (`material`, interacting with itself by `properties`), a floor plane at z = 0
/// and the bed of `spec`; the box is x and y periodic over the lattice (nx·spacing × ny·spacing) and 0.03 m tall
/// unless `settings.box` was set (non-zero extent). Not initialised.
inline std::unique_ptr<Simulation> make_small_bed(SimulationSettings settings, const SmallBedSpec& spec,
                                                  const InteractionProperties& properties,
                                                  const Material& material = soft_test_material()) {
  if (settings.box.hi.x <= settings.box.lo.x) {
    settings.box = Box{{0, 0, 0}, {spec.nx * spec.spacing_m, spec.ny * spec.spacing_m, 0.03}, {true, true, false}};
  }
  auto sim = std::make_unique<Simulation>(settings);
  const int m = sim->add_material(material);
  sim->set_interaction(m, m, properties);
  sim->add_wall(std::make_unique<PlaneWall>(Vec3{0, 0, 0}, Vec3{0, 0, 1}, m));
  add_small_bed(*sim, spec, m);
  return sim;
}

}  // namespace auger::dem::test_beds
