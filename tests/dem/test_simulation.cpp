// Engine-level checks: tangential history geometry, Coulomb sliding, rolling resistance, integrator order,
// history through rebuilds and reordering, settling to rest, time-step checks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <random>

#include "auger/core/error.hpp"
#include "auger/dem/packed_bed.hpp"  // set_dem_threads
#include "auger/dem/simulation.hpp"
#include "auger/dem/walls.hpp"
#include "small_bed.hpp"

using namespace auger::dem;

namespace {

constexpr double g = 9.80665;
constexpr double radius = 1e-3;
const Material glass{"glass-like", 2500.0, 1e8, 0.3};

double sphere_mass(double r, double rho) { return rho * 4.0 / 3.0 * std::numbers::pi * r * r * r; }

// Equilibrium overlap of a sphere resting on a rigid-ish wall of the same material: m g = (4/3)E*√R δ^{3/2}.
double resting_overlap(const Material& m) {
  const double e_eff = effective_youngs_modulus(m.youngs_modulus_pa, m.poisson_ratio, m.youngs_modulus_pa,
                                                m.poisson_ratio);
  const double w = sphere_mass(radius, m.density_kg_m3) * g;
  return std::pow(3.0 * w / (4.0 * e_eff * std::sqrt(radius)), 2.0 / 3.0);
}

struct Single {
  std::unique_ptr<Simulation> sim;
  int material = 0;
};

Single sphere_on_floor(ContactModelChoice choice, InteractionProperties props, Vec3 velocity, Vec3 omega,
                       double overlap_factor = 1.0, double dt = 0.0) {
  SimulationSettings s;
  s.box = Box{{-1, -1, -0.01}, {1, 1, 0.05}, {false, false, false}};
  s.model = choice;
  s.time_step_s = dt;
  Single out;
  out.sim = std::make_unique<Simulation>(s);
  out.material = out.sim->add_material(glass);
  out.sim->set_interaction(out.material, out.material, props);
  out.sim->add_wall(std::make_unique<PlaneWall>(Vec3{0, 0, 0}, Vec3{0, 0, 1}, out.material));
  out.sim->add_particle({0, 0, radius - overlap_factor * resting_overlap(glass)}, velocity, radius, out.material,
                        omega);
  out.sim->initialize();
  return out;
}

}  // namespace

TEST(TangentialHistory, SpringIsRotatedIntoTheNewTangentPlane) {
  ContactModelChoice choice;
  choice.damping = DampingLaw::none;
  InteractionProperties props;
  props.friction = 10.0;  // never slides here
  const PairModel model = build_pair_model(choice, glass, glass, props, "test");
  ContactHistory history;
  ContactKinematics k;
  k.normal = {0, 0, 1};
  k.overlap_m = 1e-6;
  k.r_eff_m = 5e-4;
  k.m_eff_kg = 1e-5;
  k.velocity_m_s = {1.0, 0, 0};
  ContactForce f;
  const double dt = 1e-7;
  ASSERT_TRUE(evaluate_contact(model, k, dt, history, f));
  EXPECT_NEAR(history.tangential_spring_m.x, dt, 1e-20);
  // Tilt the contact normal by 30° about y with no relative motion: the spring must lie in the new tangent
  // plane with its length kept, and the tangential force must be −S_t ξ.
  const double theta = std::numbers::pi / 6.0;
  k.normal = {std::sin(theta), 0, std::cos(theta)};
  k.velocity_m_s = {};
  ASSERT_TRUE(evaluate_contact(model, k, dt, history, f));
  EXPECT_NEAR(dot(history.tangential_spring_m, k.normal), 0.0, 1e-22);
  EXPECT_NEAR(norm(history.tangential_spring_m), dt, 1e-20);
  const double s_t = tangential_stiffness_from_radius(std::sqrt(k.r_eff_m * k.overlap_m), model.g_eff_pa);
  EXPECT_NEAR(norm(f.tangential_force_n), s_t * dt, 1e-12 * s_t * dt);
  EXPECT_NEAR(dot(f.tangential_force_n, k.normal), 0.0, 1e-12 * s_t * dt);
}

TEST(TangentialHistory, CoulombCapAndJkrContactPersistence) {
  ContactModelChoice choice;
  choice.normal = NormalLaw::jkr;
  InteractionProperties props;
  props.friction = 0.3;
  props.surface_energy_j_m2 = 0.1;
  const PairModel model = build_pair_model(choice, glass, glass, props, "test");
  ContactKinematics k;
  k.normal = {0, 0, 1};
  k.r_eff_m = 5e-4;
  k.m_eff_kg = 1e-5;
  k.velocity_m_s = {0.1, 0, 0};
  ContactHistory history;
  ContactForce f;
  k.overlap_m = -1e-9;  // approaching but not touched: no force
  EXPECT_FALSE(evaluate_contact(model, k, 1e-6, history, f));
  k.overlap_m = 1e-7;
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(evaluate_contact(model, k, 1e-6, history, f));
  // Sliding: |F_t| = μ (F_n,elastic + 2F_c) (Thornton's offset, the default cap).
  const double a = contact_radius_from_overlap(k.overlap_m, k.r_eff_m, model.e_eff_pa, model.gamma_j_m2);
  const double cap = 0.3 * (jkr_force_from_radius(a, k.r_eff_m, model.e_eff_pa, model.gamma_j_m2) +
                            2.0 * jkr_pull_off_force(k.r_eff_m, model.gamma_j_m2));
  EXPECT_NEAR(norm(f.tangential_force_n), cap, 1e-12 * cap);
  EXPECT_LT(f.tangential_force_n.x, 0.0);
  // Pulled apart to negative overlap above the break-off: still in contact, attractive, damping finite.
  k.velocity_m_s = {0, 0, 1e-3};
  const double delta_break = model.break_off_overlap(k.r_eff_m);
  k.overlap_m = 0.9 * delta_break;
  ASSERT_TRUE(evaluate_contact(model, k, 1e-6, history, f));
  EXPECT_LT(f.normal_force_n, 0.0);
  EXPECT_TRUE(std::isfinite(f.normal_force_n));
  k.overlap_m = 1.01 * delta_break;
  EXPECT_FALSE(evaluate_contact(model, k, 1e-6, history, f));
  EXPECT_EQ(history.touching, 0u);
  k.overlap_m = 0.5 * delta_break;  // once broken, no force until the surfaces touch again
  EXPECT_FALSE(evaluate_contact(model, k, 1e-6, history, f));
}

