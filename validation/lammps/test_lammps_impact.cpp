// Single impacts on LAMMPS (auger dem impact --engine lammps) with the parameter map of auger::lammps, against
// the target restitution, against auger's engine (contact duration, maximum overlap and force, restitution) and
// against closed forms: JKR pull-off 3πγR* and capture below the undamped sticking speed (Thornton & Ning,
// Powder Technol. 99 (1998) 154), gross-sliding spin 2.5μ(1+e)v_n/R (Coulomb impulse on a sphere; Maw, Barber &
// Fawcett, Wear 38 (1976) 101). Tolerances are stated per test before the measured values (docs/lammps.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "auger/core/error.hpp"
#include "auger/dem/impact.hpp"
#include "auger/lammps/impact.hpp"
#include "auger/lammps/runner.hpp"

using namespace auger;
using namespace auger::dem;

namespace {

#define SKIP_WITHOUT_LAMMPS()                                         \
  if (!lammps::lammps_available())                                    \
  GTEST_SKIP() << "lmp not found in PATH: the LAMMPS checks need it " \
                  "(apt-get install lammps; CI installs it)"

ImpactSetup setup(ImpactTarget target, double speed_m_s) {
  ImpactSetup s;
  s.target = target;
  s.particle = {"glass-like", 2500.0, 1e8, 0.3};
  s.wall = {"stiffer wall", 7800.0, 2e8, 0.28};  // unlike the particle: the wall's E* map is exercised
  s.radius_m = 1e-3;
  s.speed_m_s = speed_m_s;
  s.model.normal = NormalLaw::hertz;
  s.model.damping = DampingLaw::restitution_elastic;
  s.model.tangential = TangentialLaw::mindlin;
  s.properties.restitution = 0.5;
  s.properties.friction = 0.3;
  return s;
}

ImpactSetup jkr(ImpactSetup s, double gamma_j_m2) {
  s.model.normal = NormalLaw::jkr;
  s.model.break_off = JkrBreakOff::load_controlled;  // LAMMPS's rule
  s.properties.surface_energy_j_m2 = gamma_j_m2;
  return s;
}

ImpactOutcome on_lammps(const ImpactSetup& s) {
  lammps::LammpsImpactOptions o;
  o.where = std::string(impact_target_name(s.target)) + " test impact";
  return lammps::run_impact_lammps(s, o);
}

const char* name(ImpactTarget t) { return t == ImpactTarget::particle_wall ? "wall" : "pair"; }

}  // namespace

TEST(LammpsImpact, TwoSphereRestitutionHitsTheTargetFrom0p1To2MetresPerSecond) {
  // Tolerance 1 % relative, stated before running (auger's own engine: −0.12 % at e = 0.2, docs/dem.md).
  SKIP_WITHOUT_LAMMPS();
  for (double e : {0.2, 0.5}) {
    for (double v : {0.1, 0.3, 0.6, 1.0, 2.0}) {
      ImpactSetup s = setup(ImpactTarget::particle_particle, v);
      s.properties.restitution = e;
      s.steps_per_contact = 300;
      const ImpactOutcome o = on_lammps(s);
      ASSERT_TRUE(o.touched && !o.stuck);
      std::printf("LAMMPS two spheres, e = %.1f, v = %.1f m/s: restitution %.5f (%+.3f %%)\n", e, v,
                  o.restitution_normal, 100.0 * (o.restitution_normal / e - 1.0));
      EXPECT_NEAR(o.restitution_normal / e, 1.0, 0.01) << "e = " << e << ", v = " << v;
    }
  }
}

