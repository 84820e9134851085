#pragma once
// The soft-sphere conveyor material shared by the conveyor tests: coarse spheres of r = 5 mm (E = 5 MPa) in the
// study's screw and tube at 150 r/min, so that a slice or a short full conveyor runs in seconds. Each test sets its
// mode, radii, lengths and times on top.
#include "auger/dem/conveyor.hpp"

namespace auger::test_conveyor {

inline dem::ConveyorCase soft_sphere_conveyor() {
  dem::ConveyorCase c;
  c.particles.radius_min_m = c.particles.radius_max_m = 0.005;
  c.particles.material = dem::Material{"coarse", 1000.0, 5e6, 0.3};
  c.contacts.wall_material = dem::Material{"steel", 7800.0, 5e6, 0.3};
  c.contacts.particle_particle.friction = 0.5;
  c.contacts.particle_wall.friction = 0.4;
  c.bulk_density_kg_m3 = 600.0;
  c.speed_rpm = 150.0;
  return c;
}

}  // namespace auger::test_conveyor