TEST(SlidingSphere, CoulombFrictionGivesFiveSeventhsRolling) {
  // A sphere launched sliding (v0, ω = 0) on a plane: friction μmg decelerates it until v = ωR, after which it
  // rolls at v = (5/7)v0 (rigid-body mechanics; reached at t = 2v0/(7μg)). Tolerance 1 %: the elastic
  // tangential spring stores a little energy at the transition.
  const double v0 = 0.1, mu = 0.3;
  InteractionProperties props;
  props.friction = mu;
  props.restitution = 0.5;
  Single s = sphere_on_floor(ContactModelChoice{}, props, {v0, 0, 0}, {0, 0, 0});
  const double t_roll = 2.0 * v0 / (7.0 * mu * g);
  bool ratio_checked = false;
  while (s.sim->time_s() < 2.0 * t_roll) {
    s.sim->step();
    if (!ratio_checked && s.sim->time_s() > 0.5 * t_roll) {
      const WallLoad& load = s.sim->wall_loads()[0];
      EXPECT_NEAR(-load.force_n.x / -load.force_n.z, -mu, 1e-3 * mu);  // friction opposes the motion, = μ F_n
      ratio_checked = true;
    }
  }
  const auto& p = s.sim->particles();
  EXPECT_NEAR(p.velocity_m_s[0].x, 5.0 / 7.0 * v0, 0.01 * 5.0 / 7.0 * v0);
  EXPECT_NEAR(p.angular_velocity_rad_s[0].y * radius, 5.0 / 7.0 * v0, 0.01 * 5.0 / 7.0 * v0);
}

TEST(RollingResistance, ConstantTorqueDeceleratesAtFiveSeventhsMuRG) {
  // Model A torque M = μ_r R |F_n| on a sphere rolling without slip: a = −M/(mR(1 + I/(mR²))) = −(5/7)μ_r g.
  // Measured over 0.1 s of steady rolling; tolerance 2 % (stick–slip micro-oscillation of the tangential spring).
  const double v0 = 0.1, mu_r = 0.05;
  ContactModelChoice choice;
  choice.rolling = RollingLaw::constant_torque;
  InteractionProperties props;
  props.friction = 0.5;
  props.rolling_friction = mu_r;
  Single s = sphere_on_floor(choice, props, {v0, 0, 0}, {0, v0 / radius, 0});
  while (s.sim->time_s() < 0.02) s.sim->step();
  const double t1 = s.sim->time_s(), v1 = s.sim->particles().velocity_m_s[0].x;
  while (s.sim->time_s() < 0.12) s.sim->step();
  const double t2 = s.sim->time_s(), v2 = s.sim->particles().velocity_m_s[0].x;
  const double decel = (v1 - v2) / (t2 - t1);
  std::printf("rolling deceleration %.6g m/s^2, predicted %.6g\n", decel, 5.0 / 7.0 * mu_r * g);
  EXPECT_NEAR(decel, 5.0 / 7.0 * mu_r * g, 0.02 * 5.0 / 7.0 * mu_r * g);
}

TEST(RollingResistance, EpsdSpringSaturatesAtTheCapAndStopsASpinningSphere) {
  // Kernel: a constant relative rolling velocity winds the EPSD spring up to μ_r R* F_n, after which the torque
  // is the capped spring alone (full mobilisation, no viscous part; Ai et al. 2011 eq. 16).
  const double mu_r = 0.1;
  ContactModelChoice choice;
  choice.rolling = RollingLaw::epsd;
  InteractionProperties props;
  props.friction = 0.5;
  props.rolling_friction = mu_r;
  const PairModel model = build_pair_model(choice, glass, glass, props, "test");
  ContactKinematics k;
  k.normal = {0, 0, 1};
  k.overlap_m = 1e-6;
  k.r_eff_m = 5e-4;
  k.m_eff_kg = 1e-5;
  k.angular_velocity_rad_s = {0, 2.0, 0};
  k.rolling_inertia_kg_m2 = 1e-11;
  ContactHistory history;
  ContactForce f;
  for (int i = 0; i < 20000; ++i) ASSERT_TRUE(evaluate_contact(model, k, 1e-6, history, f));
  const double cap = mu_r * k.r_eff_m * hertz_force(k.overlap_m, k.r_eff_m, model.e_eff_pa);
  EXPECT_NEAR(norm(history.rolling_spring_torque_nm), cap, 1e-12 * cap);
  EXPECT_NEAR(f.rolling_torque_nm.y, -cap, 1e-12 * cap);
  // Engine: a sphere rolling at 1 cm/s on a plane is brought to rest (stopping time with the full torque
  // v0/((5/7)μ_r g) = 14 ms; after 0.2 s it must be still).
  Single s = sphere_on_floor(choice, props, {0.01, 0, 0}, {0, 0.01 / radius, 0});
  while (s.sim->time_s() < 0.2) s.sim->step();
  EXPECT_LT(std::abs(s.sim->particles().velocity_m_s[0].x), 1e-5);
  EXPECT_LT(std::abs(s.sim->particles().angular_velocity_rad_s[0].y) * radius, 1e-5);
}

