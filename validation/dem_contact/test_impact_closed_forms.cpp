// The single-contact experiment (auger/dem/impact.hpp, `auger dem impact`) on auger's engine against closed forms:
// Hertz contact duration t = 2.87 (m*²/(R*E*²v))^{1/5} and maximum overlap (15m*v²/(16E*√R*))^{2/5} (Johnson,
// Contact Mechanics, 1985, §11.4; valid for small overlaps, no cohesion, no damping), the restitution damping's
// coefficient against its target over 0.1–2 m/s, and JKR capture below the sticking speed √(2W/m*) with W the
// energy of the JKR hysteresis loop (Thornton & Ning, Powder Technol. 99 (1998) 154), rebound above it, and the
// pull-off force 3πγR*.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "auger/dem/impact.hpp"

using namespace auger::dem;

namespace {

ImpactSetup base_setup(ImpactTarget target) {
  ImpactSetup s;
  s.target = target;
  s.particle = {"glass-like", 2500.0, 1e8, 0.3};
  s.wall = {"steel-like", 7800.0, 2e8, 0.28};
  s.radius_m = 1e-3;
  s.model.normal = NormalLaw::hertz;
  s.model.damping = DampingLaw::none;
  s.model.tangential = TangentialLaw::mindlin;
  s.properties.restitution = 1.0;
  s.properties.friction = 0.5;
  return s;
}

const char* name(ImpactTarget t) { return t == ImpactTarget::particle_wall ? "wall" : "pair"; }

}  // namespace

TEST(ImpactClosedForms, HertzDurationOverlapAndForce) {
  // Undamped Hertz impacts, 1000 steps per contact. Tolerances: duration 0.5 % (the constant 2.87 has 3 digits,
  // exact 2.8683; the step count resolves 0.1 %), maximum overlap and force 0.1 % (the peak is flat: its sampling
  // error is O((dt/t_c)²)).
  for (ImpactTarget target : {ImpactTarget::particle_particle, ImpactTarget::particle_wall}) {
    for (double v : {0.1, 1.0, 2.0}) {
      ImpactSetup s = base_setup(target);
      s.speed_m_s = v;
      const ImpactPlan plan = plan_impact(s);
      const ImpactOutcome o = run_impact(s);
      ASSERT_TRUE(o.touched && !o.stuck);
      const double d = hertz_max_overlap(plan.m_eff_kg, plan.r_eff_m, plan.e_eff_pa, v);
      const double f = hertz_max_force(plan.m_eff_kg, plan.r_eff_m, plan.e_eff_pa, v);
      std::printf(
          "%s v = %.1f m/s: t_c %.6g s (Hertz %.6g, %+.3f %%), overlap %.6g m (%+.4f %%), force %.6g N "
          "(%+.4f %%), e %.6f\n",
          name(target), v, o.contact_duration_s, plan.hertz_contact_duration_s,
          100 * (o.contact_duration_s / plan.hertz_contact_duration_s - 1), o.max_overlap_m,
          100 * (o.max_overlap_m / d - 1), o.max_force_n, 100 * (o.max_force_n / f - 1), o.restitution_normal);
      EXPECT_NEAR(o.contact_duration_s / plan.hertz_contact_duration_s, 1.0, 5e-3);
      EXPECT_NEAR(o.max_overlap_m / d, 1.0, 1e-3);
      EXPECT_NEAR(o.max_force_n / f, 1.0, 1e-3);
      EXPECT_NEAR(o.restitution_normal, 1.0, 1e-4);
      EXPECT_TRUE(std::isnan(o.restitution_tangential)) << "normal impact: no tangential restitution";
    }
  }
}

TEST(ImpactClosedForms, RestitutionDampingHitsItsTarget) {
  // The restitution damping over 0.1–2 m/s, five speeds, e = 0.2, 0.5, 0.8, both targets. Tolerance 1 % relative
  // (docs/dem.md measured −0.12 % at e = 0.2 on the pair).
  for (ImpactTarget target : {ImpactTarget::particle_particle, ImpactTarget::particle_wall}) {
    for (double e : {0.2, 0.5, 0.8}) {
      for (double v : {0.1, 0.3, 0.6, 1.0, 2.0}) {
        ImpactSetup s = base_setup(target);
        s.model.damping = DampingLaw::restitution_elastic;
        s.properties.restitution = e;
        s.speed_m_s = v;
        const ImpactOutcome o = run_impact(s);
        ASSERT_TRUE(o.touched && !o.stuck);
        std::printf("%s e = %.1f v = %.1f: measured %.5f (%+.3f %%)\n", name(target), e, v, o.restitution_normal,
                    100 * (o.restitution_normal / e - 1));
        EXPECT_NEAR(o.restitution_normal / e, 1.0, 0.01);
      }
    }
  }
}

