#pragma once
// Hertz–Mindlin contacts evaluated several pairs at once (SIMD over pairs), for the force pass of simulation.cpp
// (an engine detail, public so that tests call it). The arithmetic is evaluate_contact's (contact_model.hpp) for
// the slots it covers, operation for operation and in the same order, without fused multiply–adds: every lane
// gives the bits the scalar path gives (tests/dem/test_pair_batch.cpp compares them), whatever instruction set
// runs it.
#include <cstddef>
#include <cstdint>

#include "auger/dem/contact_model.hpp"
#include "auger/dem/vec3.hpp"

namespace auger::dem::detail {

/// Constants of a Hertz normal law with the `mindlin` tangential slot and no rolling (one PairModel).
struct HertzMindlinConstants {
  double four_thirds_e_eff_pa = 0.0;   ///< (4/3)·E*, the Hertz force (4/3)E*·a·δ
  double two_e_eff_pa = 0.0;           ///< 2E*, the normal stiffness 2E*a
  double eight_g_eff_pa = 0.0;         ///< 8G*, the tangential stiffness 8G*a
  double damping_prefactor = 0.0;      ///< PairModel::damping_prefactor
  double tangential_damping_factor = 0.0;
  double friction = 0.0;               ///< μ_s
  double dt_s = 0.0;                   ///< spring increment time (0 when re-evaluating the same instant)
};

/// True when `model` is one that evaluate_hertz_mindlin_batch evaluates exactly as evaluate_contact does.
bool batch_covers(const PairModel& model) noexcept;
HertzMindlinConstants hertz_mindlin_constants(const PairModel& model, double dt_s) noexcept;

/// Structure-of-arrays input and output of up to kLanes pairs. The caller fills the inputs of lanes [0, count):
/// separation d = x_i − x_j (minimum image) and its square, radii, masses, v_i − v_j, ω_i, ω_j and the stored
/// tangential spring. The kernel writes, per lane, whether the pair touches (overlap > 0, or NaN), the force
/// on i, the torques on i and j and the updated spring (meaningful only where `touching` is nonzero).
struct PairBatch {
  static constexpr std::size_t kLanes = 64;
  alignas(64) double dx[kLanes], dy[kLanes], dz[kLanes], dist2[kLanes];
  alignas(64) double radius_i[kLanes], radius_j[kLanes], mass_i[kLanes], mass_j[kLanes];
  alignas(64) double dvx[kLanes], dvy[kLanes], dvz[kLanes];
  alignas(64) double wix[kLanes], wiy[kLanes], wiz[kLanes], wjx[kLanes], wjy[kLanes], wjz[kLanes];
  alignas(64) double spring_x[kLanes], spring_y[kLanes], spring_z[kLanes];
  alignas(64) double fx[kLanes], fy[kLanes], fz[kLanes];
  alignas(64) double tix[kLanes], tiy[kLanes], tiz[kLanes], tjx[kLanes], tjy[kLanes], tjz[kLanes];
  alignas(64) std::int64_t touching[kLanes];
};

/// Evaluates lanes [0, count) of `batch` (count <= PairBatch::kLanes). Runs the widest instruction set the
/// processor has among those it was built for (x86-64: AVX2 or the baseline); the results do not depend on it.
void evaluate_hertz_mindlin_batch(const HertzMindlinConstants& constants, PairBatch& batch, std::size_t count) noexcept;

}  // namespace auger::dem::detail
