// A small screw-conveyor slice run threaded and serial: the target of the ThreadSanitizer run (.ci/tsan-dem) and a
// determinism check. The engine gathers pair forces per particle in a fixed order (src/dem/simulation.cpp), so
// the threaded run must reproduce the serial one bit for bit; any data race in the force, wall-contact, wall-load
// or integration loops would show up here as a TSan report or as differing positions.
//
// The case: one pitch of the study screw (HelicoidGeometry::study_conveyor(), rotating at 150 r/min) in its tube,
// periodic along the screw axis, a few hundred soft cohesive 5 mm spheres placed on a lattice clear of the flight,
// shaft and tube, falling under gravity onto the flight. parallel_threshold = 0 forces every loop onto all threads.
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdlib>
#include <memory>
#include <vector>

#include "auger/dem/helicoid.hpp"
#include "auger/dem/simulation.hpp"
#include "auger/dem/walls.hpp"

using namespace auger::dem;

namespace {

constexpr double sphere_radius_m = 0.005;

std::unique_ptr<Simulation> screw_slice(std::size_t parallel_threshold) {
  HelicoidGeometry g = HelicoidGeometry::study_conveyor();
  const double pitch = g.pitch_m;
  const double tube_radius = 0.5 * g.flight_outer_diameter_m + 0.004;
  // Flight and shaft reach one pitch beyond each end of the periodic cell so that images see a continuous screw.
  g.flight_start_m = g.shaft_start_m = -pitch;
  g.flight_end_m = g.shaft_end_m = 2.0 * pitch;
  g.shaft_end_caps = false;

  SimulationSettings s;
  s.box = Box{{0.0, -tube_radius - 0.01, -tube_radius - 0.01},
              {pitch, tube_radius + 0.01, tube_radius + 0.01},
              {true, false, false}};
  s.model.normal = NormalLaw::jkr;
  s.model.rolling = RollingLaw::epsd;
  s.parallel_threshold = parallel_threshold;
  s.sort_every_rebuilds = 2;
  auto sim = std::make_unique<Simulation>(s);
  const int m = sim->add_material(Material{"soft", 1000.0, 5e6, 0.3});
  InteractionProperties props;
  props.restitution = 0.4;
  props.friction = 0.5;
  props.rolling_friction = 0.1;
  props.surface_energy_j_m2 = 0.05;
  sim->set_interaction(m, m, props);
  auto screw = std::make_unique<HelicoidScrew>(g, 150.0, 0.0, m);
  auto tube = std::make_unique<CylinderWall>(Vec3{0, 0, 0}, Vec3{1, 0, 0}, tube_radius, -pitch, 2.0 * pitch, true, m);

  // Lattice in the annulus between shaft and flight tip; a site is used only if neither wall is within 1 mm.
  std::vector<WallContact> contacts;
  const double spacing = 2.0 * sphere_radius_m + 0.0015;
  const double r_min = 0.5 * g.shaft_diameter_m + sphere_radius_m + 0.001;
  const double r_max = tube_radius - sphere_radius_m - 0.001;
  for (double x = 0.5 * spacing; x < pitch; x += spacing) {
    for (double y = -r_max; y <= r_max; y += spacing) {
      for (double z = -r_max; z <= r_max; z += spacing) {
        const double r2 = y * y + z * z;
        if (r2 < r_min * r_min || r2 > r_max * r_max) continue;
        contacts.clear();
        screw->find_contacts({x, y, z}, sphere_radius_m, 0.001, contacts);
        tube->find_contacts({x, y, z}, sphere_radius_m, 0.001, contacts);
        bool clear = true;
        for (const auto& c : contacts) clear = clear && c.distance > sphere_radius_m + 0.001;
        if (clear) sim->add_particle({x, y, z}, {0, 0, 0}, sphere_radius_m, m);
      }
    }
  }
  sim->add_wall(std::move(screw));
  sim->add_wall(std::move(tube));
  sim->initialize();
  return sim;
}

}  // namespace

TEST(ThreadedScrew, ThreadedSliceMatchesSerialSliceBitForBit) {
  // 0.03 s simulated: about 400 steps of the automatic step (0.2 Rayleigh times of a 5 mm, 5 MPa sphere, about
  // 77 microseconds) and several neighbour-list rebuilds with spatial sorts; long enough for the spheres to land
  // on the flight (contacts with both walls and between spheres) yet seconds under ThreadSanitizer.
  constexpr double duration_s = 0.03;
  auto serial = screw_slice(static_cast<std::size_t>(-1));
  auto threaded = screw_slice(0);
  ASSERT_EQ(serial->particles().size(), threaded->particles().size());
  ASSERT_GT(serial->particles().size(), 200u) << "the lattice should hold a few hundred spheres";
  while (serial->time_s() < duration_s) serial->step();
  while (threaded->time_s() < duration_s) threaded->step();
  EXPECT_GT(serial->neighbor_rebuilds(), 1u);
  EXPECT_GT(serial->active_contacts(), 0u) << "the spheres never touched anything: the case tests nothing";
  ASSERT_EQ(serial->particles().size(), threaded->particles().size());
  std::vector<Vec3> by_id_serial(serial->particles().size()), by_id_threaded(serial->particles().size());
  std::vector<Vec3> v_serial(by_id_serial.size()), v_threaded(by_id_serial.size());
  for (std::size_t i = 0; i < serial->particles().size(); ++i) {
    by_id_serial[serial->particles().id[i]] = serial->particles().position_m[i];
    by_id_threaded[threaded->particles().id[i]] = threaded->particles().position_m[i];
    v_serial[serial->particles().id[i]] = serial->particles().velocity_m_s[i];
    v_threaded[threaded->particles().id[i]] = threaded->particles().velocity_m_s[i];
  }
  std::size_t differing = 0;
  for (std::size_t k = 0; k < by_id_serial.size(); ++k) {
    differing += !(by_id_serial[k] == by_id_threaded[k]) || !(v_serial[k] == v_threaded[k]);
  }
  EXPECT_EQ(differing, 0u) << "threaded and serial runs must agree bit for bit (fixed-order force gathering)";
  // The wall loads are summed per thread and then combined; their order may differ, so compare to rounding.
  const auto& ls = serial->wall_loads();
  const auto& lt = threaded->wall_loads();
  ASSERT_EQ(ls.size(), lt.size());
  for (std::size_t w = 0; w < ls.size(); ++w) {
    const double scale = 1e-9 + std::abs(ls[w].force_n.x) + std::abs(ls[w].force_n.y) + std::abs(ls[w].force_n.z);
    EXPECT_NEAR(ls[w].force_n.x, lt[w].force_n.x, 1e-9 * scale) << "wall " << w;
    EXPECT_NEAR(ls[w].force_n.z, lt[w].force_n.z, 1e-9 * scale) << "wall " << w;
  }
}
