#include "auger/dem/impact.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <string>

#include "auger/core/error.hpp"
#include "auger/dem/simulation.hpp"
#include "auger/dem/walls.hpp"

namespace auger::dem {

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

double sphere_mass(const Material& m, double radius_m) {
  return m.density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * radius_m * radius_m * radius_m;
}

/// Relative velocity of the contact points of a (at −r_a n from its centre) and of the target (b at +r_b n, or
/// the resting wall): u − (r_a ω_a + r_b ω_b) × n.
Vec3 contact_point_velocity(const ImpactSetup& setup, const Vec3& normal, const Vec3& velocity_a, const Vec3& spin_a,
                            const Vec3& velocity_b, const Vec3& spin_b) {
  const double r = setup.radius_m;
  if (setup.target == ImpactTarget::particle_wall) return velocity_a - cross(spin_a * r, normal);
  return (velocity_a - velocity_b) - cross(spin_a * r + spin_b * r, normal);
}

double overlap_of(const ImpactSetup& setup, const ImpactSample& s) {
  if (setup.target == ImpactTarget::particle_wall) return setup.radius_m - s.position_a_m.z;
  return 2.0 * setup.radius_m - norm(s.position_a_m - s.position_b_m);
}

}  // namespace

std::string_view impact_target_name(ImpactTarget target) noexcept {
  return target == ImpactTarget::particle_wall ? "particle-wall" : "particle-particle";
}

ImpactTarget impact_target_from_name(std::string_view name, std::string_view where) {
  if (name == "particle-particle") return ImpactTarget::particle_particle;
  if (name == "particle-wall") return ImpactTarget::particle_wall;
  throw InputError(std::string(where), "unknown impact target '" + std::string(name) + "'",
                   "use particle-particle or particle-wall");
}

ImpactPlan plan_impact(const ImpactSetup& setup) {
  const auto require = [](bool ok, const std::string& field, double value, const std::string& fix) {
    if (!ok) throw InputError("impact: " + field, "invalid value " + format_value(value), fix);
  };
  require(setup.radius_m > 0.0 && std::isfinite(setup.radius_m), "radius_m", setup.radius_m, "a radius > 0 m");
  require(setup.speed_m_s > 0.0 && std::isfinite(setup.speed_m_s), "speed_m_s", setup.speed_m_s,
          "an impact speed > 0 m/s, e.g. --speed 0.5");
  require(setup.angle_deg >= 0.0 && setup.angle_deg < 90.0, "angle_deg", setup.angle_deg,
          "an angle from the contact normal in [0, 90) degrees (0: head-on)");
  require(setup.steps_per_contact >= 20.0 && std::isfinite(setup.steps_per_contact), "steps_per_contact",
          setup.steps_per_contact, "at least 20 time steps per contact (1000 resolves the duration to 0.1 %)");
  require(
      setup.window_contact_times == 0.0 || (setup.window_contact_times > 1.0 && setup.window_contact_times <= 1000.0),
      "window_contact_times", setup.window_contact_times, "0 (automatic) or between 1 and 1000 contact durations");
  require(setup.particle.density_kg_m3 > 0.0, "particle density_kg_m3", setup.particle.density_kg_m3, "a density > 0");

  ImpactPlan plan;
  const bool wall = setup.target == ImpactTarget::particle_wall;
  const Material& other = wall ? setup.wall : setup.particle;
  plan.mass_kg = sphere_mass(setup.particle, setup.radius_m);
  plan.r_eff_m = wall ? setup.radius_m : 0.5 * setup.radius_m;
  plan.m_eff_kg = wall ? plan.mass_kg : 0.5 * plan.mass_kg;
  plan.e_eff_pa = effective_youngs_modulus(setup.particle.youngs_modulus_pa, setup.particle.poisson_ratio,
                                           other.youngs_modulus_pa, other.poisson_ratio);
  plan.g_eff_pa = effective_shear_modulus(setup.particle.youngs_modulus_pa, setup.particle.poisson_ratio,
                                          other.youngs_modulus_pa, other.poisson_ratio);
  const double angle = setup.angle_deg * std::numbers::pi / 180.0;
  plan.normal_speed_m_s = setup.speed_m_s * std::cos(angle);
  plan.tangential_speed_m_s = setup.speed_m_s * std::sin(angle);
  plan.hertz_contact_duration_s =
      hertz_contact_duration(plan.m_eff_kg, plan.r_eff_m, plan.e_eff_pa, plan.normal_speed_m_s);
  plan.time_step_s = plan.hertz_contact_duration_s / setup.steps_per_contact;
  // Start just apart: a gap of 2 % of the radius or a quarter contact duration of approach, whichever is shorter.
  plan.touch_time_s = std::min(0.02 * setup.radius_m / plan.normal_speed_m_s, 0.25 * plan.hertz_contact_duration_s);
  const bool cohesive = setup.model.normal == NormalLaw::jkr && setup.properties.surface_energy_j_m2 > 0.0;
  const double window = setup.window_contact_times > 0.0 ? setup.window_contact_times : (cohesive ? 40.0 : 4.0);
  plan.steps = static_cast<std::size_t>(
      std::ceil((plan.touch_time_s + window * plan.hertz_contact_duration_s) / plan.time_step_s));

  const double r = setup.radius_m;
  if (wall) {
    // The plane z = 0; the sphere comes down at the angle, tangential motion along +x.
    plan.normal = {0.0, 0.0, 1.0};
    plan.tangent = {1.0, 0.0, 0.0};
    plan.velocity_a_m_s = plan.tangent * plan.tangential_speed_m_s - plan.normal * plan.normal_speed_m_s;
    plan.position_a_m = Vec3{0.0, 0.0, r} - plan.velocity_a_m_s * plan.touch_time_s;
  } else {
    // a on the −x side moving +x, b on the +x side; the normal from b to a is −x at the touch, the relative
    // velocity u = v_a − v_b = V(cos θ x̂ + sin θ ŷ), shared equally (centre of mass at rest).
    plan.normal = {-1.0, 0.0, 0.0};
    plan.tangent = {0.0, 1.0, 0.0};
    const Vec3 u = Vec3{plan.normal_speed_m_s, plan.tangential_speed_m_s, 0.0};
    plan.velocity_a_m_s = u * 0.5;
    plan.velocity_b_m_s = u * -0.5;
    plan.position_a_m = Vec3{-r, 0.0, 0.0} - plan.velocity_a_m_s * plan.touch_time_s;
    plan.position_b_m = Vec3{r, 0.0, 0.0} - plan.velocity_b_m_s * plan.touch_time_s;
  }
  return plan;
}