TEST(Integrator, VelocityVerletIsSecondOrder) {
  // A sphere oscillating on a plane under gravity (Hertz, undamped, always in contact: smooth force). Error of
  // the height at a fixed time against a 64x finer run; the ratio of errors at dt and dt/2 must be ≈ 4.
  ContactModelChoice choice;
  choice.damping = DampingLaw::none;
  choice.tangential = TangentialLaw::none;
  InteractionProperties props;
  props.restitution = 1.0;
  Single probe = sphere_on_floor(choice, props, {}, {}, 1.5);
  const double dt0 = 0.2 * probe.sim->rayleigh_time_min_s();
  auto height = [&](double dt, std::size_t steps) {
    Single s = sphere_on_floor(choice, props, {}, {}, 1.5, dt);
    s.sim->run_steps(steps);
    return s.sim->particles().position_m[0].z;
  };
  const std::size_t n = 300;
  const double reference = height(dt0 / 64.0, 64 * n);
  const double e1 = std::abs(height(dt0, n) - reference);
  const double e2 = std::abs(height(dt0 / 2.0, 2 * n) - reference);
  const double e3 = std::abs(height(dt0 / 4.0, 4 * n) - reference);
  const double order12 = std::log2(e1 / e2), order23 = std::log2(e2 / e3);
  std::printf("height errors %.3e %.3e %.3e, observed orders %.3f %.3f\n", e1, e2, e3, order12, order23);
  EXPECT_NEAR(order12, 2.0, 0.15);
  EXPECT_NEAR(order23, 2.0, 0.15);
}

namespace {

// The History tests' set-up: a zero-gravity JKR simulation in a closed 2 cm box with one glass material
// (friction 0.8, γ = 0.5 J/m², the given rolling friction), `adjust` applied to its settings first, and the
// zero-load overlap of two spheres of `radius`.
struct CohesiveGlassRun {
  std::unique_ptr<Simulation> sim;
  int material = 0;
  double zero_load_overlap_m = 0.0;
};
template <class Adjust>
CohesiveGlassRun cohesive_glass_run(Adjust adjust, double rolling_friction = 0.0) {
  SimulationSettings s;
  s.box = Box{{-0.01, -0.01, -0.01}, {0.01, 0.01, 0.01}, {false, false, false}};
  s.gravity_m_s2 = {0, 0, 0};
  s.model.normal = NormalLaw::jkr;
  adjust(s);
  CohesiveGlassRun run;
  run.sim = std::make_unique<Simulation>(s);
  run.material = run.sim->add_material(glass);
  InteractionProperties props;
  props.friction = 0.8;
  props.surface_energy_j_m2 = 0.5;
  props.rolling_friction = rolling_friction;
  run.sim->set_interaction(run.material, run.material, props);
  const double a0 = jkr_zero_load_radius(0.5 * radius, effective_youngs_modulus(1e8, 0.3, 1e8, 0.3), 0.5);
  run.zero_load_overlap_m = a0 * a0 / (3.0 * 0.5 * radius);
  return run;
}

}  // namespace

TEST(History, SurvivesRebuildAndReordering) {
  // Two cohesive spheres stuck together, sheared tangentially: the tangential spring carries the motion.
  // Run A plainly; run B with a storage reversal (which swaps the pair's first/second roles) and a sorted
  // rebuild halfway. Both must agree to round-off; dropping or mis-orienting the history would differ at O(1).
  auto make = [](bool perturb) {
    auto [sim, m, d0] = cohesive_glass_run([](SimulationSettings& s) { s.model.rolling = RollingLaw::epsd; }, 0.2);
    sim->add_particle({-radius + 0.5 * d0, 0, 0}, {0, 1e-3, 0}, radius, m, {0, 0, 3.0});
    sim->add_particle({radius - 0.5 * d0, 0, 0}, {0, -1e-3, 0}, radius, m);
    sim->initialize();
    for (int i = 0; i < 400; ++i) sim->step();
    if (perturb) {
      const std::optional<ContactHistory> h = sim->pair_history(0, 1);
      EXPECT_TRUE(h.has_value());
      if (h.has_value()) {
        EXPECT_GT(norm(h->tangential_spring_m), 0.0);
      }
      sim->reverse_storage_order();
      sim->request_rebuild(true);
    }
    for (int i = 0; i < 400; ++i) sim->step();
    return std::move(sim);  // a structured binding is not moved implicitly
  };
  const auto a = make(false);
  const auto b = make(true);
  const std::optional<ContactHistory> ha = a->pair_history(0, 1);
  const std::optional<ContactHistory> hb = b->pair_history(0, 1);
  ASSERT_TRUE(ha.has_value());
  ASSERT_TRUE(hb.has_value());
  EXPECT_EQ(ha->touching, 1u);
  EXPECT_EQ(hb->touching, 1u);
  // The stored orientation depends on which particle is first; compare magnitudes and per-id velocities.
  EXPECT_NEAR(norm(ha->tangential_spring_m), norm(hb->tangential_spring_m), 1e-9 * norm(ha->tangential_spring_m));
  for (std::uint32_t id = 0; id < 2; ++id) {
    auto index = [&](const Simulation& s) {
      return s.particles().id[0] == id ? std::size_t{0} : std::size_t{1};
    };
    const Vec3 va = a->particles().velocity_m_s[index(*a)];
    const Vec3 vb = b->particles().velocity_m_s[index(*b)];
    const Vec3 wa = a->particles().angular_velocity_rad_s[index(*a)];
    const Vec3 wb = b->particles().angular_velocity_rad_s[index(*b)];
    EXPECT_LT(norm(va - vb), 1e-9 * norm(va) + 1e-15) << "id " << id;
    EXPECT_LT(norm(wa - wb), 1e-9 * norm(wa) + 1e-12) << "id " << id;
  }
}

