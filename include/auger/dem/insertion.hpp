#pragma once
// Random sequential insertion of non-overlapping spheres (for filling a hopper, a screw pitch or a test box).
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <string>

#include "auger/dem/simulation.hpp"
#include "auger/dem/size_distribution.hpp"

namespace auger::dem {

struct InsertionRequest {
  Vec3 lo;                               ///< centres are drawn uniformly in the box [lo, hi]
  Vec3 hi;
  std::size_t count = 0;                 ///< spheres wanted
  double radius_min_m = 0.0;             ///< radii uniform in [min, max]
  double radius_max_m = 0.0;
  int material = 0;
  Vec3 velocity_m_s;                     ///< initial velocity of every inserted sphere
  std::uint64_t seed = 1;                ///< same seed, same case → same spheres
  std::size_t max_attempts = 0;          ///< total draws before giving up; 0 = 1000 × count
  /// Optional extra test of a candidate (e.g. inside the tube and clear of the screw); true = acceptable.
  std::function<bool(const Vec3& centre, double radius)> accept;
  /// Radii from this distribution instead of uniform in [radius_min_m, radius_max_m] (one draw per attempt).
  std::optional<SizeDistribution> sizes;
  /// Also reject candidates that overlap a wall of the simulation (off by default: existing cases pass their
  /// walls through `accept`, and their seeded fillings must not change).
  bool avoid_walls = false;
};

/// Adds up to `count` spheres that overlap neither each other nor the particles already present (minimum
/// image along periodic axes). Returns how many were inserted (fewer when the region is too full within
/// `max_attempts`). Throws InputError for an empty region or bad radii.
std::size_t insert_random_spheres(Simulation& simulation, const InsertionRequest& request);

/// Region of the particle factory. Inserted spheres lie wholly inside it (centres at least one radius from
/// its boundary).
struct InsertionRegion {
  enum class Shape { box, cylinder };
  Shape shape = Shape::box;
  Vec3 lo, hi;                 ///< box corners [m]
  Vec3 axis_point;             ///< cylinder: point on the axis [m]
  Vec3 axis{0.0, 0.0, 1.0};    ///< cylinder: axis direction (normalised on use)
  double radius_m = 0.0;       ///< cylinder radius [m]
  double axial_min_m = 0.0;    ///< cylinder: axial range measured from axis_point along axis [m]
  double axial_max_m = 0.0;

  static InsertionRegion box(const Vec3& lo, const Vec3& hi);
  static InsertionRegion cylinder(const Vec3& axis_point, const Vec3& axis, double radius_m, double axial_min_m,
                                  double axial_max_m);
  std::string describe() const;
};

/// A particle factory that inserts at a rate: particles per second or kilograms per second.
struct RateInsertionSettings {
  InsertionRegion region;
  SizeDistribution sizes = SizeDistribution::monodisperse(1e-3);
  double particles_per_s = 0.0;   ///< give exactly one of the two rates (> 0)
  double mass_kg_per_s = 0.0;
  /// Density of `material` [kg/m³], required with a mass rate (the simulation does not expose its materials);
  /// checked against the mass of the first inserted particle.
  double density_kg_m3 = 0.0;
  double start_s = 0.0;           ///< insertion runs on [start, stop]
  double stop_s = std::numeric_limits<double>::infinity();
  int material = 0;
  Vec3 velocity_m_s;              ///< initial velocity of every inserted particle
  std::uint64_t seed = 1;
  std::size_t attempts_per_particle = 200;  ///< random positions tried before a particle counts as not placed
};

struct InsertionReport {
  std::size_t inserted = 0;
  std::size_t not_placed = 0;       ///< due particles for which no free position was found (dropped)
  double inserted_mass_kg = 0.0;
  double not_placed_mass_kg = 0.0;
};

/// Inserts particles at a rate into a region, clear of the particles present and of every wall.
///
/// Schedule: with a number rate, floor(rate·(t − start)) particles are due at time t; with a mass rate the
/// next radius is drawn in advance and inserted as soon as the scheduled mass including it is <= rate·(t −
/// start), so the scheduled mass trails rate·(t − start) by less than one particle's mass. A due particle
/// that finds no free position within `attempts_per_particle` draws is dropped and counted in `not_placed`
/// (its mass still counts as scheduled, so the factory never bursts to catch up).
/// Random numbers: one std::mt19937_64 seeded with `seed`; per particle one draw for the radius (see
/// SizeDistribution::sample) then three per position attempt (box: x, y, z; cylinder: r², φ, z).
class RateInserter {
 public:
  /// Validates the settings against the simulation (region inside its box, one positive rate, density with
  /// a mass rate, region large enough for the smallest particle); throws InputError naming key and value.
  RateInserter(const Simulation& simulation, const RateInsertionSettings& settings);
  /// Inserts what is due at `time_s` (default: the simulation's time); returns what this call did.
  InsertionReport update(Simulation& simulation);
  InsertionReport update(Simulation& simulation, double time_s);
  /// Totals since construction.
  const InsertionReport& total() const noexcept { return total_; }
  const RateInsertionSettings& settings() const noexcept { return settings_; }

 private:
  bool place(Simulation& simulation, double radius, Vec3& centre);
  RateInsertionSettings settings_;
  std::mt19937_64 rng_;
  InsertionReport total_;
  std::size_t scheduled_ = 0;
  double scheduled_mass_kg_ = 0.0;
  double next_radius_m_ = 0.0;
  bool density_checked_ = false;
};

/// Throws InputError when a sphere at `centre` with `radius_m` would overlap a wall of the simulation (at its
/// current configuration), naming the wall, the position and the overlap.
void check_clear_of_walls(const Simulation& simulation, const Vec3& centre, double radius_m);
/// add_particle after check_clear_of_walls: the checked way to create a particle by hand.
std::uint32_t add_particle_clear_of_walls(Simulation& simulation, const Vec3& position, const Vec3& velocity,
                                          double radius_m, int material);

}  // namespace auger::dem
