// The parameter map from auger's contact laws to LAMMPS granular coefficients: the stated conversions (E* per
// site, Tsuji remapping of the restitution, k_t = 8G*, x_γt = √(4G*/E*), EPSD → SDS with its note) and the
// refusals, each naming the reason and the fix.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "auger/core/error.hpp"
#include "auger/dem/contact_laws.hpp"
#include "auger/lammps/parameter_map.hpp"

using namespace auger;
using namespace auger::lammps;

namespace {

ContactDescription hertz_contact() {
  ContactDescription c;
  c.model.normal = dem::NormalLaw::hertz;
  c.properties.restitution = 0.5;
  c.properties.friction = 0.4;
  c.e_eff_pa = 1.0e8;
  c.g_eff_pa = 4.0e7;
  c.poisson_ratio = 0.25;
  c.r_eff_m = 1e-3;
  c.rolling_inertia_kg_m2 = 1e-9;
  c.rolling_reference_radius_m = 1e-4;
  return c;
}

std::string refusal(const ContactDescription& c) {
  try {
    map_contact(c, GranularSite::pair, "case x: particle-particle");
  } catch (const InputError& e) {
    return std::string(e.what());
  }
  return {};
}

}  // namespace

TEST(LammpsParameterMap, YoungsModulusGivesAugersEffectiveModulusAtBothSites) {
  const ContactDescription c = hertz_contact();
  const GranularCoefficients pair = map_contact(c, GranularSite::pair, "pair");
  const GranularCoefficients wall = map_contact(c, GranularSite::wall, "wall");
  const double nu = c.poisson_ratio;
  // LAMMPS: E* = 1/(2(1−ν²)/E) between spheres, E/(2(1−ν)) against a wall (20220106).
  EXPECT_NEAR(pair.youngs_modulus_pa / (2.0 * (1.0 - nu * nu)), c.e_eff_pa, 1e-6 * c.e_eff_pa);
  EXPECT_NEAR(wall.youngs_modulus_pa / (2.0 * (1.0 - nu)), c.e_eff_pa, 1e-6 * c.e_eff_pa);
  EXPECT_EQ(pair.surface_energy_j_m2, 0.0);  // Hertz as jkr with γ = 0
  EXPECT_DOUBLE_EQ(pair.tangential_stiffness_pa, 8.0 * c.g_eff_pa);
  EXPECT_DOUBLE_EQ(pair.tangential_damping_ratio, std::sqrt(4.0 * c.g_eff_pa / c.e_eff_pa));
  EXPECT_DOUBLE_EQ(pair.friction, 0.4);
  EXPECT_FALSE(pair.rolling);
}

TEST(LammpsParameterMap, RestitutionIsRemappedThroughTheTsujiPolynomial) {
  // LAMMPS tsuji: η = α(arg)√(m*·(4/3)E*a); auger: η = 2√(5/6)|β|√(2E*a m*) ⇒ α(arg) = √5|β(e)|.
  for (double e : {0.12, 0.2, 0.5, 0.8, 0.99}) {
    ContactDescription c = hertz_contact();
    c.properties.restitution = e;
    const GranularCoefficients g = map_contact(c, GranularSite::pair, "pair");
    ASSERT_TRUE(g.tsuji_damping);
    const double beta = dem::restitution_damping_ratio(e);
    EXPECT_NEAR(tsuji_alpha(g.damping_argument), std::sqrt(5.0) * std::abs(beta), 1e-12) << "e = " << e;
    const double eta_lammps = tsuji_alpha(g.damping_argument) * std::sqrt(4.0 / 3.0);
    const double eta_auger = 2.0 * std::sqrt(5.0 / 6.0) * std::abs(beta) * std::sqrt(2.0);
    EXPECT_NEAR(eta_lammps, eta_auger, 1e-12 * eta_auger);
    // The naive use of e as Tsuji's argument would not be auger's damping (near e = 1 both tend to 1).
    if (e <= 0.8) {
      EXPECT_GT(std::abs(g.damping_argument - e), 0.05) << "e = " << e;
    }
  }
  ContactDescription undamped = hertz_contact();
  undamped.properties.restitution = 1.0;
  EXPECT_FALSE(map_contact(undamped, GranularSite::pair, "pair").tsuji_damping);
  undamped.properties.restitution = 0.5;
  undamped.model.damping = dem::DampingLaw::none;
  const GranularCoefficients none = map_contact(undamped, GranularSite::pair, "pair");
  EXPECT_FALSE(none.tsuji_damping);
  EXPECT_EQ(none.damping_argument, 0.0);
}

TEST(LammpsParameterMap, TsujiPolynomialDecreasesAndInvertsOnItsRange) {
  double previous = tsuji_alpha(0.0);
  for (int k = 1; k <= 1000; ++k) {
    const double a = tsuji_alpha(k / 1000.0);
    EXPECT_LT(a, previous) << "at " << k / 1000.0;
    previous = a;
  }
  for (double alpha : {1.2, 0.8, 0.3, 0.01}) EXPECT_NEAR(tsuji_alpha(tsuji_argument_for_alpha(alpha)), alpha, 1e-12);
  EXPECT_TRUE(std::isnan(tsuji_argument_for_alpha(1.3)));
}

