// The turning screw searched only near the particles within reach at the last list build
// (Wall::surface_speed_bound_m_s) against the same screw searched for every particle at every step: the same run
// bit for bit. The unmasked run carries a contact-free dummy wall with the screw's speed bound, so that both runs
// rebuild their lists at the same steps (the list order, and with it the force summation, then agree).
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <random>

#include "auger/dem/helicoid.hpp"
#include "auger/dem/simulation.hpp"
#include "auger/dem/walls.hpp"

using namespace auger::dem;

namespace {

/// The screw, searched for every particle (infinite speed bound).
class UnmaskedScrew final : public Wall {
 public:
  explicit UnmaskedScrew(const HelicoidScrew& screw) : Wall(screw.material_id()), screw_(screw) {}
  void set_time(double time_s) override { screw_.set_time(time_s); }
  void find_contacts(const Vec3& centre, double radius, double range, std::vector<WallContact>& out) const override {
    screw_.find_contacts(centre, radius, range, out);
  }
  Vec3 angular_velocity_rad_s() const override { return screw_.angular_velocity_rad_s(); }
  std::string describe() const override { return "unmasked " + screw_.describe(); }

 private:
  HelicoidScrew screw_;
};

/// Touches nothing; moves (as far as the engine knows) at `speed`: the rebuild trigger of a masked moving wall.
class SpeedOnlyWall final : public Wall {
 public:
  SpeedOnlyWall(double speed, int material) : Wall(material), speed_(speed) {}
  void find_contacts(const Vec3&, double, double, std::vector<WallContact>&) const override {}
  double surface_speed_bound_m_s() const override { return speed_; }
  std::string describe() const override { return "speed-only wall"; }

 private:
  double speed_;
};

HelicoidGeometry screw_geometry() {
  HelicoidGeometry g;
  g.pitch_m = 0.05;
  g.shaft_diameter_m = 0.015;
  g.flight_outer_diameter_m = 0.05;
  g.flight_thickness_m = 0.002;
  g.flight_start_m = g.shaft_start_m = 0.0;
  g.flight_end_m = g.shaft_end_m = 0.1;
  return g;
}

struct Final {
  std::vector<Vec3> position, velocity;
  std::size_t rebuilds = 0;
};

Final run(bool masked, std::size_t count, double clearance_m) {
  SimulationSettings s;
  s.box = Box{{-0.01, -0.03, -0.03}, {0.11, 0.03, 0.03}, {false, false, false}};
  s.model.normal = NormalLaw::jkr;
  s.model.rolling = RollingLaw::constant_torque;
  // No gravity: the spheres rest until a flight reaches them, so only the screw's own motion can make the list
  // (and with it the masks) be rebuilt before it gets there.
  s.gravity_m_s2 = {0, 0, 0};
  Simulation sim(s);
  const int m = sim.add_material(Material{"soft", 1000.0, 5e6, 0.3});
  InteractionProperties props;
  props.restitution = 0.3;
  props.friction = 0.5;
  props.rolling_friction = 0.1;
  props.surface_energy_j_m2 = 0.05;
  sim.set_interaction(m, m, props);
  const HelicoidScrew screw(screw_geometry(), 400.0, 0.0, m);  // fast, so the screw's motion triggers rebuilds
  if (masked) {
    sim.add_wall(std::make_unique<HelicoidScrew>(screw));
  } else {
    sim.add_wall(std::make_unique<UnmaskedScrew>(screw));
  }
  sim.add_wall(std::make_unique<CylinderWall>(Vec3{0, 0, 0}, Vec3{1, 0, 0}, 0.028, -0.01, 0.11, true, m));
  if (!masked) sim.add_wall(std::make_unique<SpeedOnlyWall>(screw.surface_speed_bound_m_s(), m));
  // `count` spheres of 2 mm radius at random places `clearance_m` clear of the screw, clear of the tube and each other.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> ux(0.005, 0.095), ur(-0.025, 0.025);
  std::vector<Vec3> placed;
  std::vector<WallContact> touching;
  const double r = 0.002;
  for (int attempt = 0; attempt < 20000 && placed.size() < count; ++attempt) {
    const Vec3 p{ux(rng), ur(rng), ur(rng)};
    if (p.y * p.y + p.z * p.z > (0.028 - r) * (0.028 - r)) continue;
    touching.clear();
    screw.find_contacts(p, r, clearance_m, touching);
    if (!touching.empty()) continue;
    bool clear = true;
    for (const Vec3& q : placed) clear = clear && norm2(p - q) > 4.2 * r * r * 1.05;
    if (!clear) continue;
    placed.push_back(p);
    sim.add_particle(p, Vec3{}, r, m);
  }
  EXPECT_GE(placed.size(), count * 4 / 5);
  sim.initialize();
  while (sim.time_s() < 0.15) sim.step();
  Final out;
  out.position = sim.particles().position_m;
  out.velocity = sim.particles().velocity_m_s;
  out.rebuilds = sim.neighbor_rebuilds();
  return out;
}

bool same(const Vec3& a, const Vec3& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_same_run(std::size_t count, double clearance_m) {
  const Final masked = run(true, count, clearance_m), unmasked = run(false, count, clearance_m);
  EXPECT_EQ(masked.rebuilds, unmasked.rebuilds);
  ASSERT_EQ(masked.position.size(), unmasked.position.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < masked.position.size(); ++i) {
    if (!same(masked.position[i], unmasked.position[i]) || !same(masked.velocity[i], unmasked.velocity[i])) ++differing;
  }
  EXPECT_EQ(differing, 0u);
  // The screw carried the spheres round: the run is not a trivial one (spheres at rest far from the screw).
  double speed2 = 0.0;
  for (const Vec3& v : masked.velocity) speed2 = std::max(speed2, norm2(v));
  EXPECT_GT(std::sqrt(speed2), 0.1);
}

}  // namespace

TEST(MovingWallMask, MaskedScrewGivesTheUnmaskedRunBitForBit) {
  // 250 spheres, some near the flights from the start: the moving spheres rebuild the list every few steps.
  expect_same_run(250, 0.0002);
}

TEST(MovingWallMask, ScrewReachesSpheresAtRestThatNoRebuildWouldRefresh) {
  // 8 spheres at rest, each at least 4 mm (beyond the mask's reach) from the screw: nothing moves until a flight
  // arrives, so only the screw's own motion can refresh the masks before it gets there (a mask that went stale
  // would let the flight pass through the spheres, and the runs would differ).
  expect_same_run(8, 0.004);
}
