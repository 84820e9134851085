#pragma once
// Linked cells + Verlet list with a skin, periodic along any axis (minimum image).
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "auger/dem/vec3.hpp"

namespace auger::dem {

/// Simulation box. Along a periodic axis positions are wrapped into [lo, hi); along the others the box only
/// bounds the cell grid (particles outside fall into the edge cells).
struct Box {
  Vec3 lo;
  Vec3 hi;
  std::array<bool, 3> periodic{false, false, false};

  Vec3 length() const { return hi - lo; }
  /// Minimum-image separation vector along the periodic axes.
  Vec3 minimum_image(Vec3 d) const {
    for (int axis = 0; axis < 3; ++axis) {
      if (!periodic[axis]) continue;
      const double l = hi[axis] - lo[axis];
      // |d| <= l/2 is already the minimum image (nearbyint of |d/l| <= 1/2 is 0): the common case skips the
      // division and the rounding call.
      if (std::abs(d[axis]) <= 0.5 * l) continue;
      d[axis] -= l * std::nearbyint(d[axis] / l);
    }
    return d;
  }
  /// Wraps a position into the box along the periodic axes.
  Vec3 wrap(Vec3 p) const {
    for (int axis = 0; axis < 3; ++axis) {
      if (!periodic[axis]) continue;
      const double l = hi[axis] - lo[axis];
      p[axis] -= l * std::floor((p[axis] - lo[axis]) / l);
      if (p[axis] >= hi[axis]) p[axis] = lo[axis];  // round-off guard
    }
    return p;
  }
};

/// Half Verlet list: each unordered pair (first[k] < second[k] in storage index) appears once, the pairs sorted
/// by first[k] (the simulation's force pass partitions them by their first particle).
class NeighborList {
 public:
  /// Builds the list of pairs with centre distance < R_i + R_j + extra_range + skin. Throws InputError when a
  /// periodic box length is shorter than twice the largest pair cutoff (minimum image would be ambiguous).
  /// With at least `parallel_threshold` particles the pair search runs on OpenMP threads; the list is the same.
  void build(const std::vector<Vec3>& positions, const std::vector<double>& radii, const Box& box,
             double extra_range_m, double skin_m, std::size_t parallel_threshold = static_cast<std::size_t>(-1));
  /// True when some particle moved more than skin/2 since the last build (positions must not have been wrapped
  /// since; the simulation wraps only right before a build).
  bool needs_rebuild(const std::vector<Vec3>& positions) const;

  std::size_t pair_count() const noexcept { return first_.size(); }
  const std::vector<std::uint32_t>& first() const noexcept { return first_; }
  const std::vector<std::uint32_t>& second() const noexcept { return second_; }
  /// Storage order grouping particles by cell (for spatial sorting); valid after build().
  const std::vector<std::size_t>& cell_order() const noexcept { return cell_order_; }
  double skin() const noexcept { return skin_; }
  /// Positions at the last build (the reference of needs_rebuild).
  const std::vector<Vec3>& reference_positions() const noexcept { return reference_positions_; }

 private:
  std::vector<std::uint32_t> first_, second_;
  std::vector<std::size_t> cell_order_;
  std::vector<Vec3> reference_positions_;
  std::vector<std::uint32_t> cell_start_, cell_particles_;
  // Scratch of build(), kept so that their memory is reused from build to build (no allocation, no page faults
  // on a list of the same size): cell of each particle, fill pointers, the pairs found by each thread.
  std::vector<std::uint32_t> cell_of_, cell_fill_;
  std::vector<Vec3> cell_position_;  // positions and radii in cell order (cell_particles_), for the pair search
  std::vector<double> cell_radius_;
  std::vector<std::vector<std::uint32_t>> thread_first_, thread_second_;
  double skin_ = 0.0;
};

}  // namespace auger::dem
