// Contact kernels against closed forms (Johnson 1985; Johnson, Kendall & Roberts 1971; Mindlin 1949).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "auger/core/error.hpp"
#include "auger/dem/contact_laws.hpp"
#include "auger/dem/contact_model.hpp"

using namespace auger::dem;
constexpr double pi = std::numbers::pi;

// Flour-like pair used throughout: R* of two 0.1 mm spheres, E of G = 6e7 Pa with ν = 0.25.
constexpr double nu = 0.25;
constexpr double youngs = 2.0 * 6e7 * (1.0 + nu);
const double r_eff = effective_radius(1e-4, 1e-4);
const double e_eff = effective_youngs_modulus(youngs, nu, youngs, nu);
constexpr double gamma_flour = 0.364;

TEST(MixingRules, IdenticalSpheresAndWalls) {
  EXPECT_NEAR(effective_youngs_modulus(youngs, nu, youngs, nu), youngs / (2.0 * (1.0 - nu * nu)), 1e-6);
  // 1/G* = 2·2(2−ν)(1+ν)/E  ->  G* = G/(2(2−ν)) with G = E/(2(1+ν)).
  EXPECT_NEAR(effective_shear_modulus(youngs, nu, youngs, nu), 6e7 / (2.0 * (2.0 - nu)), 1e-6);
  // Rigid wall: E = ∞ contributes nothing.
  EXPECT_NEAR(effective_youngs_modulus(youngs, nu, infinite, 0.3), youngs / (1.0 - nu * nu), 1e-6);
  EXPECT_DOUBLE_EQ(effective_radius(2e-3, infinite), 2e-3);
  EXPECT_DOUBLE_EQ(effective_radius(2e-3, 2e-3), 1e-3);
  EXPECT_DOUBLE_EQ(effective_mass(3.0, infinite), 3.0);
  EXPECT_DOUBLE_EQ(effective_mass(3.0, 6.0), 2.0);
}

TEST(Hertz, ForceAndStiffnessClosedForm) {
  const double delta = 1e-6;
  EXPECT_NEAR(hertz_force(delta, r_eff, e_eff), 4.0 / 3.0 * e_eff * std::sqrt(r_eff) * std::pow(delta, 1.5),
              1e-12 * hertz_force(delta, r_eff, e_eff));
  // Stiffness is dF/dδ: central difference, truncation error ~ h²·F''' ≈ 1e-8 relative for h = 1e-4·δ.
  const double h = 1e-4 * delta;
  const double numeric = (hertz_force(delta + h, r_eff, e_eff) - hertz_force(delta - h, r_eff, e_eff)) / (2.0 * h);
  EXPECT_NEAR(hertz_stiffness(delta, r_eff, e_eff), numeric, 1e-7 * numeric);
  EXPECT_EQ(hertz_force(-1e-9, r_eff, e_eff), 0.0);
  EXPECT_EQ(hertz_stiffness(0.0, r_eff, e_eff), 0.0);
}

TEST(Jkr, ForceAtTouchIsEightNinthsOfPullOff) {
  const double a = contact_radius_from_overlap(0.0, r_eff, e_eff, gamma_flour);
  // a(δ=0)³ = 4πγR*²/E* (from δ = 0 in δ(a)).
  EXPECT_NEAR(a, std::cbrt(4.0 * pi * gamma_flour * r_eff * r_eff / e_eff), 1e-12 * a);
  const double w = 2.0 * gamma_flour;
  EXPECT_NEAR(jkr_force_from_radius(a, r_eff, e_eff, gamma_flour), -(8.0 / 9.0) * 1.5 * pi * w * r_eff,
              1e-10 * jkr_pull_off_force(r_eff, gamma_flour));
}

TEST(Jkr, RepulsivePartIsTheHertzForceAtTheSameContactRadius) {
  // 4E*a³/(3R*) is the Hertz force at the overlap a²/R* that gives the same contact radius; the rest of the JKR
  // force is the adhesive term 4√(πγE*)a^{3/2}. Tolerance: a few ulp of the product of four factors.
  for (double a : {1e-6, 3e-5, 1e-4, 4e-4}) {
    const double repulsive = jkr_repulsive_force_from_radius(a, 1.0 / r_eff, e_eff);
    const double hertz = hertz_force(a * a / r_eff, r_eff, e_eff);
    EXPECT_NEAR(repulsive, hertz, 1e-14 * hertz) << "a = " << a;
    const double adhesive = 4.0 * std::sqrt(pi * gamma_flour * e_eff) * a * std::sqrt(a);
    const double jkr = jkr_force_from_radius(a, r_eff, e_eff, gamma_flour);
    EXPECT_NEAR(repulsive - adhesive, jkr, 1e-13 * std::max(std::abs(jkr), adhesive)) << "a = " << a;
  }
}