TEST(History, CarriedOverByIndexAtRebuildsThatKeepTheStorageOrder) {
  // A list rebuild without sorting keeps every storage index, and the histories are then carried over by
  // index (the previous pairs of the first particle) instead of by id pair. Three cohesive spheres in a row,
  // two contacts sheared in opposite directions and one listed pair apart: run B rebuilds every 7 steps, run A
  // only when the skin requires it. The states must be equal to the last bit (a lost or misplaced spring would
  // differ at O(1)).
  auto make = [](bool rebuild_often) {
    // No periodic sorted rebuild: both runs keep the initial storage order.
    auto [sim, m, d0] = cohesive_glass_run([](SimulationSettings& s) { s.sort_every_rebuilds = 0; });
    sim->add_particle({-2.0 * radius + d0, 0, 0}, {0, 1e-3, 0}, radius, m, {0, 0, 3.0});
    sim->add_particle({0, 0, 0}, {0, -1e-3, 0}, radius, m);
    sim->add_particle({2.0 * radius - d0, 0, 0}, {0, 0, 1e-3}, radius, m, {2.0, 0, 0});
    sim->initialize();
    for (int i = 0; i < 800; ++i) {
      if (rebuild_often && i % 7 == 3) sim->request_rebuild(false);
      sim->step();
    }
    return std::move(sim);  // a structured binding is not moved implicitly
  };
  const auto a = make(false);
  const auto b = make(true);
  const std::optional<ContactHistory> h01 = b->pair_history(0, 1);
  const std::optional<ContactHistory> h12 = b->pair_history(1, 2);
  ASSERT_TRUE(h01.has_value());
  ASSERT_TRUE(h12.has_value());
  EXPECT_GT(norm(h01->tangential_spring_m), 0.0);
  EXPECT_GT(norm(h12->tangential_spring_m), 0.0);
  EXPECT_GT(b->neighbor_rebuilds(), a->neighbor_rebuilds() + 100);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(a->particles().id[i], b->particles().id[i]);
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_EQ(a->particles().position_m[i][axis], b->particles().position_m[i][axis]) << "particle " << i;
      EXPECT_EQ(a->particles().velocity_m_s[i][axis], b->particles().velocity_m_s[i][axis]) << "particle " << i;
      EXPECT_EQ(a->particles().angular_velocity_rad_s[i][axis], b->particles().angular_velocity_rad_s[i][axis])
          << "particle " << i;
    }
  }
}

TEST(History, MindlinDeresiewiczTurningPointsSurviveReordering) {
  // As above with the mindlin_deresiewicz slot and a shear reversal, so the history holds a turning point T*
  // and the unloading branch when the storage order is reversed (the pair's roles swap: T, T*, T** must change
  // sign together). Run B must agree with run A to round-off; a lost or mis-oriented T* changes the branch's
  // stiffness at O(1).
  auto make = [](bool perturb) {
    auto [sim, m, d0] =
        cohesive_glass_run([](SimulationSettings& s) { s.model.tangential = TangentialLaw::mindlin_deresiewicz; });
    sim->add_particle({-radius + 0.5 * d0, 0, 0}, {0, 1e-3, 0}, radius, m);
    sim->add_particle({radius - 0.5 * d0, 0, 0}, {0, -1e-3, 0}, radius, m);
    sim->initialize();
    for (int i = 0; i < 400; ++i) sim->step();
    for (Vec3& v : sim->particles().velocity_m_s) v = -v;  // reverse the shear: unloading from T*
    for (int i = 0; i < 100; ++i) sim->step();
    if (perturb) {
      // T·T* and T·T** do not depend on the orientation, but do change sign if one vector is not flipped with
      // the others.
      const std::optional<ContactHistory> h = sim->pair_history(0, 1);
      EXPECT_TRUE(h.has_value());
      if (h.has_value()) {
        EXPECT_NE(h->tangential_stage, 0u);
        EXPECT_GT(norm(h->turning_load_n), 0.0);
        const double t_t1 = dot(h->tangential_spring_m, h->turning_load_n);
        const double t_t2 = dot(h->tangential_spring_m, h->second_turning_load_n);
        const std::uint32_t first = sim->particles().id[0];
        sim->reverse_storage_order();  // no sorted rebuild after it: the next forces see the swapped roles
        EXPECT_NE(sim->particles().id[0], first);
        const std::optional<ContactHistory> swapped = sim->pair_history(0, 1);
        EXPECT_TRUE(swapped.has_value());
        if (swapped.has_value()) {
          EXPECT_EQ(dot(swapped->tangential_spring_m, swapped->turning_load_n), t_t1);
          EXPECT_EQ(dot(swapped->tangential_spring_m, swapped->second_turning_load_n), t_t2);
          EXPECT_NE(t_t1, 0.0);
        }
      }
    }
    for (int i = 0; i < 400; ++i) sim->step();
    return std::move(sim);  // a structured binding is not moved implicitly
  };
  const auto a = make(false);
  const auto b = make(true);
  const std::optional<ContactHistory> ha = a->pair_history(0, 1);
  const std::optional<ContactHistory> hb = b->pair_history(0, 1);
  ASSERT_TRUE(ha.has_value());
  ASSERT_TRUE(hb.has_value());
  EXPECT_EQ(ha->tangential_stage, hb->tangential_stage);
  EXPECT_NEAR(norm(ha->turning_load_n), norm(hb->turning_load_n), 1e-9 * norm(ha->turning_load_n));
  for (std::uint32_t id = 0; id < 2; ++id) {
    auto index = [&](const Simulation& sim) { return sim.particles().id[0] == id ? std::size_t{0} : std::size_t{1}; };
    const Vec3 va = a->particles().velocity_m_s[index(*a)];
    const Vec3 vb = b->particles().velocity_m_s[index(*b)];
    const Vec3 wa = a->particles().angular_velocity_rad_s[index(*a)];
    const Vec3 wb = b->particles().angular_velocity_rad_s[index(*b)];
    EXPECT_LT(norm(va - vb), 1e-9 * norm(va) + 1e-15) << "id " << id;
    EXPECT_LT(norm(wa - wb), 1e-9 * norm(wa) + 1e-12) << "id " << id;
  }
}