TEST(LammpsImpact, AgreesWithAugersEngineOnDurationOverlapForceAndRestitution) {
  // Same spheres, time step and steps on both engines, the contact from the map. Tolerances: contact duration
  // within one time step, maximum overlap and force 1e-4 relative, restitution 1e-4 (both integrate velocity
  // Verlet on the same law; what differs is round-off and the order of operations).
  SKIP_WITHOUT_LAMMPS();
  for (ImpactTarget target : {ImpactTarget::particle_particle, ImpactTarget::particle_wall}) {
    for (bool cohesive : {false, true}) {
      ImpactSetup s = setup(target, cohesive ? 0.2 : 1.0);
      if (cohesive) s = jkr(s, 0.05);
      if (cohesive && target == ImpactTarget::particle_wall) {
        // LAMMPS 20220106's wall JKR turns NaN after the pull-off (measured): the map refuses it.
        EXPECT_THROW(on_lammps(s), auger::InputError);
        continue;
      }
      const ImpactPlan plan = plan_impact(s);
      const ImpactOutcome a = run_impact(s);
      const ImpactOutcome l = on_lammps(s);
      ASSERT_TRUE(a.touched && !a.stuck && l.touched && !l.stuck);
      std::printf(
          "%s %s: duration %.7g / %.7g s, overlap %.7g / %.7g m, force %.7g / %.7g N, e %.6f / %.6f "
          "(auger / LAMMPS)\n",
          name(target), cohesive ? "JKR" : "Hertz", a.contact_duration_s, l.contact_duration_s, a.max_overlap_m,
          l.max_overlap_m, a.max_force_n, l.max_force_n, a.restitution_normal, l.restitution_normal);
      EXPECT_NEAR(l.contact_duration_s, a.contact_duration_s, 1.01 * plan.time_step_s);
      EXPECT_NEAR(l.max_overlap_m / a.max_overlap_m, 1.0, 1e-4);
      EXPECT_NEAR(l.max_force_n / a.max_force_n, 1.0, 1e-4);
      EXPECT_NEAR(l.restitution_normal, a.restitution_normal, 1e-4);
    }
  }
}

TEST(LammpsImpact, JkrPullOffAndCaptureMatchTheClosedForms) {
  // Undamped JKR with LAMMPS's load-controlled break-off. Captured at 0.95 v_s, rebound at 1.05 v_s (v_s from
  // the energy of the hysteresis loop; ±5 %: O(dt) break-off detection, 400 steps per contact); the largest
  // tensile force of a rebound at 2 v_s is the pull-off 3πγR* within 0.5 %.
  SKIP_WITHOUT_LAMMPS();
  {
    ImpactTarget target = ImpactTarget::particle_particle;  // a cohesive wall is refused (see above)
    ImpactSetup s = jkr(setup(target, 1.0), 0.05);
    s.model.damping = DampingLaw::none;
    s.steps_per_contact = 400;
    s.window_contact_times = 20.0;
    const ImpactPlan probe = plan_impact(s);
    const double v_s =
        jkr_sticking_speed(JkrBreakOff::load_controlled, probe.m_eff_kg, probe.r_eff_m, probe.e_eff_pa, 0.05);
    const double f_c = jkr_pull_off_force(probe.r_eff_m, 0.05);
    s.speed_m_s = 0.95 * v_s;
    const ImpactOutcome below = on_lammps(s);
    s.speed_m_s = 1.05 * v_s;
    const ImpactOutcome above = on_lammps(s);
    s.speed_m_s = 2.0 * v_s;
    const ImpactOutcome fast = on_lammps(s);
    std::printf(
        "LAMMPS %s JKR: v_s %.5g m/s, stuck at 0.95 v_s: %d, at 1.05 v_s: %d (e %.4f), pull-off %.6g N = "
        "%.5f x 3 pi gamma R*\n",
        name(target), v_s, below.stuck, above.stuck, above.restitution_normal, fast.max_tensile_force_n,
        fast.max_tensile_force_n / f_c);
    EXPECT_TRUE(below.stuck);
    EXPECT_FALSE(above.stuck);
    EXPECT_NEAR(fast.max_tensile_force_n / f_c, 1.0, 5e-3);
  }
}