TEST(Jkr, ZeroLoadRadius) {
  const double w = 2.0 * gamma_flour;
  const double a0 = std::cbrt(9.0 * pi * w * r_eff * r_eff / (2.0 * e_eff));
  EXPECT_NEAR(jkr_zero_load_radius(r_eff, e_eff, gamma_flour), a0, 1e-14 * a0);
  const double f_c = jkr_pull_off_force(r_eff, gamma_flour);
  EXPECT_NEAR(jkr_force_from_radius(a0, r_eff, e_eff, gamma_flour), 0.0, 1e-12 * f_c);
  const double delta0 = jkr_overlap_from_radius(a0, r_eff, e_eff, gamma_flour);
  EXPECT_GT(delta0, 0.0);  // at zero load the spheres overlap (a₀²/(3R*))
  EXPECT_NEAR(delta0, a0 * a0 / (3.0 * r_eff), 1e-12 * delta0);
  EXPECT_NEAR(contact_radius_from_overlap(delta0, r_eff, e_eff, gamma_flour), a0, 1e-12 * a0);
}

TEST(Jkr, ForceMinimumIsMinusThreePiGammaR) {
  const double a = jkr_force_minimum_radius(r_eff, e_eff, gamma_flour);
  const double f_c = 3.0 * pi * gamma_flour * r_eff;
  EXPECT_NEAR(jkr_force_from_radius(a, r_eff, e_eff, gamma_flour), -f_c, 1e-12 * f_c);
  // It is a minimum along a.
  EXPECT_GT(jkr_force_from_radius(a * 1.001, r_eff, e_eff, gamma_flour), -f_c);
  EXPECT_GT(jkr_force_from_radius(a * 0.999, r_eff, e_eff, gamma_flour), -f_c);
  // δ ≈ −0.572·X (crib sheet): exact 4^{-1/3}·... : with k = 4^{-1/3}... a = k(9πγR*²/E*)^{1/3}; via the universal
  // form δ/X = k'² − 2√k' with k' = (9/4)^{1/3}.
  const double x = jkr_separation_scale(r_eff, e_eff, gamma_flour);
  const double k = std::cbrt(9.0 / 4.0);
  EXPECT_NEAR(jkr_break_off_overlap(JkrBreakOff::load_controlled, r_eff, e_eff, gamma_flour) / x,
              k * k - 2.0 * std::sqrt(k), 1e-12);
  EXPECT_NEAR(k * k - 2.0 * std::sqrt(k), -0.572, 1e-3);
}

TEST(Jkr, TurningPointValues) {
  const double a_t = jkr_turning_point_radius(r_eff, e_eff, gamma_flour);
  const double f_c = jkr_pull_off_force(r_eff, gamma_flour);
  const double x = jkr_separation_scale(r_eff, e_eff, gamma_flour);
  const double delta_t = jkr_overlap_from_radius(a_t, r_eff, e_eff, gamma_flour);
  // dδ/da = 0 there.
  const double h = 1e-5 * a_t;
  EXPECT_NEAR((jkr_overlap_from_radius(a_t + h, r_eff, e_eff, gamma_flour) -
               jkr_overlap_from_radius(a_t - h, r_eff, e_eff, gamma_flour)) / (2.0 * h) * a_t / x,
              0.0, 1e-8);
  EXPECT_NEAR(delta_t / x, -1.19, 1e-3);
  EXPECT_NEAR(jkr_force_from_radius(a_t, r_eff, e_eff, gamma_flour), -(5.0 / 9.0) * f_c, 1e-12 * f_c);
  EXPECT_NEAR(jkr_break_off_overlap(JkrBreakOff::displacement_controlled, r_eff, e_eff, gamma_flour), delta_t,
              1e-14 * x);
  EXPECT_NEAR(contact_radius_from_overlap(delta_t, r_eff, e_eff, gamma_flour), a_t, 1e-6 * a_t);
  EXPECT_THROW(contact_radius_from_overlap(delta_t * 1.001, r_eff, e_eff, gamma_flour), auger::NumericalError);
  // EDEM's break point lies a little above the turning point in δ (crib sheet: δ ≈ −1.186·X).
  const double delta_edem = jkr_break_off_overlap(JkrBreakOff::edem, r_eff, e_eff, gamma_flour);
  EXPECT_NEAR(delta_edem / x, -1.186, 1e-3);
  EXPECT_GT(delta_edem, delta_t);
}