TEST(LammpsParameterMap, RefusesWhatLammpsCannotRepresentWithTheReason) {
  ContactDescription c = hertz_contact();
  c.properties.restitution = 0.05;
  EXPECT_NE(refusal(c).find("Tsuji polynomial"), std::string::npos) << refusal(c);

  c = hertz_contact();
  c.model.tangential = dem::TangentialLaw::mindlin_deresiewicz;
  EXPECT_NE(refusal(c).find("mindlin_deresiewicz"), std::string::npos) << refusal(c);

  c = hertz_contact();
  c.model.rolling = dem::RollingLaw::constant_torque;
  c.properties.rolling_friction = 0.1;
  EXPECT_NE(refusal(c).find("rolling sds only"), std::string::npos) << refusal(c);
  c.model.rolling = dem::RollingLaw::own_spin;
  EXPECT_NE(refusal(c).find("own spin"), std::string::npos) << refusal(c);

  c = hertz_contact();
  c.model.normal = dem::NormalLaw::jkr;
  c.properties.surface_energy_j_m2 = 0.1;
  c.model.break_off = dem::JkrBreakOff::displacement_controlled;
  const std::string break_off = refusal(c);
  EXPECT_NE(break_off.find("load_controlled"), std::string::npos) << break_off;
  EXPECT_NE(break_off.find("case x: particle-particle"), std::string::npos) << break_off;
  c.model.break_off = dem::JkrBreakOff::edem;
  EXPECT_FALSE(refusal(c).empty());
  c.model.break_off = dem::JkrBreakOff::load_controlled;
  c.model.friction_cap = dem::FrictionCap::repulsive_part;
  EXPECT_NE(refusal(c).find("thornton_offset"), std::string::npos) << refusal(c);
  c.model.friction_cap = dem::FrictionCap::thornton_offset;
  EXPECT_TRUE(refusal(c).empty());
  EXPECT_DOUBLE_EQ(map_contact(c, GranularSite::pair, "pair").surface_energy_j_m2, 0.1);

  // Without cohesion the break-off rule and the friction cap do not matter (γ = 0: Hertz, elastic cap).
  c = hertz_contact();
  c.model.normal = dem::NormalLaw::jkr;
  c.model.break_off = dem::JkrBreakOff::displacement_controlled;
  c.model.friction_cap = dem::FrictionCap::repulsive_part;
  EXPECT_TRUE(refusal(c).empty()) << refusal(c);
}

TEST(LammpsParameterMap, EpsdRollingBecomesSdsAtTheStatedReferenceRadius) {
  ContactDescription c = hertz_contact();
  c.model.rolling = dem::RollingLaw::epsd;
  c.properties.rolling_friction = 0.1;
  c.properties.rolling_damping_ratio = 0.3;
  const GranularCoefficients g = map_contact(c, GranularSite::pair, "pair");
  ASSERT_TRUE(g.rolling);
  const double k_r =
      2.25 * 2.0 * c.e_eff_pa * c.rolling_reference_radius_m * 0.01 * c.r_eff_m * c.r_eff_m;  // Ai et al. eq. 15
  EXPECT_NEAR(g.rolling_stiffness_n_m * c.r_eff_m * c.r_eff_m, k_r, 1e-9 * k_r);
  const double c_r = 0.3 * 2.0 * std::sqrt(c.rolling_inertia_kg_m2 * k_r);
  EXPECT_NEAR(g.rolling_damping_n_s_m * c.r_eff_m * c.r_eff_m, c_r, 1e-9 * c_r);
  EXPECT_DOUBLE_EQ(g.rolling_friction, 0.1);
  bool stated = false;
  for (const std::string& note : g.notes) stated = stated || note.find("frozen") != std::string::npos;
  EXPECT_TRUE(stated) << "the EPSD -> SDS approximation is stated in the notes";
  const std::string args = granular_arguments(g);
  EXPECT_NE(args.find(" rolling sds "), std::string::npos) << args;
  EXPECT_EQ(args.rfind("jkr ", 0), 0u) << args;
  EXPECT_NE(args.find(" damping tsuji tangential mindlin "), std::string::npos) << args;
}

TEST(LammpsParameterMap, TangentialNoneWritesNoTangentialForce) {
  ContactDescription c = hertz_contact();
  c.model.tangential = dem::TangentialLaw::none;
  const std::string args = granular_arguments(map_contact(c, GranularSite::pair, "pair"));
  EXPECT_NE(args.find("tangential linear_nohistory 0 0"), std::string::npos) << args;
}

TEST(LammpsParameterMap, TheTangentialDifferencesAreStated) {
  const auto has = [](const GranularCoefficients& g, const char* text) {
    for (const std::string& note : g.notes)
      if (note.find(text) != std::string::npos) return true;
    return false;
  };
  ContactDescription c = hertz_contact();  // e = 0.5, μ = 0.4
  const GranularCoefficients damped = map_contact(c, GranularSite::wall, "wall");
  EXPECT_TRUE(has(damped, "sliding with damping"));
  EXPECT_TRUE(has(damped, "lever"));
  c.properties.restitution = 1.0;
  EXPECT_FALSE(has(map_contact(c, GranularSite::wall, "wall"), "sliding with damping"));
  c.properties.friction = 0.0;
  EXPECT_TRUE(map_contact(c, GranularSite::wall, "wall").notes.empty()) << "frictionless, undamped: the map is exact";
}
