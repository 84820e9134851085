// Building and validating per-pair contact models (slot compatibility checked once, like a granular model
// builder; the checks are ours).
#include "auger/dem/contact_model.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "auger/core/error.hpp"

namespace auger::dem {
namespace {

void require_material(const Material& m, std::string_view where) {
  if (!(m.youngs_modulus_pa > 0.0) || !std::isfinite(m.youngs_modulus_pa)) {
    throw InputError(std::string(where), "material '" + m.name + "' has Young's modulus " +
                                             format_value(m.youngs_modulus_pa) + " Pa",
                     "give a finite Young's modulus > 0 (or derive it from the shear modulus, E = 2G(1+nu))");
  }
  if (!(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5)) {
    throw InputError(std::string(where),
                     "material '" + m.name + "' has Poisson's ratio " + format_value(m.poisson_ratio),
                     "give a Poisson's ratio in (-1, 0.5)");
  }
}

void require_range(double value, double lo, bool lo_open, double hi, std::string_view name, std::string_view where) {
  const bool ok = std::isfinite(value) && (lo_open ? value > lo : value >= lo) && value <= hi;
  if (!ok) {
    throw InputError(std::string(where), std::string(name) + " is " + format_value(value),
                     std::string("give ") + std::string(name) + " in " + (lo_open ? "(" : "[") + format_value(lo) +
                         ", " + format_value(hi) + "]");
  }
}

}  // namespace

PairModel build_pair_model(const ContactModelChoice& choice, const Material& material_i, const Material& material_j,
                           const InteractionProperties& properties, std::string_view where) {
  require_material(material_i, where);
  require_material(material_j, where);
  if (choice.normal == NormalLaw::jkr && choice.damping == DampingLaw::restitution_overlap) {
    throw InputError(std::string(where),
                     "JKR normal law combined with overlap-based damping (stiffness 2E*sqrt(R* delta) needs "
                     "delta > 0, but a JKR contact lives on at negative overlap)",
                     "use damping 'restitution_elastic' (stiffness 2E*a from the contact radius) with JKR");
  }
  const double big = 1e300;
  require_range(properties.friction, 0.0, false, big, "the friction coefficient", where);
  require_range(properties.rolling_friction, 0.0, false, big, "the rolling friction coefficient", where);
  require_range(properties.surface_energy_j_m2, 0.0, false, big, "the surface energy [J/m^2]", where);
  require_range(properties.rolling_damping_ratio, 0.0, false, big, "the rolling damping ratio", where);
  if (choice.normal == NormalLaw::hertz && properties.surface_energy_j_m2 > 0.0) {
    throw InputError(std::string(where),
                     "surface energy " + format_value(properties.surface_energy_j_m2) +
                         " J/m^2 given with the Hertz normal law, which has no cohesion",
                     "choose the JKR normal law or set the surface energy to 0");
  }
  if (choice.rolling != RollingLaw::none && properties.rolling_friction == 0.0) {
    throw InputError(std::string(where), "a rolling resistance model is selected with rolling friction 0",
                     "give a rolling friction coefficient > 0 or select rolling 'none'");
  }
  PairModel model;
  model.choice = choice;
  model.e_eff_pa = effective_youngs_modulus(material_i.youngs_modulus_pa, material_i.poisson_ratio,
                                            material_j.youngs_modulus_pa, material_j.poisson_ratio);
  model.g_eff_pa = effective_shear_modulus(material_i.youngs_modulus_pa, material_i.poisson_ratio,
                                           material_j.youngs_modulus_pa, material_j.poisson_ratio);
  if (choice.damping != DampingLaw::none) {
    require_range(properties.restitution, 0.0, true, 1.0, "the coefficient of restitution", where);
    model.beta = restitution_damping_ratio(properties.restitution);
  }
  model.friction = choice.tangential == TangentialLaw::none ? 0.0 : properties.friction;
  model.rolling_friction = choice.rolling == RollingLaw::none ? 0.0 : properties.rolling_friction;
  model.rolling_damping_ratio = properties.rolling_damping_ratio;
  model.gamma_j_m2 = choice.normal == NormalLaw::jkr ? properties.surface_energy_j_m2 : 0.0;
  if (model.gamma_j_m2 > 0.0) {
    // δ_break/X is universal: with a = k(πγR*²/E*)^{1/3}, δ/X = k² − 2√k. Evaluate with unit scales.
    const double x = jkr_separation_scale(1.0, 1.0, 1.0);
    model.break_off_over_scale = jkr_break_off_overlap(choice.break_off, 1.0, 1.0, 1.0) / x;
  }
  // Force-loop constants (see PairModel).
  model.damping_prefactor = choice.damping == DampingLaw::none ? 0.0 : -2.0 * std::sqrt(5.0 / 6.0) * model.beta;
  model.tangential_damping_factor = std::sqrt(4.0 * model.g_eff_pa / model.e_eff_pa);
  model.four_thirds_e_eff_pa = 4.0 / 3.0 * model.e_eff_pa;
  model.two_e_eff_pa = 2.0 * model.e_eff_pa;
  model.eight_g_eff_pa = 8.0 * model.g_eff_pa;
  if (model.gamma_j_m2 > 0.0) {
    const double gamma = model.gamma_j_m2, e = model.e_eff_pa, pi = std::numbers::pi;
    model.jkr_c = std::sqrt(4.0 * pi * gamma / e);
    model.jkr_turn_coefficient = std::cbrt(model.jkr_c / 4.0);
    model.jkr_adhesion_coefficient = 4.0 * std::sqrt(pi * gamma * e);
    model.break_off_coefficient = model.break_off_over_scale * std::cbrt(pi * pi * gamma * gamma / (e * e));
    model.cap_offset_per_radius = 2.0 * jkr_pull_off_force(1.0, gamma);
  }
  return model;
}

}  // namespace auger::dem