TEST(Settling, BoxOfSpheresComesToRestWithForceBalance) {
  // ~200 polydisperse spheres dropped into a box of five walls: at rest, the walls carry the total weight.
  const Material soft{"soft", 2500.0, 5e6, 0.3};
  SimulationSettings s;
  const double w = 0.012;
  s.box = Box{{0, 0, 0}, {w, w, 0.04}, {false, false, false}};
  s.model.rolling = RollingLaw::epsd;
  Simulation sim(s);
  const int m = sim.add_material(soft);
  InteractionProperties props;
  props.restitution = 0.3;
  props.friction = 0.5;
  props.rolling_friction = 0.1;
  sim.set_interaction(m, m, props);
  sim.add_wall(std::make_unique<PlaneWall>(Vec3{0, 0, 0}, Vec3{0, 0, 1}, m));
  sim.add_wall(std::make_unique<PlaneWall>(Vec3{0, 0, 0}, Vec3{1, 0, 0}, m));
  sim.add_wall(std::make_unique<PlaneWall>(Vec3{w, 0, 0}, Vec3{-1, 0, 0}, m));
  sim.add_wall(std::make_unique<PlaneWall>(Vec3{0, 0, 0}, Vec3{0, 1, 0}, m));
  sim.add_wall(std::make_unique<PlaneWall>(Vec3{0, w, 0}, Vec3{0, -1, 0}, m));
  test_beds::SmallBedSpec bed;
  bed.nx = bed.ny = 5;
  bed.layers = 8;
  bed.spacing_m = 2.2e-3;
  bed.layer_spacing_m = 2.3e-3;
  bed.offset = 0.6;
  bed.speed_m_s = 0.05;
  bed.seed = 7;
  const double total_mass = test_beds::add_small_bed(sim, bed, m).mass_kg;
  sim.initialize();
  while (sim.time_s() < 0.6) sim.step();
  const double weight = total_mass * g;
  Vec3 wall_total{};
  for (const WallLoad& load : sim.wall_loads()) wall_total += load.force_n;
  // Translational speeds only: a sphere spinning about its single contact normal keeps its spin (the model has no
  // twisting resistance), which is not a failure to settle.
  double translational = 0.0, max_speed = 0.0, max_spin = 0.0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i) {
    translational += sim.particles().mass_kg[i] * norm2(sim.particles().velocity_m_s[i]);
    max_speed = std::max(max_speed, norm(sim.particles().velocity_m_s[i]));
    max_spin = std::max(max_spin, norm(sim.particles().angular_velocity_rad_s[i]));
  }
  const double mean_speed = std::sqrt(translational / total_mass);
  std::printf("max speed %.3e m/s, max spin %.3e rad/s\n", max_speed, max_spin);
  std::printf("settled: mean speed %.3e m/s, wall load %.6g N vs weight %.6g N, rebuilds %zu\n", mean_speed,
              -wall_total.z, weight, sim.neighbor_rebuilds());
  EXPECT_LT(mean_speed, 1e-4);                           // at rest: < 0.1 mm/s
  EXPECT_LT(max_speed, 1e-3);
  EXPECT_NEAR(-wall_total.z, weight, 5e-3 * weight);     // residual accelerations < 0.5 % of g
  EXPECT_NEAR(wall_total.x, 0.0, 5e-3 * weight);
  EXPECT_NEAR(wall_total.y, 0.0, 5e-3 * weight);
  for (std::size_t i = 0; i < sim.particles().size(); ++i) {
    ASSERT_GT(sim.particles().position_m[i].z, 0.0);
    ASSERT_LT(sim.particles().position_m[i].z, 0.04);
  }
}

TEST(TimeStep, AutomaticFromRayleighAndUnstableFixedStepRejected) {
  InteractionProperties props;
  Single s = sphere_on_floor(ContactModelChoice{}, props, {}, {});
  const double t_r = rayleigh_time(radius, glass.density_kg_m3, glass.youngs_modulus_pa, glass.poisson_ratio);
  EXPECT_NEAR(s.sim->time_step_s(), 0.2 * t_r, 1e-12 * t_r);
  EXPECT_THROW(sphere_on_floor(ContactModelChoice{}, props, {}, {}, 1.0, 2.0 * t_r), auger::InputError);
  EXPECT_NO_THROW(sphere_on_floor(ContactModelChoice{}, props, {}, {}, 1.0, 0.1 * t_r));
}

TEST(Runaway, SphereOutrunningTheContactDetectionStopsWithADiagnosis) {
  // Resting sphere, step dt = 0.2 t_Rayleigh. A downward speed of 0.6 r / dt (0.1 above the limit of half a radius
  // per step) would carry it through the floor in a few steps: the first step must throw, naming the particle,
  // its speed and the fix. At 0.4 r / dt it is resolved: no throw in that step.
  InteractionProperties props;
  Single probe = sphere_on_floor(ContactModelChoice{}, props, {}, {});
  const double dt = probe.sim->time_step_s();
  const double v_limit = Simulation::kMaxStepOverRadius * radius / dt;
  Single slow = sphere_on_floor(ContactModelChoice{}, props, {0, 0, -0.8 * v_limit}, {});
  EXPECT_NO_THROW(slow.sim->step());
  Single fast = sphere_on_floor(ContactModelChoice{}, props, {0, 0, -1.2 * v_limit}, {});
  try {
    fast.sim->step();
    FAIL() << "expected a NumericalError";
  } catch (const auger::NumericalError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("particle 0"), std::string::npos) << m;
    EXPECT_NE(m.find("of its radius per step"), std::string::npos) << m;
    EXPECT_NE(m.find("rayleigh_fraction"), std::string::npos) << m;
  }
}

