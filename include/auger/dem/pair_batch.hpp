#pragma once
// Hertz– and JKR–Mindlin contacts with rolling resistance (none, constant torque, EPSD) evaluated several pairs
// at once (SIMD over pairs), for the force pass of simulation.cpp (an engine detail, public so that tests call
// it). The lanes compose the contact kernels of contact/kernels.hpp as evaluate_contact (contact_model.hpp) does
// for the slots they cover, in the same order and without fused multiply–adds: every lane gives the bits the
// scalar path gives (tests/dem/test_pair_batch.cpp compares them), whatever instruction set runs it.
#include <cstddef>
#include <cstdint>

#include "auger/dem/contact/kernels.hpp"
#include "auger/dem/contact_model.hpp"
#include "auger/dem/vec3.hpp"

namespace auger::dem::detail {

/// The laws a batch kernel evaluates for a model, or none when the batch does not cover it exactly (another
/// tangential slot than `mindlin`, own-spin rolling).
enum class BatchLaw { none, hertz_mindlin, jkr_mindlin };
/// Rolling resistance of a batch (RollingLaw::none, constant_torque or epsd).
enum class BatchRolling { none, constant_torque, epsd };

/// Constants of one PairModel that a batch kernel reads.
struct BatchConstants {
  BatchLaw law = BatchLaw::none;
  BatchRolling rolling = BatchRolling::none;
  double four_thirds_e_eff_pa = 0.0;  ///< PairModel::four_thirds_e_eff_pa
  double two_e_eff_pa = 0.0;          ///< PairModel::two_e_eff_pa
  double eight_g_eff_pa = 0.0;        ///< PairModel::eight_g_eff_pa
  double damping_prefactor = 0.0;     ///< PairModel::damping_prefactor
  double tangential_damping_factor = 0.0;
  double friction = 0.0;  ///< μ_s
  double dt_s = 0.0;      ///< spring increment time (0 when re-evaluating the same instant)
  // JKR only (PairModel's constants of the same names).
  double jkr_c = 0.0, jkr_turn_coefficient = 0.0, jkr_adhesion_coefficient = 0.0, break_off_coefficient = 0.0;
  double cap_offset_per_radius = 0.0;
  bool thornton_cap = true;  ///< FrictionCap::thornton_offset (else repulsive_part)
  // Rolling resistance.
  double rolling_friction = 0.0;       ///< μ_r
  double rolling_damping_ratio = 0.0;  ///< EPSD η_r
  /// Hertz lanes form R* and m* as the scalar loop of a cohesive pass does (one division shared with 1/R*), so
  /// that a non-cohesive model among cohesive ones gives the scalar bits too. Set by the force pass.
  bool cohesive_kinematics = false;
};

BatchLaw batch_law(const PairModel& model) noexcept;
BatchConstants batch_constants(const PairModel& model, double dt_s) noexcept;

/// What a lane's pair does after the evaluation (the contact kernels' states).
using LaneState = contact::ContactState;
inline constexpr LaneState lane_untouched = contact::state_untouched;  ///< no force, history as it was
inline constexpr LaneState lane_separated = contact::state_separated;  ///< no force, history reset
inline constexpr LaneState lane_contact = contact::state_contact;      ///< force; the history gets the new state

/// Structure-of-arrays input and output of up to kLanes pairs. The caller fills the inputs of the lanes it
/// evaluates: separation d = x_i − x_j (minimum image) and its square, radii, masses, v_i − v_j, ω_i, ω_j and
/// the stored tangential spring; for JKR also the history's touching flag and contact radius and R*^{1/3}; for
/// EPSD the rolling spring torque and the rolling inertia I_r (1/I_r = Σ 1/(I_k + m_k r_k²)). The kernel writes,
/// per lane, the LaneState, the force on i, the torques on i and j (lever and rolling), the updated spring,
/// (JKR) the contact radius and (EPSD) the rolling spring (meaningful only where the state is lane_contact).
struct PairBatch {
  static constexpr std::size_t kLanes = 64;
  alignas(64) double dx[kLanes], dy[kLanes], dz[kLanes], dist2[kLanes];
  alignas(64) double radius_i[kLanes], radius_j[kLanes], mass_i[kLanes], mass_j[kLanes];
  alignas(64) double dvx[kLanes], dvy[kLanes], dvz[kLanes];
  alignas(64) double wix[kLanes], wiy[kLanes], wiz[kLanes], wjx[kLanes], wjy[kLanes], wjz[kLanes];
  alignas(64) double spring_x[kLanes], spring_y[kLanes], spring_z[kLanes];
  alignas(64) double rolling_x[kLanes], rolling_y[kLanes], rolling_z[kLanes], rolling_inertia[kLanes];
  alignas(64) double fx[kLanes], fy[kLanes], fz[kLanes];
  alignas(64) double tix[kLanes], tiy[kLanes], tiz[kLanes], tjx[kLanes], tjy[kLanes], tjz[kLanes];
  alignas(64) double contact_radius[kLanes], cbrt_r_eff[kLanes];
  alignas(64) std::int64_t history_touching[kLanes];
  alignas(64) std::int64_t state[kLanes];
  // JKR scratch of the Newton iterations on √a.
  alignas(64) double overlap[kLanes], r_eff[kLanes], inverse_r_eff[kLanes], sqrt_radius[kLanes], sqrt_turn[kLanes];
  alignas(64) std::int64_t solving[kLanes];
};

/// Evaluates lanes [begin, end) of `batch` (end <= PairBatch::kLanes) with the laws of `constants` (law not
/// none). Runs the widest instruction set the processor has among those it was built for (x86-64: AVX2 or the
/// baseline); the results do not depend on it.
void evaluate_pair_batch(const BatchConstants& constants, PairBatch& batch, std::size_t begin,
                         std::size_t end) noexcept;

/// For tests: `true` makes the kernels run their baseline variant even where the processor has a wider one.
/// Returns whether a wider variant exists here (so that a test knows whether it compared two variants).
bool use_baseline_batch_kernels(bool baseline) noexcept;

}  // namespace auger::dem::detail
