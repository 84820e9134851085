#pragma once
// One sphere against a sphere or a flat wall: the single-contact experiment that calibrates contact parameters and
// compares engines. The set-up (plan_impact) and the reading of a trajectory into the outcome (impact_outcome) do
// not depend on the engine, so auger's own engine (run_impact) and any other engine that reports the same
// per-step samples give outcomes defined the same way. Closed forms to check the outcome against: Hertz maximum
// overlap and force (Johnson, Contact Mechanics, 1985, §11.4) and the JKR sticking speed from the energy of the
// hysteresis loop (Thornton & Ning, Powder Technol. 99 (1998) 154). SI units. See docs/lammps.md.
#include <cstddef>
#include <string_view>
#include <vector>

#include "auger/dem/contact_laws.hpp"
#include "auger/dem/contact_model.hpp"
#include "auger/dem/vec3.hpp"

namespace auger::dem {

/// What the moving sphere hits.
enum class ImpactTarget {
  particle_particle,  ///< an equal sphere of the same material (both move, centre of mass at rest)
  particle_wall,      ///< the plane z = 0 (normal +z) of the wall material
};
/// "particle-particle" / "particle-wall".
std::string_view impact_target_name(ImpactTarget target) noexcept;
/// The target called `name`; InputError naming `where` otherwise.
ImpactTarget impact_target_from_name(std::string_view name, std::string_view where);

struct ImpactSetup {
  ImpactTarget target = ImpactTarget::particle_particle;
  Material particle;                 ///< both spheres of a pair
  Material wall;                     ///< the plane (particle_wall)
  InteractionProperties properties;  ///< of the contact simulated (particle–particle or particle–wall)
  ContactModelChoice model;
  double radius_m = 0.0;   ///< of each sphere
  double speed_m_s = 0.0;  ///< relative speed before the contact (> 0)
  double angle_deg = 0.0;  ///< between the relative velocity and the contact normal, [0, 90)
  /// Time step = Hertz contact duration at the normal speed / this (>= 20).
  double steps_per_contact = 1000.0;
  /// Simulated time after the touch, in Hertz contact durations (> 1); 0: 4 without cohesion, 40 with (a JKR
  /// contact lasts longer and a rebound just above the sticking speed is slow).
  double window_contact_times = 0.0;
};

/// The derived quantities and the initial state of an impact (the same for every engine).
struct ImpactPlan {
  double r_eff_m = 0.0, m_eff_kg = 0.0, e_eff_pa = 0.0, g_eff_pa = 0.0;
  double mass_kg = 0.0;  ///< of one sphere
  double normal_speed_m_s = 0.0, tangential_speed_m_s = 0.0;
  double hertz_contact_duration_s = 0.0;  ///< at the normal speed, no cohesion, no damping
  double time_step_s = 0.0;
  std::size_t steps = 0;
  double touch_time_s = 0.0;  ///< when the surfaces meet (the approach starts at a small gap)
  /// Unit normal from the target to the moving sphere at the touch and the unit tangential direction of the
  /// incoming relative velocity (pair: −x and +y, the pair on the x axis at the touch; wall: +z and +x).
  Vec3 normal, tangent;
  Vec3 position_a_m, velocity_a_m_s;  ///< the moving sphere ("a", id 0) at t = 0
  Vec3 position_b_m, velocity_b_m_s;  ///< the other sphere of a pair (id 1) at t = 0; unused for the wall
};
/// Validates the setup (InputError naming the field and value) and plans it.
ImpactPlan plan_impact(const ImpactSetup& setup);

/// State after one step: sphere a (and b of a pair) and the total force on a (no gravity: the contact force).
struct ImpactSample {
  double time_s = 0.0;
  Vec3 position_a_m, velocity_a_m_s, angular_velocity_a_rad_s, force_a_n;
  Vec3 position_b_m, velocity_b_m_s, angular_velocity_b_rad_s;
};

struct ImpactOutcome {
  bool touched = false;
  /// A contact still held at the end of the window (JKR capture).
  bool stuck = false;
  /// −(u·n) after / before, u the relative velocity of the centres (NaN when stuck).
  double restitution_normal = 0.0;
  /// Tangential velocity of the contact points (rotation included) along the incoming direction, after over
  /// before (1: no tangential loss, < 0: reversed); NaN for a normal impact or when stuck.
  double restitution_tangential = 0.0;
  double contact_duration_s = 0.0;   ///< steps with a non-zero contact force × time step (NaN when stuck)
  double max_overlap_m = 0.0;        ///< largest geometric overlap of the surfaces
  double max_force_n = 0.0;          ///< largest repulsive normal force
  double max_tensile_force_n = 0.0;  ///< largest attractive normal force (JKR pull-off), >= 0
  double rebound_spin_rad_s = 0.0;   ///< |ω| of the moving sphere at the end
};
/// Reads the samples of every step (in order, one per time step) into the outcome.
ImpactOutcome impact_outcome(const ImpactSetup& setup, const ImpactPlan& plan,
                             const std::vector<ImpactSample>& samples);

/// The impact on auger's own engine (Simulation: the DEM's neighbour list, contact kernels and integrator).
std::vector<ImpactSample> run_impact_samples(const ImpactSetup& setup, const ImpactPlan& plan);
ImpactOutcome run_impact(const ImpactSetup& setup);

// Closed forms (no cohesion unless stated).

/// Largest Hertz overlap of an undamped impact at normal speed v: δ_max = (15 m* v²/(16 E* √R*))^{2/5} (Johnson
/// 1985 eq. 11.23); small overlaps (δ ≪ R*), no cohesion, no damping.  [m]
double hertz_max_overlap(double m_eff_kg, double r_eff_m, double e_eff_pa, double normal_speed_m_s);
/// Largest Hertz force (4/3)E*√R* δ_max^{3/2}, same range.  [N]
double hertz_max_force(double m_eff_kg, double r_eff_m, double e_eff_pa, double normal_speed_m_s);
/// Energy an undamped JKR contact loses in one impact: the attractive work −∫F dδ along the stable branch from
/// the break-off radius of `rule` to the touch (δ = 0), in closed form (the integrand is a polynomial in √a;
/// Thornton & Ning 1998 §2).  [J]
double jkr_impact_energy_loss(JkrBreakOff rule, double r_eff_m, double e_eff_pa, double gamma_j_m2);
/// Normal speed below which an undamped JKR impact sticks: √(2W/m*).  [m/s]
double jkr_sticking_speed(JkrBreakOff rule, double m_eff_kg, double r_eff_m, double e_eff_pa, double gamma_j_m2);

}  // namespace auger::dem