namespace {

// The small periodic bed of the Parallel tests: 5 x 5 x 4 spheres falling on a floor with pairs across every
// block boundary of the threaded force pass. JKR with EPSD rolling (the scalar loop, the history's cold part)
// or Hertz–Mindlin without rolling (the batch kernels).
std::unique_ptr<Simulation> parallel_test_bed(bool jkr, std::size_t parallel_threshold, unsigned seed,
                                              int sort_every_rebuilds) {
  SimulationSettings s;
  const double w = 0.012;
  s.box = Box{{0, 0, 0}, {w, w, 0.03}, {true, true, false}};
  if (jkr) {
    s.model.normal = NormalLaw::jkr;
    s.model.rolling = RollingLaw::epsd;
  }
  s.parallel_threshold = parallel_threshold;
  s.sort_every_rebuilds = sort_every_rebuilds;
  InteractionProperties props;
  props.restitution = 0.4;
  props.friction = 0.5;
  if (jkr) {
    props.rolling_friction = 0.1;
    props.surface_energy_j_m2 = 0.02;
  }
  const test_beds::SmallBedSpec bed = test_beds::threaded_test_bed_spec(seed);
  auto sim = test_beds::make_small_bed(s, bed, props);
  sim->initialize();
  return sim;
}

}  // namespace

TEST(Parallel, ThreadedRunMatchesSerialRunExactly) {
  // Every particle sums its pair forces in list order whatever the block partition of the threaded force pass
  // (simulation.hpp, ForceBlocks), so the result must not depend on the thread count: positions and the
  // floor's load must agree bit for bit (periodic x, y; cohesive, rolling, walls).
  auto run = [](std::size_t threshold) {
    auto sim = parallel_test_bed(/*jkr=*/true, threshold, /*seed=*/11, /*sort_every_rebuilds=*/1);
    while (sim->time_s() < 0.015) sim->step();
    return sim;
  };
  const auto serial = run(std::size_t(-1));
  EXPECT_GT(serial->neighbor_rebuilds(), 2u);
  std::vector<Vec3> by_id_serial(serial->particles().size());
  for (std::size_t i = 0; i < serial->particles().size(); ++i) {
    by_id_serial[serial->particles().id[i]] = serial->particles().position_m[i];
  }
  // The default team, then 3 and 4 threads: the force pass splits the particles into one block per thread,
  // with pairs across every block boundary (100 spheres, 4 layers), so each count tests another partition.
  const int default_threads = set_dem_threads(0);
  for (const int threads : {default_threads, 3, 4}) {
    set_dem_threads(threads);
    const auto threaded = run(0);
    ASSERT_EQ(serial->particles().size(), threaded->particles().size());
    std::vector<Vec3> by_id_threaded(serial->particles().size());
    for (std::size_t i = 0; i < threaded->particles().size(); ++i) {
      by_id_threaded[threaded->particles().id[i]] = threaded->particles().position_m[i];
    }
    for (std::size_t k = 0; k < by_id_serial.size(); ++k) {
      EXPECT_EQ(by_id_serial[k], by_id_threaded[k]) << "id " << k << ", " << threads << " threads";
    }
    // The floor's load too: summed per chunk of particles in chunk order, whatever the (measured) blocks.
    ASSERT_EQ(serial->wall_loads().size(), 1u);
    EXPECT_GT(norm(serial->wall_loads()[0].force_n), 0.0);
    EXPECT_EQ(serial->wall_loads()[0].force_n, threaded->wall_loads()[0].force_n) << threads << " threads";
    EXPECT_EQ(serial->wall_loads()[0].torque_about_origin_nm, threaded->wall_loads()[0].torque_about_origin_nm)
        << threads << " threads";
  }
  set_dem_threads(default_threads);
}

TEST(Parallel, RunStepsMatchesSingleStepsExactly) {
  // run_steps makes each step's force pass also begin the next step (first half kick and drift per block):
  // the same operations in the same order as step() after step(), so the states must agree bit for bit, on
  // one thread and on several, with list rebuilds between (JKR with EPSD rolling: the scalar loop; Hertz
  // without rolling: the batch kernels).
  auto make = [](bool jkr, std::size_t threshold) { return parallel_test_bed(jkr, threshold, 23, 2); };
  const int default_threads = set_dem_threads(0);
  for (const bool jkr : {false, true}) {
    for (const int threads : {1, default_threads, 3}) {
      set_dem_threads(threads);
      const std::size_t threshold = threads == 1 ? std::size_t(-1) : 0;
      const auto single = make(jkr, threshold);
      const auto batched = make(jkr, threshold);
      for (const std::size_t chunk : {std::size_t(1), std::size_t(0), std::size_t(37), std::size_t(2),
                                      std::size_t(400), std::size_t(123)}) {
        batched->run_steps(chunk);
        for (std::size_t k = 0; k < chunk; ++k) single->step();
      }
      EXPECT_GT(single->neighbor_rebuilds(), 2u) << "jkr " << jkr;
      EXPECT_EQ(single->neighbor_rebuilds(), batched->neighbor_rebuilds());
      EXPECT_EQ(single->time_s(), batched->time_s());
      const auto& a = single->particles();
      const auto& b = batched->particles();
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t i = 0; i < a.size(); ++i) {
        ASSERT_EQ(a.id[i], b.id[i]);
        EXPECT_EQ(a.position_m[i], b.position_m[i]) << "particle " << i << ", " << threads << " threads, jkr " << jkr;
        EXPECT_EQ(a.velocity_m_s[i], b.velocity_m_s[i]) << "particle " << i << ", " << threads << " threads";
        EXPECT_EQ(a.angular_velocity_rad_s[i], b.angular_velocity_rad_s[i]) << "particle " << i;
        EXPECT_EQ(a.force_n[i], b.force_n[i]) << "particle " << i;
      }
      EXPECT_EQ(single->wall_loads()[0].force_n, batched->wall_loads()[0].force_n);
    }
  }
  set_dem_threads(default_threads);
}