TEST(Jkr, VanishingSurfaceEnergyRecoversHertz) {
  for (double delta : {1e-8, 1e-7, 1e-6}) {
    const double a = contact_radius_from_overlap(delta, r_eff, e_eff, 1e-14);
    EXPECT_NEAR(a, std::sqrt(r_eff * delta), 1e-4 * a);
    EXPECT_NEAR(jkr_force_from_radius(a, r_eff, e_eff, 1e-14), hertz_force(delta, r_eff, e_eff),
                1e-3 * hertz_force(delta, r_eff, e_eff));
    EXPECT_DOUBLE_EQ(contact_radius_from_overlap(delta, r_eff, e_eff, 0.0), std::sqrt(r_eff * delta));
  }
  EXPECT_EQ(contact_radius_from_overlap(-1e-9, r_eff, e_eff, 0.0), 0.0);
}

TEST(Jkr, RadiusOverlapRoundTrip) {
  // Away from the turning point (where da/dδ is infinite) the inversion is well conditioned: 1e-12 relative.
  const double a_t = jkr_turning_point_radius(r_eff, e_eff, gamma_flour);
  const double a0 = jkr_zero_load_radius(r_eff, e_eff, gamma_flour);
  for (double factor = 1.2; factor < 50.0 * a0 / a_t; factor *= 1.07) {
    const double a = factor * a_t;
    const double delta = jkr_overlap_from_radius(a, r_eff, e_eff, gamma_flour);
    const double back = contact_radius_from_overlap(delta, r_eff, e_eff, gamma_flour);
    EXPECT_NEAR(back, a, 1e-12 * a) << "a/a_t = " << factor;
  }
  for (double gamma : {1e-3, 0.1, 10.0}) {
    const double x = jkr_separation_scale(r_eff, e_eff, gamma);
    for (double delta = -1.1 * x; delta < 1e-5; delta += 0.05 * x + std::abs(delta) * 0.3) {
      const double a = contact_radius_from_overlap(delta, r_eff, e_eff, gamma);
      EXPECT_NEAR(jkr_overlap_from_radius(a, r_eff, e_eff, gamma), delta, 1e-12 * std::max(std::abs(delta), x));
    }
  }
}

TEST(Damping, RestitutionRatio) {
  EXPECT_EQ(restitution_damping_ratio(1.0), 0.0);
  EXPECT_NEAR(restitution_damping_ratio(std::exp(-pi)), -1.0 / std::sqrt(2.0), 1e-15);
  EXPECT_THROW(restitution_damping_ratio(0.0), auger::InputError);
  EXPECT_THROW(restitution_damping_ratio(1.2), auger::InputError);
  EXPECT_NEAR(restitution_damping_coefficient(-0.5, 4.0, 9.0), 2.0 * std::sqrt(5.0 / 6.0) * 0.5 * 6.0, 1e-14);
}

TEST(TimeStep, RayleighTimeOfTheCribSheetExample) {
  // R = 1 mm, ρ = 1320 kg/m³, G = 6e7 Pa, ν = 0.25: t_R ≈ 1.6e-5 s (crib sheet, two digits).
  EXPECT_NEAR(rayleigh_time(1e-3, 1320.0, youngs, nu), 1.6e-5, 0.05e-5);
}

TEST(PairModel, RejectsIncompatibleSlots) {
  const Material flour{"flour", 1320.0, youngs, nu};
  InteractionProperties props;
  props.surface_energy_j_m2 = gamma_flour;
  ContactModelChoice choice;
  choice.normal = NormalLaw::jkr;
  choice.damping = DampingLaw::restitution_overlap;
  EXPECT_THROW(build_pair_model(choice, flour, flour, props, "flour-flour"), auger::InputError);
  choice.damping = DampingLaw::restitution_elastic;
  const PairModel model = build_pair_model(choice, flour, flour, props, "flour-flour");
  EXPECT_TRUE(model.cohesive());
  EXPECT_NEAR(model.break_off_overlap(r_eff),
              jkr_break_off_overlap(JkrBreakOff::displacement_controlled, r_eff, e_eff, gamma_flour),
              1e-12 * jkr_separation_scale(r_eff, e_eff, gamma_flour));
  choice.normal = NormalLaw::hertz;
  EXPECT_THROW(build_pair_model(choice, flour, flour, props, "flour-flour"), auger::InputError);
  props.surface_energy_j_m2 = 0.0;
  props.restitution = 0.0;
  EXPECT_THROW(build_pair_model(choice, flour, flour, props, "flour-flour"), auger::InputError);
  props.restitution = 0.5;
  props.friction = -0.1;
  EXPECT_THROW(build_pair_model(choice, flour, flour, props, "flour-flour"), auger::InputError);
}