TEST(ImpactClosedForms, JkrCaptureBelowTheStickingSpeedAndReboundAbove) {
  // Undamped JKR, both break-off rules that have a stable-branch closed form and the EDEM rule. The pair must be
  // captured at 0.95 v_s and rebound at 1.05 v_s (tolerance ±5 %: the break-off is detected one step late and the
  // approach starts at a finite gap, O(dt) effects on the lost energy; measured below). At 2 v_s the largest
  // tensile force is the pull-off 3πγR* (every rule passes the force minimum), tolerance 0.5 %.
  for (ImpactTarget target : {ImpactTarget::particle_particle, ImpactTarget::particle_wall}) {
    for (JkrBreakOff rule : {JkrBreakOff::load_controlled, JkrBreakOff::displacement_controlled, JkrBreakOff::edem}) {
      ImpactSetup s = base_setup(target);
      s.model.normal = NormalLaw::jkr;
      s.model.break_off = rule;
      s.properties.surface_energy_j_m2 = 0.05;
      const ImpactPlan probe = [&] {
        ImpactSetup p = s;
        p.speed_m_s = 1.0;
        return plan_impact(p);
      }();
      const double v_s = jkr_sticking_speed(rule, probe.m_eff_kg, probe.r_eff_m, probe.e_eff_pa, 0.05);
      s.speed_m_s = 0.95 * v_s;
      const ImpactOutcome below = run_impact(s);
      s.speed_m_s = 1.05 * v_s;
      const ImpactOutcome above = run_impact(s);
      s.speed_m_s = 2.0 * v_s;
      const ImpactOutcome fast = run_impact(s);
      const double f_c = jkr_pull_off_force(probe.r_eff_m, 0.05);
      std::printf(
          "%s rule %d: v_s = %.5g m/s; 0.95 v_s stuck %d; 1.05 v_s stuck %d (e %.4f); 2 v_s e %.4f, "
          "max tension %.6g N = %.5f F_c\n",
          name(target), static_cast<int>(rule), v_s, below.stuck, above.stuck, above.restitution_normal,
          fast.restitution_normal, fast.max_tensile_force_n, fast.max_tensile_force_n / f_c);
      EXPECT_TRUE(below.stuck);
      EXPECT_FALSE(above.stuck);
      // Energy: e² = 1 − (v_s/v)² for an undamped JKR impact (W lost from ½m*v²): 0.305 at 1.05 v_s, 0.866 at 2 v_s.
      EXPECT_NEAR(above.restitution_normal, std::sqrt(1.0 - 1.0 / (1.05 * 1.05)), 0.015);
      EXPECT_NEAR(fast.max_tensile_force_n / f_c, 1.0, 5e-3);
      EXPECT_NEAR(fast.restitution_normal, std::sqrt(1.0 - 0.25), 0.01);
    }
  }
}

TEST(ImpactClosedForms, StickingSpeedClosedFormReproducesThorntonNing) {
  // Thornton & Ning's v_s = 1.84 (F_c'^5/(E*² R* m*³))^{1/6} with F_c' = (3/2)πγR* (their γ is the work of
  // adhesion) for the displacement-controlled break; the closed-form energy must give their constant to 3 digits.
  const double r = 0.5e-3, e = 5e7, gamma = 0.05, m = 1e-6;
  const double v_s = jkr_sticking_speed(JkrBreakOff::displacement_controlled, m, r, e, gamma);
  const double f_c = 1.5 * std::numbers::pi * gamma * r;
  const double scale = std::pow(std::pow(f_c, 5) / (e * e * r * m * m * m), 1.0 / 6.0);
  std::printf("v_s / (F_c'^5/(E*^2 R* m*^3))^(1/6) = %.5f\n", v_s / scale);
  EXPECT_NEAR(v_s / scale, 1.84, 0.005);
  // The load-controlled break loses less energy (it stops at the force minimum, before the turning point).
  EXPECT_LT(jkr_sticking_speed(JkrBreakOff::load_controlled, m, r, e, gamma), v_s);
}
