#pragma once
// The map from auger's contact model of one material pair to the coefficients of LAMMPS's `pair_style granular`
// and `fix wall/gran granular` (LAMMPS 20220106 as Debian 12 ships it, package GRANULAR). Every coefficient is
// chosen so that LAMMPS evaluates auger's law; what LAMMPS cannot represent is refused with an InputError that
// says why; the differences that remain (auger's EPSD rolling spring as LAMMPS's constant SDS spring, LAMMPS's
// tangential sliding reset with damping) are stated in `notes`. The table and the measured agreement are in
// docs/lammps.md.
#include <string>
#include <vector>

#include "auger/dem/contact_model.hpp"

namespace auger::lammps {

/// Where the coefficients go: `pair_coeff` (two spheres) or `fix wall/gran` (sphere–wall). LAMMPS derives E*
/// differently for the two: E/(2(1−ν²)) between spheres, E/(2(1−ν)) against a wall (the wall is taken to be
/// of the particle's material, and the 20220106 wall code writes 1−ν; measured, see docs/lammps.md).
enum class GranularSite { pair, wall };

/// One contact of auger as LAMMPS sees it: E*, G*, the pair's coefficients and slot choices.
struct ContactDescription {
  dem::ContactModelChoice model;
  dem::InteractionProperties properties;
  double e_eff_pa = 0.0;               ///< auger's E* of the pair
  double g_eff_pa = 0.0;               ///< auger's G* of the pair
  double poisson_ratio = 0.0;          ///< the particle's ν (LAMMPS's ν argument; only E* and G* matter)
  double r_eff_m = 0.0;                ///< R* of the contact (EPSD → SDS reference stiffness)
  double rolling_inertia_kg_m2 = 0.0;  ///< I_r, 1/I_r = Σ 1/(I_k + m_k r_k²) (EPSD damping)
  /// Contact radius at which the EPSD spring (∝ a) is frozen into SDS's constant stiffness [m]; required with
  /// `epsd` rolling (e.g. the Hertz radius at the impact's maximum overlap).
  double rolling_reference_radius_m = 0.0;
};

/// LAMMPS's coefficients of one granular contact (SI units, as LAMMPS reads them with `units si`).
struct GranularCoefficients {
  // normal: `jkr E damp ν γ` — also for Hertz (γ = 0), because LAMMPS caps friction of a hertz/material contact
  // with the damped normal force |F_ne + F_damp| and of a jkr contact with |F_ne + 2F_c|, and auger caps both
  // with the elastic one (+ 2F_c): jkr with γ = 0 is Hertz with auger's cap.
  double youngs_modulus_pa = 0.0;  ///< E given to LAMMPS so that LAMMPS's E* equals auger's
  double poisson_ratio = 0.0;
  double surface_energy_j_m2 = 0.0;  ///< γ per surface (LAMMPS's pull-off is 3πγR*, as auger's)
  bool tsuji_damping = false;        ///< `damping tsuji` (else `damping velocity` with coefficient 0: none)
  /// The `damp` argument: with tsuji the value whose Tsuji polynomial α(·) equals √5|β(e)|, so that LAMMPS's
  /// α√(m*·(4/3)E*a) is auger's 2√(5/6)|β|√(2E*a·m*); 0 without damping.
  double damping_argument = 0.0;
  // tangential
  bool tangential_history = true;         ///< `mindlin` (else `linear_nohistory 0 0`: no tangential force)
  double tangential_stiffness_pa = 0.0;   ///< k_t = 8G* (LAMMPS's k_t·a = auger's 8G*a)
  double tangential_damping_ratio = 0.0;  ///< x_γt = √(4G*/E*) (η_t = η_n√(8G*a/(2E*a)))
  double friction = 0.0;
  // rolling
  bool rolling = false;                ///< `rolling sds k_r γ_r μ_r`
  double rolling_stiffness_n_m = 0.0;  ///< k_roll: LAMMPS's torque stiffness k_roll·R*² = 2.25·2E*a_ref·μ_r²·R*²
  double rolling_damping_n_s_m = 0.0;  ///< γ_roll: γ_roll·R*² = η_r·2√(I_r k_r)
  double rolling_friction = 0.0;       ///< μ_roll: torque cap μ_r R*·F_cap, as auger's
  std::vector<std::string> notes;      ///< what differs from auger's law (empty when the map is exact)
};

/// Maps one contact; `where` names it in errors (e.g. "case study_flood_slice: particle-wall"). Throws
/// InputError naming the slot, the reason and a fix for what LAMMPS 20220106 cannot represent.
GranularCoefficients map_contact(const ContactDescription& contact, GranularSite site, const std::string& where);

/// The model arguments of `pair_coeff * *` or `fix wall/gran granular` ("jkr … damping … tangential … [rolling …]").
std::string granular_arguments(const GranularCoefficients& c);

/// Tsuji et al.'s polynomial as LAMMPS applies it to the `damp` argument with `damping tsuji`:
/// α(e) = 1.2728 − 4.2783e + 11.087e² − 22.348e³ + 27.467e⁴ − 18.022e⁵ + 4.8218e⁶ (LAMMPS pair_granular docs).
double tsuji_alpha(double argument);
/// The argument in [0, 1] whose α equals `alpha` (bisection; α decreases on [0, 1] from 1.2728 to 3e-4).
/// Returns NaN outside that range.
double tsuji_argument_for_alpha(double alpha);

}  // namespace auger::lammps