TEST(LammpsImpact, GrossSlidingSpinMatchesTheCoulombImpulse) {
  // μ = 0.1 at 60° from the normal, undamped: the contact slides throughout and the rebound spin is the Coulomb
  // impulse's, Δω = (5/2)μ(1+e)v_n/R against the wall (half of it for each sphere of a pair: I = 2mR²/5, the
  // impulse on each is μ(1+e)m*v_n). LAMMPS puts the torque at the lever R against a wall, R − δ/2 between
  // spheres; auger at R − δ (wall) and R − δ/2. Tolerances: LAMMPS wall 0.5 % of the closed form; pair auger vs
  // LAMMPS 0.1 %; wall auger vs LAMMPS within 1.5 δ_max/R (the lever difference).
  SKIP_WITHOUT_LAMMPS();
  for (ImpactTarget target : {ImpactTarget::particle_particle, ImpactTarget::particle_wall}) {
    ImpactSetup s = setup(target, 0.5);
    s.angle_deg = 60.0;
    s.properties.friction = 0.1;
    s.properties.restitution = 1.0;
    const ImpactPlan plan = plan_impact(s);
    const ImpactOutcome a = run_impact(s);
    const ImpactOutcome l = on_lammps(s);
    const double coulomb = 2.5 * 0.1 * 2.0 * plan.normal_speed_m_s * (plan.m_eff_kg / plan.mass_kg) / s.radius_m;
    std::printf(
        "%s gross sliding: spin auger %.6g, LAMMPS %.6g, Coulomb %.6g rad/s; e_t %.5f / %.5f; "
        "delta_max/R %.4f\n",
        name(target), a.rebound_spin_rad_s, l.rebound_spin_rad_s, coulomb, a.restitution_tangential,
        l.restitution_tangential, a.max_overlap_m / s.radius_m);
    if (target == ImpactTarget::particle_wall) {
      EXPECT_NEAR(l.rebound_spin_rad_s / coulomb, 1.0, 5e-3);
      EXPECT_NEAR(a.rebound_spin_rad_s / l.rebound_spin_rad_s, 1.0, 1.5 * a.max_overlap_m / s.radius_m);
    } else {
      EXPECT_NEAR(a.rebound_spin_rad_s / l.rebound_spin_rad_s, 1.0, 1e-3);
    }
  }
}

TEST(LammpsImpact, TangentialSlidingResetWithDampingIsADocumentedDifference) {
  // Two spheres at 20° with μ = 5 (the contact slides only at its end, where μF_n falls to 0). Undamped, the two
  // engines' tangential restitutions agree within 0.02 (the contact-point lever R vs R − δ/2, δ_max/R ≈ 1 %).
  // Damped (e = 0.5) they do not: LAMMPS's sliding reset keeps the damping term in the spring, auger's does not
  // (a reduced model with either rule reproduces either engine, docs/lammps.md). Kept as a documented failure:
  // the test expects the damped difference to stay above 0.3, so a change on either side shows up here.
  SKIP_WITHOUT_LAMMPS();
  double difference[2] = {0.0, 0.0};
  for (int damped = 0; damped < 2; ++damped) {
    ImpactSetup s = setup(ImpactTarget::particle_particle, 0.5);
    s.angle_deg = 20.0;
    s.properties.friction = 5.0;
    s.properties.restitution = damped ? 0.5 : 1.0;
    const ImpactOutcome a = run_impact(s);
    const ImpactOutcome l = on_lammps(s);
    difference[damped] = std::abs(a.restitution_tangential - l.restitution_tangential);
    std::printf("20 deg, mu 5, e %.1f: e_t auger %.4f, LAMMPS %.4f; spin %.3g / %.3g rad/s\n", s.properties.restitution,
                a.restitution_tangential, l.restitution_tangential, a.rebound_spin_rad_s, l.rebound_spin_rad_s);
  }
  EXPECT_LT(difference[0], 0.02);
  EXPECT_GT(difference[1], 0.3);
}

TEST(LammpsImpact, WallJkrOfThisLammpsTurnsNaN) {
  // Why the map refuses JKR against a wall: the same input with γ = 0.05 written past the refusal. LAMMPS
  // 20220106's fix wall/gran jkr returns NaN once the sphere separates past the pull-off (the pair style does
  // not). Kept as a documented failure: when a LAMMPS release fixes it, this test fails and the refusal can go.
  SKIP_WITHOUT_LAMMPS();
  const ImpactSetup s = jkr(setup(ImpactTarget::particle_wall, 0.2), 0.0);  // γ = 0 passes the map
  const ImpactPlan plan = plan_impact(s);
  lammps::GranularCoefficients g =
      lammps::map_contact(lammps::impact_contact(s, plan), lammps::GranularSite::wall, "wall");
  g.surface_energy_j_m2 = 0.05;
  const lammps::RunDirectory dir;
  std::ofstream(dir.path() / "in.lammps") << lammps::impact_input(s, plan, g, "wall JKR past the refusal");
  lammps::LammpsRun run;
  run.where = "wall JKR";
  lammps::run_lammps(dir.path(), run);
  std::ifstream in(dir.path() / "trajectory.txt");
  std::stringstream text;
  text << in.rdbuf();
  try {
    lammps::parse_impact_trajectory(text.str(), s, plan, "wall JKR");
    ADD_FAILURE() << "LAMMPS's wall JKR stayed finite: the refusal in parameter_map.cpp may be lifted";
  } catch (const auger::ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("not finite"), std::string::npos) << e.what();
  }
}
