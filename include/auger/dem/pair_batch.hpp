#pragma once
// Hertz–Mindlin and JKR–Mindlin contacts evaluated several pairs at once (SIMD over pairs), for the force pass
// of simulation.cpp
// (an engine detail, public so that tests call it). The arithmetic is evaluate_contact's (contact_model.hpp) for
// the slots it covers, operation for operation and in the same order, without fused multiply–adds: every lane
// gives the bits the scalar path gives (tests/dem/test_pair_batch.cpp compares them), whatever instruction set
// runs it.
#include <cstddef>
#include <cstdint>

#include "auger/dem/contact/kernels.hpp"
#include "auger/dem/contact_model.hpp"
#include "auger/dem/vec3.hpp"

namespace auger::dem::detail {

/// Constants of one PairModel with the `mindlin` tangential slot and no rolling, Hertz or JKR normal law.
struct BatchConstants {
  double four_thirds_e_eff_pa = 0.0;  ///< (4/3)·E*: Hertz (4/3)E*·a·δ, JKR repulsive part (4/3)E*·a³/R*
  double two_e_eff_pa = 0.0;          ///< 2E*, the normal stiffness 2E*a
  double eight_g_eff_pa = 0.0;        ///< 8G*, the tangential stiffness 8G*a
  double damping_prefactor = 0.0;     ///< PairModel::damping_prefactor
  double tangential_damping_factor = 0.0;
  double friction = 0.0;  ///< μ_s
  double dt_s = 0.0;      ///< spring increment time (0 when re-evaluating the same instant)
  // JKR only (PairModel's constants of the same names).
  double jkr_c = 0.0, jkr_turn_coefficient = 0.0, jkr_adhesion_coefficient = 0.0, break_off_coefficient = 0.0;
  double cap_offset_per_radius = 0.0;
  bool thornton_cap = true;  ///< FrictionCap::thornton_offset (else repulsive_part)
};

/// The law a batch kernel evaluates for `model`, or none when evaluate_hertz_mindlin_batch and
/// evaluate_jkr_mindlin_batch do not cover it exactly (another tangential slot, rolling resistance).
enum class BatchLaw { none, hertz_mindlin, jkr_mindlin };
BatchLaw batch_law(const PairModel& model) noexcept;
BatchConstants batch_constants(const PairModel& model, double dt_s) noexcept;

/// What a lane's pair does after the evaluation (the contact kernels' states).
using LaneState = contact::ContactState;
inline constexpr LaneState lane_untouched = contact::state_untouched;  ///< no force, history as it was
inline constexpr LaneState lane_separated = contact::state_separated;  ///< no force, history reset
inline constexpr LaneState lane_contact = contact::state_contact;      ///< force; the history gets the new state

/// Structure-of-arrays input and output of up to kLanes pairs. The caller fills the inputs of lanes [0, count):
/// separation d = x_i − x_j (minimum image) and its square, radii, masses, v_i − v_j, ω_i, ω_j and the stored
/// tangential spring; for JKR also the history's touching flag and contact radius and R*^{1/3}. The kernel
/// writes, per lane, the LaneState, the force on i, the torques on i and j, the updated spring and (JKR) the
/// contact radius (meaningful only where the state is lane_contact).
struct PairBatch {
  static constexpr std::size_t kLanes = 64;
  alignas(64) double dx[kLanes], dy[kLanes], dz[kLanes], dist2[kLanes];
  alignas(64) double radius_i[kLanes], radius_j[kLanes], mass_i[kLanes], mass_j[kLanes];
  alignas(64) double dvx[kLanes], dvy[kLanes], dvz[kLanes];
  alignas(64) double wix[kLanes], wiy[kLanes], wiz[kLanes], wjx[kLanes], wjy[kLanes], wjz[kLanes];
  alignas(64) double spring_x[kLanes], spring_y[kLanes], spring_z[kLanes];
  alignas(64) double fx[kLanes], fy[kLanes], fz[kLanes];
  alignas(64) double tix[kLanes], tiy[kLanes], tiz[kLanes], tjx[kLanes], tjy[kLanes], tjz[kLanes];
  alignas(64) double contact_radius[kLanes], cbrt_r_eff[kLanes];
  alignas(64) std::int64_t history_touching[kLanes];
  alignas(64) std::int64_t state[kLanes];
  // JKR scratch of the Newton iterations on √a.
  alignas(64) double overlap[kLanes], r_eff[kLanes], inverse_r_eff[kLanes], sqrt_radius[kLanes], sqrt_turn[kLanes];
  alignas(64) std::int64_t solving[kLanes];
};

/// Evaluates the Hertz–Mindlin lanes [0, count) of `batch` (count <= PairBatch::kLanes). Runs the widest instruction
/// set the processor has among those it was built for (x86-64: AVX2 or the baseline); the results do not depend on it.
void evaluate_hertz_mindlin_batch(const BatchConstants& constants, PairBatch& batch, std::size_t count) noexcept;
/// The same for JKR–Mindlin (evaluate_contact's cohesive branch, its Newton solve lane by lane).
void evaluate_jkr_mindlin_batch(const BatchConstants& constants, PairBatch& batch, std::size_t count) noexcept;

/// For tests: `true` makes the kernels run their baseline variant even where the processor has a wider one.
/// Returns whether a wider variant exists here (so that a test knows whether it compared two variants).
bool use_baseline_batch_kernels(bool baseline) noexcept;

}  // namespace auger::dem::detail