TEST(Parallel, ThreadCountChangedMidRunMatchesSerialRunExactly) {
  // A cross pair (its particles in two blocks) is evaluated by both blocks, the second with its own copy of the
  // pair's history, taken from the list's whenever the blocks are built: at a list rebuild and when the thread
  // count changes between two list builds. A run that changes its thread count every few steps must therefore
  // agree bit for bit with a serial run (a copy not taken, or taken stale, changes the cross pairs' springs).
  const int default_threads = set_dem_threads(0);
  for (const bool jkr : {false, true}) {
    const auto serial = parallel_test_bed(jkr, std::size_t(-1), 31, 3);
    const auto switching = parallel_test_bed(jkr, 0, 31, 3);
    const int team[] = {2, 3, 1, 4, 2, 3};
    std::size_t changes = 0;
    for (std::size_t step = 0; step < 1200; ++step) {
      if (step % 5 == 0) {
        set_dem_threads(team[(step / 5) % 6]);
        ++changes;
      }
      switching->step();
      serial->step();  // serial whatever the team (parallel_threshold = max)
    }
    EXPECT_GT(serial->neighbor_rebuilds(), 2u) << "jkr " << jkr;
    // More thread-count changes than list builds: most changes fall between two builds.
    EXPECT_GT(changes, 2 * switching->neighbor_rebuilds()) << "jkr " << jkr;
    EXPECT_GT(serial->active_pair_contacts(), 0u);
    const auto& a = serial->particles();
    const auto& b = switching->particles();
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(a.id[i], b.id[i]);
      EXPECT_EQ(a.position_m[i], b.position_m[i]) << "particle " << i << ", jkr " << jkr;
      EXPECT_EQ(a.angular_velocity_rad_s[i], b.angular_velocity_rad_s[i]) << "particle " << i << ", jkr " << jkr;
    }
  }
  set_dem_threads(default_threads);
}

TEST(RollingResistance, NoRollingTorqueFromACoRotatingTube) {
  // A sphere pressed on the inside of a tube spinning with it (ω_sphere = Ω_tube, no slip at the contact) does
  // not roll relative to the wall, so the rolling model must give no torque: ω_rel = ω_i − Ω_wall = 0.
  const double omega = 5.0, tube_radius = 0.02;
  SimulationSettings s;
  s.box = Box{{-0.03, -0.03, -0.03}, {0.03, 0.03, 0.03}, {false, false, false}};
  s.gravity_m_s2 = {0, 0, 0};
  s.model.rolling = RollingLaw::constant_torque;
  Simulation sim(s);
  const int m = sim.add_material(glass);
  InteractionProperties props;
  props.rolling_friction = 0.2;
  sim.set_interaction(m, m, props);
  sim.add_wall(std::make_unique<CylinderWall>(Vec3{0, 0, -0.01}, Vec3{0, 0, 1}, tube_radius, 0.0, 0.02, true, m,
                                              omega));
  const double r_centre = tube_radius - radius + 1e-6;  // pressed 1 µm into the tube
  // Rigid co-rotation: v = Ω × r, ω = Ω ẑ (contact point moves with the tube surface).
  sim.add_particle({r_centre, 0, 0}, {0, omega * r_centre, 0}, radius, m, {0, 0, omega});
  sim.initialize();
  EXPECT_EQ(sim.active_contacts(), 1u);
  EXPECT_LT(norm(sim.particles().torque_nm[0]), 1e-15);
}

TEST(Outlet, ParticlesLeavingTheBoxAreRemovedAndCounted) {
  // Ten spheres: five above a small plate, five beside it. The five beside it fall out through the open
  // bottom of the box and are deleted (mass accounted); the five on the plate stay, with their histories.
  SimulationSettings s;
  s.box = Box{{-0.02, -0.02, 0.0}, {0.02, 0.02, 0.03}, {false, false, false}};
  s.remove_outside_box = true;
  Simulation sim(s);
  const int m = sim.add_material(glass);
  InteractionProperties props;
  props.restitution = 0.3;
  sim.set_interaction(m, m, props);
  sim.add_wall(std::make_unique<RectangleWall>(Vec3{-0.01, 0, 0.01}, Vec3{0, 0, 1}, Vec3{1, 0, 0}, 0.008, 0.004, m));
  double falling_mass = 0.0;
  for (int k = 0; k < 5; ++k) {
    sim.add_particle({-0.016 + 0.003 * k, 0, 0.012}, {}, radius, m);  // over the plate (x in [-0.018, -0.002])
    sim.add_particle({0.004 + 0.003 * k, 0, 0.012}, {}, radius, m);   // beside it
    falling_mass += sim.particles().mass_kg.back();
  }
  sim.initialize();
  while (sim.time_s() < 0.2) sim.step();
  EXPECT_EQ(sim.removed_count(), 5u);
  EXPECT_NEAR(sim.removed_mass_kg(), falling_mass, 1e-15);
  ASSERT_EQ(sim.particles().size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_LT(sim.particles().position_m[i].x, 0.0);
    EXPECT_NEAR(sim.particles().position_m[i].z, 0.01 + radius, 0.01 * radius);  // resting on the plate
  }
}