TEST(Jkr, WarmStartedSolveAgreesWithColdSolve) {
  // The force loop warm-starts Newton from the previous step's radius; from below or above the root it must
  // converge to the same stable-branch radius (1e-13 relative).
  const double x = jkr_separation_scale(r_eff, e_eff, gamma_flour);
  for (double delta : {-1.1 * x, -0.5 * x, 0.0, 0.3 * x, 5.0 * x, 100.0 * x}) {
    const double cold = contact_radius_from_overlap(delta, r_eff, e_eff, gamma_flour);
    for (double factor : {0.3, 0.9, 0.999, 1.001, 1.1, 3.0}) {
      const double warm = jkr_contact_radius_nothrow(delta, r_eff, e_eff, gamma_flour, factor * cold);
      EXPECT_NEAR(warm, cold, 1e-13 * cold) << "delta/X " << delta / x << " guess factor " << factor;
    }
  }
  EXPECT_TRUE(std::isnan(jkr_contact_radius_nothrow(-2.0 * x, r_eff, e_eff, gamma_flour)));
}

TEST(Jkr, WarmStartedStepsMatchAnExtendedPrecisionSolve) {
  // The force loop solves once per step from the last step's radius and stops when Newton's own error estimate,
  // f''/(2f')·(correction)², is below round-off (no confirming extra step). Along a slow loading and unloading
  // path (0.1 % of the separation scale per step, as in a settled bed) and along fast jumps, every warm-started
  // root equals a long-double Newton solve of the same equation within 4 ulp.
  const double x = jkr_separation_scale(r_eff, e_eff, gamma_flour);
  const double c = std::sqrt(4.0 * pi * gamma_flour / e_eff);
  const double x_turn = std::cbrt(c * r_eff / 4.0);
  auto reference = [&](double delta) {
    long double s = std::sqrt(std::sqrt(2.0L * r_eff * std::abs(delta))) + std::cbrt(2.0L * c * r_eff);
    for (int i = 0; i < 200; ++i) {
      const long double f = s * s * s * s / r_eff - c * s - delta;
      const long double next = s - f / (4.0L * s * s * s / r_eff - c);
      if (next == s) break;
      s = next;
    }
    return static_cast<double>(s);
  };
  double guess = 0.0;
  auto check = [&](double delta) {
    const double s = jkr_sqrt_contact_radius(delta, r_eff, 1.0 / r_eff, c, x_turn, guess);
    const double exact = reference(delta);
    EXPECT_NEAR(s, exact, 4.0 * std::numeric_limits<double>::epsilon() * exact) << "delta/X " << delta / x;
    guess = s * s;
  };
  for (double delta = 0.0; delta < 20.0 * x; delta += 1e-3 * x) check(delta);     // slow loading
  for (double delta = 20.0 * x; delta > -0.9 * x; delta -= 1e-3 * x) check(delta);  // slow unloading
  for (double delta : {5.0 * x, -0.5 * x, 50.0 * x, 0.0, 10.0 * x}) check(delta);   // jumps
}

TEST(TangentialHistory, RotationOntoTheTangentPlaneKeepsLengthAndDirection) {
  // Against the exact projection and rescaling, for normals turned by 1e-9 to 1 rad from the plane the vector
  // lay in: the result lies in the new plane (1e-15 of its length), keeps the length (4 ulp) and points along
  // the projected vector (1e-15).
  const Vec3 v0{3e-7, -1e-7, 0.0};  // a spring in the plane z = 0, normal (0, 0, 1)
  for (double angle = 1e-9; angle < 1.0; angle *= 3.7) {
    const Vec3 n{std::sin(angle) * 0.6, std::sin(angle) * 0.8, std::cos(angle)};
    Vec3 v = v0;
    rotate_onto_tangent_plane(v, n);
    const Vec3 projected = v0 - n * dot(n, v0);
    const Vec3 exact = projected * std::sqrt(norm2(v0) / norm2(projected));
    const double length = std::sqrt(norm2(v0));
    EXPECT_LE(std::abs(dot(v, n)), 1e-15 * length) << "angle " << angle;
    EXPECT_NEAR(std::sqrt(norm2(v)), length, 4.0 * std::numeric_limits<double>::epsilon() * length) << "angle " << angle;
    EXPECT_LE(std::sqrt(norm2(v - exact)), 1e-15 * length) << "angle " << angle;
  }
  Vec3 zero{};
  rotate_onto_tangent_plane(zero, Vec3{0.0, 0.0, 1.0});
  EXPECT_EQ(norm2(zero), 0.0);
  Vec3 along{0.0, 0.0, 2e-7};  // along the normal: nothing tangential is left
  rotate_onto_tangent_plane(along, Vec3{0.0, 0.0, 1.0});
  EXPECT_EQ(norm2(along), 0.0);
}
