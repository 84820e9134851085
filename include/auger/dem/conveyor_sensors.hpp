#pragma once
// Measurements of a conveyor run: plane-crossing counter per direction (optionally restricted to an annulus, e.g.
// the clearance between flight tip and tube), holdup per pitch, mass-weighted mean axial velocity, axial torque
// of a wall, and the mass ledger (inserted = in system + discharged).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "auger/dem/particles.hpp"
#include "auger/dem/simulation.hpp"

namespace auger::dem {

/// Counts the particles crossing a plane between successive updates, per direction. Particles are tracked by
/// persistent id; `active_by_id` (optional, indexed by id, 1 = counted) excludes parked or removed particles.
/// With `period_m` > 0 the domain is periodic along the normal with that period and every periodic image of
/// the plane counts. With an annulus (r_max > 0) only crossings whose midpoint lies at a distance in
/// [r_min, r_max] from the annulus axis count.
struct CrossingAnnulus {
  Vec3 axis_point;
  Vec3 axis{1.0, 0.0, 0.0};
  double r_min_m = 0.0;
  double r_max_m = 0.0;  ///< 0: no annulus filter
};

class CrossingCounter {
 public:
  using Annulus = CrossingAnnulus;
  CrossingCounter(const Vec3& point, const Vec3& normal, double period_m = 0.0, const Annulus& annulus = Annulus());
  void update(const ParticleArrays& particles, const std::vector<unsigned char>* active_by_id = nullptr);
  /// The particle's next position starts a new track (it was teleported: parked, recycled, inserted).
  void forget(std::uint32_t id);
  std::int64_t forward_count() const noexcept { return forward_count_; }
  std::int64_t backward_count() const noexcept { return backward_count_; }
  double forward_mass_kg() const noexcept { return forward_mass_; }
  double backward_mass_kg() const noexcept { return backward_mass_; }
  /// Forward and backward mass since the previous call (a time window) [kg].
  struct Window {
    double forward_kg = 0.0;
    double backward_kg = 0.0;
  };
  Window take_window();

  /// Everything the counter remembers (for a restart): tracks by id, totals, the open window.
  struct State {
    std::vector<Vec3> last;
    std::vector<unsigned char> tracked;
    std::int64_t forward_count = 0, backward_count = 0;
    double forward_mass = 0.0, backward_mass = 0.0, window_forward = 0.0, window_backward = 0.0;
  };
  State state() const;
  void restore(const State& s);

 private:
  Vec3 point_, normal_;
  double period_;
  Annulus annulus_;
  std::vector<Vec3> last_;
  std::vector<unsigned char> tracked_;
  std::int64_t forward_count_ = 0, backward_count_ = 0;
  double forward_mass_ = 0.0, backward_mass_ = 0.0;
  double window_forward_ = 0.0, window_backward_ = 0.0;
};

/// Mass of the active particles in consecutive axial bins [start + k·width, start + (k+1)·width), k < bins,
/// along the unit `axis` from `origin` (by centre position) [kg].
std::vector<double> axial_holdup_kg(const ParticleArrays& particles, const Vec3& origin, const Vec3& axis,
                                    double start_m, double width_m, std::size_t bins,
                                    const std::vector<unsigned char>* active_by_id = nullptr);

/// Mass-weighted mean velocity along `axis` of the active particles whose axial position lies in [lo, hi]:
/// Σ m v·a / Σ m [m/s]; 0 when there are none.
double mass_weighted_axial_velocity(const ParticleArrays& particles, const Vec3& origin, const Vec3& axis,
                                    double lo_m, double hi_m,
                                    const std::vector<unsigned char>* active_by_id = nullptr);

/// Torque about the axis through `axis_point` (unit `axis`) that the particles exert on a wall [N m]:
/// (τ_O − p × F)·axis.
double axial_torque_nm(const WallLoad& load, const Vec3& axis_point, const Vec3& axis);

/// Mass bookkeeping of an open system. Counts are exact; masses are sums of the same per-particle masses, so the
/// balance holds to round-off (checked at relative 1e-12).
class MassLedger {
 public:
  void record_insert(double mass_kg) noexcept { ++inserted_count_; inserted_mass_ += mass_kg; }
  void record_discharge(double mass_kg) noexcept { ++discharged_count_; discharged_mass_ += mass_kg; }
  std::int64_t inserted_count() const noexcept { return inserted_count_; }
  std::int64_t discharged_count() const noexcept { return discharged_count_; }
  double inserted_mass_kg() const noexcept { return inserted_mass_; }
  double discharged_mass_kg() const noexcept { return discharged_mass_; }
  /// Throws ModelError naming the time when inserted ≠ in system + discharged (count exactly, mass to 1e-12).
  void check(std::int64_t in_system_count, double in_system_mass_kg, double time_s) const;
  std::size_t checks() const noexcept { return checks_; }
  /// Restores the counters of a restart (counts, masses, number of checks so far).
  void restore(std::int64_t inserted_count, std::int64_t discharged_count, double inserted_mass_kg,
               double discharged_mass_kg, std::size_t checks) noexcept {
    inserted_count_ = inserted_count;
    discharged_count_ = discharged_count;
    inserted_mass_ = inserted_mass_kg;
    discharged_mass_ = discharged_mass_kg;
    checks_ = checks;
  }

 private:
  std::int64_t inserted_count_ = 0, discharged_count_ = 0;
  double inserted_mass_ = 0.0, discharged_mass_ = 0.0;
  mutable std::size_t checks_ = 0;
};

}  // namespace auger::dem