TEST(RollingResistance, OwnSpinLawBrakesCoSpinningPairsRelativeLawDoesNot) {
  // Two cohesive spheres in contact spinning together about an axis perpendicular to the contact normal: the
  // relative laws (A, EPSD) see no rolling and give no rolling torque; EDEM's own-spin law gives each sphere
  // −μ_r F_cap R ω̂. Checked on the first force evaluation.
  auto torque = [](RollingLaw law) {
    SimulationSettings s;
    s.box = Box{{-0.01, -0.01, -0.01}, {0.01, 0.01, 0.01}, {false, false, false}};
    s.gravity_m_s2 = {0, 0, 0};
    s.model.normal = NormalLaw::jkr;
    s.model.tangential = TangentialLaw::none;
    s.model.rolling = law;
    Simulation sim(s);
    const int m = sim.add_material(glass);
    InteractionProperties props;
    props.rolling_friction = 0.1;
    props.surface_energy_j_m2 = 0.1;
    sim.set_interaction(m, m, props);
    sim.add_particle({-radius + 1e-7, 0, 0}, {}, radius, m, {0, 0, 2.0});
    sim.add_particle({radius - 1e-7, 0, 0}, {}, radius, m, {0, 0, 2.0});
    sim.initialize();
    return sim.particles().torque_nm[0];
  };
  EXPECT_LT(norm(torque(RollingLaw::constant_torque)), 1e-20);
  EXPECT_LT(norm(torque(RollingLaw::epsd)), 1e-20);
  const Vec3 own = torque(RollingLaw::own_spin);
  // Expected magnitude μ_r (F_n + 2F_c) R with the JKR force at overlap 2e-7 m (R* = R/2).
  const double e_eff = effective_youngs_modulus(1e8, 0.3, 1e8, 0.3);
  const double a = contact_radius_from_overlap(2e-7, 0.5 * radius, e_eff, 0.1);
  const double cap = jkr_force_from_radius(a, 0.5 * radius, e_eff, 0.1) + 2.0 * jkr_pull_off_force(0.5 * radius, 0.1);
  EXPECT_NEAR(own.z, -0.1 * cap * radius, 1e-9 * cap * radius);
}

TEST(WallHistory, SlotOverflowIsCounted) {
  // A sphere touching k coincident floor planes has k wall contacts: six fit in the history slots, a seventh
  // is evaluated without memory and counted.
  auto overflows = [](int planes) {
    SimulationSettings s;
    s.box = Box{{-0.01, -0.01, -0.01}, {0.01, 0.01, 0.01}, {false, false, false}};
    Simulation sim(s);
    const int m = sim.add_material(glass);
    sim.set_interaction(m, m, InteractionProperties{});
    for (int k = 0; k < planes; ++k) sim.add_wall(std::make_unique<PlaneWall>(Vec3{0, 0, 0}, Vec3{0, 0, 1}, m));
    sim.add_particle({0, 0, radius - 1e-7}, {1e-3, 0, 0}, radius, m);
    sim.run_until(20 * sim.rayleigh_time_min_s());
    EXPECT_NEAR(sim.time_s(), 20 * sim.rayleigh_time_min_s(), 0.5 * sim.time_step_s());
    return sim.wall_slot_overflows();
  };
  EXPECT_EQ(overflows(6), 0u);
  EXPECT_GT(overflows(7), 0u);
}

TEST(NearWallMask, SpheresFromFarAwayStillHitStaticWallsAcrossListRebuilds) {
  // Static walls (a plane, a tube) are searched only for the particles that were within reach at the last list
  // build (simulation.hpp, wall_search_mask_). Two spheres start 19 and 4 radii away from the floor and the
  // tube and fly at them through many rebuilds; a stale mask would let them pass through. Against the
  // closed-form bound: with restitution e = 0.5 the rebound normal speed is e·v0 (the 1 % tests of the damping
  // are in validation/dem_contact); here 0.3·v0 < rebound < 0.7·v0 only tells a bounce from a pass-through.
  SimulationSettings s;
  s.box = Box{{-0.01, -0.01, -0.002}, {0.01, 0.01, 0.03}, {false, false, false}};
  s.gravity_m_s2 = {0.0, 0.0, 0.0};
  Simulation sim(s);
  const int m = sim.add_material(test_beds::soft_test_material());
  InteractionProperties props;
  props.restitution = 0.5;
  props.friction = 0.0;
  sim.set_interaction(m, m, props);
  sim.add_wall(std::make_unique<PlaneWall>(Vec3{0, 0, 0}, Vec3{0, 0, 1}, m));
  sim.add_wall(std::make_unique<CylinderWall>(Vec3{0, 0, 0}, Vec3{0, 0, 1}, 0.008, -0.002, 0.03, true, m));
  const double v0 = 0.5, radius = 1e-3;
  const std::uint32_t falling = sim.add_particle({-0.003, 0.0, 0.02}, {0.0, 0.0, -v0}, radius, m);
  const std::uint32_t sideways = sim.add_particle({0.003, 0.0, 0.015}, {v0, 0.0, 0.0}, radius, m);
  sim.initialize();
  const std::size_t rebuilds_before = sim.neighbor_rebuilds();
  double lowest = 1.0, outermost = 0.0;
  while (sim.time_s() < 0.05) {
    sim.step();
    for (std::size_t i = 0; i < sim.particles().size(); ++i) {
      const Vec3& x = sim.particles().position_m[i];
      if (sim.particles().id[i] == falling) lowest = std::min(lowest, x.z);
      if (sim.particles().id[i] == sideways) outermost = std::max(outermost, std::hypot(x.x, x.y));
    }
  }
  EXPECT_GT(sim.neighbor_rebuilds() - rebuilds_before, 20u);  // the masks were rebuilt many times on the way
  for (std::size_t i = 0; i < sim.particles().size(); ++i) {
    const Vec3& v = sim.particles().velocity_m_s[i];
    if (sim.particles().id[i] == falling) {
      EXPECT_GT(v.z, 0.3 * v0);
      EXPECT_LT(v.z, 0.7 * v0);
    } else {
      EXPECT_LT(v.x, -0.3 * v0);
      EXPECT_GT(v.x, -0.7 * v0);
    }
  }
  // Hertz overlap at 0.5 m/s on this soft material is about 6 % of the radius: well short of 20 %.
  EXPECT_GT(lowest, 0.8 * radius);
  EXPECT_LT(outermost, 0.008 - 0.8 * radius);
}
