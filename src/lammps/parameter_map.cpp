#include "auger/lammps/parameter_map.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "auger/core/error.hpp"
#include "auger/dem/contact/registry.hpp"
#include "auger/dem/contact_laws.hpp"

namespace auger::lammps {

namespace {

std::string number(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

[[noreturn]] void refuse(const std::string& where, const std::string& what, const std::string& fix) {
  throw InputError(where, "LAMMPS 20220106 cannot represent this: " + what, fix);
}

void map_normal(const ContactDescription& c, GranularSite site, const std::string& where, GranularCoefficients& out) {
  const double nu = c.poisson_ratio;
  if (!(nu > -1.0 && nu < 0.5))
    refuse(where, "Poisson ratio " + format_value(nu) + " outside (-1, 0.5)", "fix the material card");
  // LAMMPS's E* from (E, ν): 1/E* = 2(1−ν²)/E between spheres (pair_granular mix_stiffnessE), E/(2(1−ν))
  // against a wall (fix wall/gran 20220106). Solve for E so that LAMMPS's E* is auger's.
  out.youngs_modulus_pa =
      site == GranularSite::pair ? 2.0 * (1.0 - nu * nu) * c.e_eff_pa : 2.0 * (1.0 - nu) * c.e_eff_pa;
  out.poisson_ratio = nu;
  const bool cohesive = c.model.normal == dem::NormalLaw::jkr && c.properties.surface_energy_j_m2 > 0.0;
  out.surface_energy_j_m2 = cohesive ? c.properties.surface_energy_j_m2 : 0.0;
  if (cohesive && site == GranularSite::wall) {
    refuse(where,
           "JKR cohesion against a wall (surface energy " + format_value(out.surface_energy_j_m2) +
               " J/m^2): fix wall/gran jkr of LAMMPS 20220106 returns NaN forces once the sphere has separated past "
               "the pull-off (measured, docs/lammps.md)",
           "set particle_wall.surface_energy_j_m2 = 0 or use --engine auger");
  }
  if (cohesive && c.model.break_off != dem::JkrBreakOff::load_controlled) {
    refuse(where,
           "model.break_off = " + std::string(dem::contact::law_name(c.model.break_off)) +
               ": LAMMPS breaks a JKR contact at the force minimum −3πγR* (δ ≈ −0.572·X), auger's load_controlled rule",
           "set model.break_off = \"load_controlled\" in the material card (or --set model.break_off=load_controlled)");
  }
  if (cohesive && c.model.friction_cap != dem::FrictionCap::thornton_offset) {
    refuse(where, "model.friction_cap = repulsive_part: LAMMPS caps friction with |F_ne + 2F_c| (thornton_offset)",
           "set model.friction_cap = \"thornton_offset\"");
  }
}

void map_damping(const ContactDescription& c, const std::string& where, GranularCoefficients& out) {
  const double e = c.properties.restitution;
  if (c.model.damping == dem::DampingLaw::none || e >= 1.0) {
    out.tsuji_damping = false;  // `damping velocity 0`: no damping
    out.damping_argument = 0.0;
    return;
  }
  // restitution_elastic and restitution_overlap coincide for Hertz (2E*a = 2E*√(R*δ)); auger rejects the
  // overlap form with JKR. η = 2√(5/6)|β|√(2E*a m*) (auger) = α√((4/3)E*a m*) (LAMMPS tsuji) ⇔ α = √5|β|.
  const double alpha = std::sqrt(5.0) * std::abs(dem::restitution_damping_ratio(e));
  const double argument = tsuji_argument_for_alpha(alpha);
  if (!std::isfinite(argument)) {
    refuse(where,
           "restitution " + format_value(e) + " needs a Tsuji coefficient α = √5|β| = " + format_value(alpha) +
               ", outside the range of LAMMPS's Tsuji polynomial on [0, 1] (α from 3e-4 to 1.2728, i.e. e from about "
               "0.114 to 0.9996)",
           "use a restitution between 0.114 and 0.9996, or 1 (no damping)");
  }
  out.tsuji_damping = true;
  out.damping_argument = argument;
}

void map_tangential(const ContactDescription& c, const std::string& where, GranularCoefficients& out) {
  switch (c.model.tangential) {
    case dem::TangentialLaw::none:
      out.tangential_history = false;
      return;
    case dem::TangentialLaw::mindlin:
      out.tangential_history = true;
      out.tangential_stiffness_pa = 8.0 * c.g_eff_pa;
      out.tangential_damping_ratio = std::sqrt(4.0 * c.g_eff_pa / c.e_eff_pa);
      out.friction = c.properties.friction;
      if (out.friction > 0.0) {
        out.notes.push_back(
            "contact-point lever: LAMMPS takes the contact-point velocity at R from the centre (the "
            "torque at R - delta/2 between spheres, R against a wall), auger both at R - delta/2 "
            "(spheres) and R - delta (wall); oblique impacts differ by O(delta/R) (docs/lammps.md)");
      }
      if (out.friction > 0.0 && c.model.damping != dem::DampingLaw::none && c.properties.restitution < 1.0) {
        out.notes.push_back(
            "tangential sliding with damping: while the contact slides (always at its end, where the "
            "cap mu*F_n falls to 0) LAMMPS resets the spring to carry the capped force plus the "
            "damping term, auger to carry the capped force alone; the tangential restitution and "
            "rebound spin of oblique impacts differ (measured e_t 0.24 vs -0.01 at 10 deg, mu 0.3, "
            "e 0.5; 0.65 vs -0.05 at 20 deg, mu 5; docs/lammps.md)");
      }
      return;
    case dem::TangentialLaw::mindlin_deresiewicz:
      refuse(where,
             "model.tangential = mindlin_deresiewicz: LAMMPS has no Mindlin–Deresiewicz partial slip (its "
             "mindlin_rescale departs from it by up to 0.41 in Ψ₂, docs/dem.md)",
             "set model.tangential = \"mindlin\"");
  }
}

void map_rolling(const ContactDescription& c, const std::string& where, GranularCoefficients& out) {
  switch (c.model.rolling) {
    case dem::RollingLaw::none:
      out.rolling = false;
      return;
    case dem::RollingLaw::constant_torque:
      refuse(where,
             "model.rolling = constant_torque: LAMMPS 20220106 has rolling sds only (a spring, no constant torque)",
             "set model.rolling = \"epsd\" (mapped to sds, see docs/lammps.md) or \"none\"");
    case dem::RollingLaw::own_spin:
      refuse(where,
             "model.rolling = own_spin: LAMMPS's rolling torque acts on the relative rolling, not on each particle's "
             "own spin",
             "set model.rolling = \"epsd\" (mapped to sds, see docs/lammps.md) or \"none\"");
    case dem::RollingLaw::epsd:
      break;
  }
  if (!(c.rolling_reference_radius_m > 0.0) || !(c.r_eff_m > 0.0) || !(c.rolling_inertia_kg_m2 > 0.0)) {
    throw InputError(
        where, "epsd rolling needs a reference contact radius, R* and I_r > 0 to be mapped to LAMMPS sds",
        "pass ContactDescription::rolling_reference_radius_m (internal error if this comes from a command)");
  }
  // auger: k_r = 2.25·(2E*a)·μ_r²·R*² [N·m/rad], capped at μ_r R* F_cap, viscous η_r·2√(I_r k_r) below the cap
  // (Ai et al. 2011 model C). LAMMPS sds: torque R*·n × F_r, F_r = −k_roll ξ − γ_roll v_rl, v_rl = R*(ω_rel × n),
  // capped at μ_roll·F_cap: torque stiffness k_roll R*², damping γ_roll R*².
  const double a = c.rolling_reference_radius_m;
  const double r2 = c.r_eff_m * c.r_eff_m;
  const double mu_r = c.properties.rolling_friction;
  const double k_r = 2.25 * 2.0 * c.e_eff_pa * a * mu_r * mu_r * r2;
  out.rolling = true;
  out.rolling_stiffness_n_m = k_r / r2;
  out.rolling_damping_n_s_m = c.properties.rolling_damping_ratio * 2.0 * std::sqrt(c.rolling_inertia_kg_m2 * k_r) / r2;
  out.rolling_friction = mu_r;
  out.notes.push_back(
      "rolling epsd -> sds: auger's spring k_r = 2.25*2E*a*mu_r^2*R*^2 grows with the contact radius a; LAMMPS's is "
      "constant, frozen here at a = " +
      format_value(a) +
      " m (stiffer below, softer above); the cap "
      "mu_r R* F_cap is the same");
}

}  // namespace

double tsuji_alpha(double argument) {
  const double e = argument;
  return 1.2728 - 4.2783 * e + 11.087 * e * e - 22.348 * e * e * e + 27.467 * std::pow(e, 4) - 18.022 * std::pow(e, 5) +
         4.8218 * std::pow(e, 6);
}

double tsuji_argument_for_alpha(double alpha) {
  double lo = 0.0, hi = 1.0;
  if (!(alpha <= tsuji_alpha(lo) && alpha >= tsuji_alpha(hi))) return std::numeric_limits<double>::quiet_NaN();
  for (int it = 0; it < 200 && hi - lo > 1e-16; ++it) {
    const double mid = 0.5 * (lo + hi);
    (tsuji_alpha(mid) > alpha ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

GranularCoefficients map_contact(const ContactDescription& contact, GranularSite site, const std::string& where) {
  if (!(contact.e_eff_pa > 0.0) || !(contact.g_eff_pa > 0.0)) {
    throw InputError(
        where,
        "E* and G* must be > 0 (got " + format_value(contact.e_eff_pa) + ", " + format_value(contact.g_eff_pa) + ")",
        "fix the material card's Young's moduli");
  }
  GranularCoefficients out;
  map_normal(contact, site, where, out);
  map_damping(contact, where, out);
  map_tangential(contact, where, out);
  map_rolling(contact, where, out);
  return out;
}

std::string granular_arguments(const GranularCoefficients& c) {
  std::ostringstream s;
  s << "jkr " << number(c.youngs_modulus_pa) << ' ' << number(c.damping_argument) << ' ' << number(c.poisson_ratio)
    << ' ' << number(c.surface_energy_j_m2) << " damping " << (c.tsuji_damping ? "tsuji" : "velocity");
  if (c.tangential_history) {
    s << " tangential mindlin " << number(c.tangential_stiffness_pa) << ' ' << number(c.tangential_damping_ratio) << ' '
      << number(c.friction);
  } else {
    s << " tangential linear_nohistory 0 0";
  }
  if (c.rolling) {
    s << " rolling sds " << number(c.rolling_stiffness_n_m) << ' ' << number(c.rolling_damping_n_s_m) << ' '
      << number(c.rolling_friction);
  }
  return s.str();
}

}  // namespace auger::lammps