ImpactOutcome impact_outcome(const ImpactSetup& setup, const ImpactPlan& plan,
                             const std::vector<ImpactSample>& samples) {
  ImpactOutcome out;
  const Vec3& n = plan.normal;
  std::size_t contact_steps = 0;
  bool separated = false;
  bool in_contact = false;
  for (const ImpactSample& s : samples) {
    out.max_overlap_m = std::max(out.max_overlap_m, overlap_of(setup, s));
    in_contact = norm2(s.force_a_n) > 0.0;  // no gravity: any force on a is the contact's
    if (!in_contact) {
      if (out.touched) separated = true;
      continue;
    }
    if (!separated) ++contact_steps;
    out.touched = true;
    const double f_n = dot(s.force_a_n, n);
    out.max_force_n = std::max(out.max_force_n, f_n);
    out.max_tensile_force_n = std::max(out.max_tensile_force_n, -f_n);
  }
  out.stuck = out.touched && in_contact;
  if (samples.empty() || !out.touched || out.stuck) {
    out.restitution_normal = out.restitution_tangential = out.contact_duration_s = nan;
    if (!samples.empty()) out.rebound_spin_rad_s = norm(samples.back().angular_velocity_a_rad_s);
    return out;
  }
  const ImpactSample& last = samples.back();
  const Vec3 u_before = plan.velocity_a_m_s - plan.velocity_b_m_s;
  const Vec3 u_after =
      last.velocity_a_m_s - (setup.target == ImpactTarget::particle_wall ? Vec3{} : last.velocity_b_m_s);
  out.restitution_normal = -dot(u_after, n) / dot(u_before, n);
  const double slip_before =
      dot(contact_point_velocity(setup, n, plan.velocity_a_m_s, {}, plan.velocity_b_m_s, {}), plan.tangent);
  const double slip_after = dot(contact_point_velocity(setup, n, last.velocity_a_m_s, last.angular_velocity_a_rad_s,
                                                       last.velocity_b_m_s, last.angular_velocity_b_rad_s),
                                plan.tangent);
  out.restitution_tangential = slip_before > 0.0 ? slip_after / slip_before : nan;
  out.contact_duration_s = static_cast<double>(contact_steps) * plan.time_step_s;
  out.rebound_spin_rad_s = norm(last.angular_velocity_a_rad_s);
  return out;
}

