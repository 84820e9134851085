// Contact kernels; see include/auger/dem/contact_laws.hpp for the equations and their sources.
#include "auger/dem/contact_laws.hpp"

#include <cmath>
#include <algorithm>
#include <limits>
#include <numbers>
#include <string>

#include "auger/core/error.hpp"

namespace auger::dem {

double effective_youngs_modulus(double youngs_i_pa, double poisson_i, double youngs_j_pa, double poisson_j) {
  // 1/E* = (1−ν_i²)/E_i + (1−ν_j²)/E_j (Johnson 1985 eq. 4.22); an infinite modulus (rigid wall) adds 0.
  const double inv = (1.0 - poisson_i * poisson_i) / youngs_i_pa + (1.0 - poisson_j * poisson_j) / youngs_j_pa;
  return 1.0 / inv;
}

double effective_shear_modulus(double youngs_i_pa, double poisson_i, double youngs_j_pa, double poisson_j) {
  // 1/G* = 2(2−ν_i)(1+ν_i)/E_i + 2(2−ν_j)(1+ν_j)/E_j, i.e. (2−ν_i)/G_i + (2−ν_j)/G_j (Mindlin 1949).
  const double inv = 2.0 * (2.0 - poisson_i) * (1.0 + poisson_i) / youngs_i_pa +
                     2.0 * (2.0 - poisson_j) * (1.0 + poisson_j) / youngs_j_pa;
  return 1.0 / inv;
}

double hertz_contact_duration(double m_eff_kg, double r_eff_m, double e_eff_pa, double impact_speed_m_s) {
  // t_c = 2.87 (m*²/(R* E*² v))^{1/5} (Johnson 1985 §11.4).
  return 2.87 * std::pow(m_eff_kg * m_eff_kg / (r_eff_m * e_eff_pa * e_eff_pa * impact_speed_m_s), 0.2);
}

double jkr_contact_radius_nothrow(double overlap_m, double r_eff_m, double e_eff_pa, double gamma_j_m2,
                                  double guess_m) noexcept {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!(r_eff_m > 0.0) || !(e_eff_pa > 0.0) || !(gamma_j_m2 >= 0.0) || !std::isfinite(overlap_m) ||
      !std::isfinite(gamma_j_m2)) {
    return nan;
  }
  if (gamma_j_m2 == 0.0) return overlap_m > 0.0 ? std::sqrt(r_eff_m * overlap_m) : 0.0;
  // f(x) = x⁴/R* − c·x − δ with x = √a and c = √(4πγ/E*); f is convex for x > 0 with its minimum at
  // x_t³ = c·R*/4 (the turning point of δ(a)). The stable branch is x >= x_t, where f is increasing.
  const double c = std::sqrt(4.0 * std::numbers::pi * gamma_j_m2 / e_eff_pa);
  const double x_turn = std::cbrt(c * r_eff_m / 4.0);
  const double delta_turn = x_turn * x_turn * x_turn * x_turn / r_eff_m - c * x_turn;
  if (overlap_m < delta_turn) {
    // Allow round-off right at the turning point; below it no contact exists.
    return overlap_m < delta_turn - 1e-12 * std::abs(delta_turn) ? nan : x_turn * x_turn;
  }
  const double x = jkr_sqrt_contact_radius(overlap_m, r_eff_m, 1.0 / r_eff_m, c, x_turn, guess_m);
  return x * x;
}

double contact_radius_from_overlap(double overlap_m, double r_eff_m, double e_eff_pa, double gamma_j_m2) {
  const double a = jkr_contact_radius_nothrow(overlap_m, r_eff_m, e_eff_pa, gamma_j_m2);
  if (std::isnan(a)) {
    if (!(r_eff_m > 0.0) || !(e_eff_pa > 0.0) || !(gamma_j_m2 >= 0.0) || !std::isfinite(overlap_m) ||
        !std::isfinite(gamma_j_m2)) {
      throw NumericalError("contact_radius_from_overlap: invalid arguments (overlap " + format_value(overlap_m) +
                           " m, R* " + format_value(r_eff_m) + " m, E* " + format_value(e_eff_pa) + " Pa, gamma " +
                           format_value(gamma_j_m2) + " J/m^2); R* and E* must be > 0, gamma >= 0, all finite");
    }
    throw NumericalError("contact_radius_from_overlap: overlap " + format_value(overlap_m) +
                         " m is below the JKR turning point " +
                         format_value(jkr_break_off_overlap(JkrBreakOff::displacement_controlled, r_eff_m, e_eff_pa,
                                                            gamma_j_m2)) +
                         " m, where no contact exists; break the contact before evaluating it");
  }
  return a;
}

double jkr_break_off_overlap(JkrBreakOff rule, double r_eff_m, double e_eff_pa, double gamma_j_m2) {
  if (gamma_j_m2 <= 0.0) return 0.0;
  double a = 0.0;
  switch (rule) {
    case JkrBreakOff::load_controlled: a = jkr_force_minimum_radius(r_eff_m, e_eff_pa, gamma_j_m2); break;
    case JkrBreakOff::displacement_controlled: a = jkr_turning_point_radius(r_eff_m, e_eff_pa, gamma_j_m2); break;
    case JkrBreakOff::edem: a = jkr_edem_break_radius(r_eff_m, e_eff_pa, gamma_j_m2); break;
  }
  return jkr_overlap_from_radius(a, r_eff_m, e_eff_pa, gamma_j_m2);
}

double restitution_damping_ratio(double restitution) {
  if (!(restitution > 0.0 && restitution <= 1.0)) {
    throw InputError("restitution coefficient", "value " + format_value(restitution) + " is outside (0, 1]",
                     "give a coefficient of restitution greater than 0 and at most 1");
  }
  const double log_e = std::log(restitution);
  return log_e / std::sqrt(log_e * log_e + std::numbers::pi * std::numbers::pi);
}

double rayleigh_time(double radius_m, double density_kg_m3, double youngs_pa, double poisson) {
  const double shear = youngs_pa / (2.0 * (1.0 + poisson));
  return std::numbers::pi * radius_m * std::sqrt(density_kg_m3 / shear) / (0.1631 * poisson + 0.8766);
}

}  // namespace auger::dem