std::vector<ImpactSample> run_impact_samples(const ImpactSetup& setup, const ImpactPlan& plan) {
  const bool wall = setup.target == ImpactTarget::particle_wall;
  const double total_time = static_cast<double>(plan.steps) * plan.time_step_s;
  const double reach = 4.0 * setup.radius_m + 1.5 * setup.speed_m_s * total_time;
  SimulationSettings settings;
  settings.box = Box{{-reach, -reach, wall ? -setup.radius_m : -reach}, {reach, reach, reach}, {false, false, false}};
  settings.gravity_m_s2 = {0.0, 0.0, 0.0};
  settings.time_step_s = plan.time_step_s;
  settings.model = setup.model;
  Simulation sim(settings);
  const int particle = sim.add_material(setup.particle);
  if (wall) {
    const int wall_material = sim.add_material(setup.wall);
    sim.set_interaction(particle, particle, setup.properties);
    sim.set_interaction(particle, wall_material, setup.properties);
    sim.add_wall(std::make_unique<PlaneWall>(Vec3{0.0, 0.0, 0.0}, plan.normal, wall_material));
    sim.add_particle(plan.position_a_m, plan.velocity_a_m_s, setup.radius_m, particle);
  } else {
    sim.set_interaction(particle, particle, setup.properties);
    sim.add_particle(plan.position_a_m, plan.velocity_a_m_s, setup.radius_m, particle);
    sim.add_particle(plan.position_b_m, plan.velocity_b_m_s, setup.radius_m, particle);
  }
  sim.initialize();
  std::vector<ImpactSample> samples;
  samples.reserve(plan.steps);
  for (std::size_t k = 0; k < plan.steps; ++k) {
    sim.step();
    const ParticleArrays& p = sim.particles();
    const std::size_t a = p.id[0] == 0 ? 0 : 1;  // storage may be sorted; ids are 0 (a) and 1 (b)
    ImpactSample s;
    s.time_s = sim.time_s();
    s.position_a_m = p.position_m[a];
    s.velocity_a_m_s = p.velocity_m_s[a];
    s.angular_velocity_a_rad_s = p.angular_velocity_rad_s[a];
    s.force_a_n = p.force_n[a];
    if (!wall) {
      const std::size_t b = 1 - a;
      s.position_b_m = p.position_m[b];
      s.velocity_b_m_s = p.velocity_m_s[b];
      s.angular_velocity_b_rad_s = p.angular_velocity_rad_s[b];
    }
    samples.push_back(s);
  }
  return samples;
}

ImpactOutcome run_impact(const ImpactSetup& setup) {
  const ImpactPlan plan = plan_impact(setup);
  return impact_outcome(setup, plan, run_impact_samples(setup, plan));
}

double hertz_max_overlap(double m_eff_kg, double r_eff_m, double e_eff_pa, double normal_speed_m_s) {
  // Energy balance ½m*v² = (8/15)E*√R* δ_max^{5/2} (Johnson 1985 eq. 11.23).
  return std::pow(15.0 * m_eff_kg * normal_speed_m_s * normal_speed_m_s / (16.0 * e_eff_pa * std::sqrt(r_eff_m)), 0.4);
}

double hertz_max_force(double m_eff_kg, double r_eff_m, double e_eff_pa, double normal_speed_m_s) {
  const double d = hertz_max_overlap(m_eff_kg, r_eff_m, e_eff_pa, normal_speed_m_s);
  return 4.0 / 3.0 * e_eff_pa * std::sqrt(r_eff_m) * d * std::sqrt(d);
}

double jkr_impact_energy_loss(JkrBreakOff rule, double r_eff_m, double e_eff_pa, double gamma_j_m2) {
  // With x = √a (JKR 1971): F = K x⁶/R − A x³ (K = 4E*/3, A = 4√(πγE*)) and δ = x⁴/R − c x (c = √(4πγ/E*)),
  // so F dδ = (K x⁶/R − A x³)(4x³/R − c) dx, whose antiderivative is a polynomial.
  const double R = r_eff_m;
  const double K = 4.0 / 3.0 * e_eff_pa;
  const double A = 4.0 * std::sqrt(std::numbers::pi * gamma_j_m2 * e_eff_pa);
  const double c = std::sqrt(4.0 * std::numbers::pi * gamma_j_m2 / e_eff_pa);
  const auto antiderivative = [&](double x) {
    const double x4 = x * x * x * x, x7 = x4 * x * x * x, x10 = x7 * x * x * x;
    return 0.4 * K / (R * R) * x10 - (K * c + 4.0 * A) / (7.0 * R) * x7 + 0.25 * A * c * x4;
  };
  double a_break = 0.0;
  switch (rule) {
    case JkrBreakOff::load_controlled:
      a_break = jkr_force_minimum_radius(R, e_eff_pa, gamma_j_m2);
      break;
    case JkrBreakOff::displacement_controlled:
      a_break = jkr_turning_point_radius(R, e_eff_pa, gamma_j_m2);
      break;
    case JkrBreakOff::edem:  // EDEM's a_c lies below the turning point: the contact breaks on the stable branch
      a_break =
          contact_radius_from_overlap(jkr_break_off_overlap(rule, R, e_eff_pa, gamma_j_m2), R, e_eff_pa, gamma_j_m2);
      break;
  }
  const double a_touch = std::cbrt(c * c * R * R);  // δ = 0: a^{3/2} = cR*
  return -(antiderivative(std::sqrt(a_touch)) - antiderivative(std::sqrt(a_break)));
}

double jkr_sticking_speed(JkrBreakOff rule, double m_eff_kg, double r_eff_m, double e_eff_pa, double gamma_j_m2) {
  return std::sqrt(2.0 * jkr_impact_energy_loss(rule, r_eff_m, e_eff_pa, gamma_j_m2) / m_eff_kg);
}

}  // namespace auger::dem
