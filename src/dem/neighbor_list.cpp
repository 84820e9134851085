// Linked-cell construction of the half Verlet list (Allen & Tildesley, Computer Simulation of Liquids, §5.3).
#include "auger/dem/neighbor_list.hpp"

#include <algorithm>
#include <string>
#include <utility>

#include "auger/core/error.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace auger::dem {

void NeighborList::build(const std::vector<Vec3>& positions, const std::vector<double>& radii, const Box& box,
                         double extra_range_m, double skin_m, std::size_t parallel_threshold) {
  const std::size_t n = positions.size();
  skin_ = skin_m;
  reference_positions_ = positions;
  first_.clear();
  second_.clear();
  double r_max = 0.0;
  for (double r : radii) r_max = std::max(r_max, r);
  const double cutoff = 2.0 * r_max + extra_range_m + skin_m;
  const Vec3 length = box.length();
  std::array<int, 3> cells{1, 1, 1};
  for (int axis = 0; axis < 3; ++axis) {
    if (!(length[axis] > 0.0)) {
      throw InputError("simulation box", "box length along axis " + std::to_string(axis) + " is " +
                                             format_value(length[axis]) + " m",
                       "give box bounds with hi > lo on every axis");
    }
    if (box.periodic[axis] && length[axis] < 2.0 * cutoff) {
      throw InputError("simulation box",
                       "periodic length " + format_value(length[axis]) + " m along axis " + std::to_string(axis) +
                           " is shorter than twice the pair cutoff " + format_value(cutoff) + " m",
                       "make the periodic box at least " + format_value(2.0 * cutoff) +
                           " m long or reduce the skin / largest radius");
    }
    cells[axis] = std::max(1, static_cast<int>(std::min(length[axis] / std::max(cutoff, 1e-300), 1e6)));
  }
  // Cap the grid so that it stays proportional to the particle count.
  while (static_cast<double>(cells[0]) * cells[1] * cells[2] > 8.0 * static_cast<double>(n) + 27.0) {
    for (int axis = 0; axis < 3; ++axis) cells[axis] = std::max(1, cells[axis] / 2);
  }
  const std::size_t cell_count = static_cast<std::size_t>(cells[0]) * cells[1] * cells[2];
  auto cell_coordinate = [&](const Vec3& p, int axis) {
    // Clamp in floating point before the cast: a far-away (or non-finite) position must not overflow int.
    const double s = (p[axis] - box.lo[axis]) / length[axis] * cells[axis];
    if (!(s >= 0.0)) return 0;  // also NaN
    return static_cast<int>(std::min(std::floor(s), static_cast<double>(cells[axis] - 1)));
  };
  std::vector<std::uint32_t>& cell_of = cell_of_;
  cell_of.resize(n);
  cell_start_.assign(cell_count + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& p = positions[i];
    const std::size_t c = (static_cast<std::size_t>(cell_coordinate(p, 2)) * cells[1] + cell_coordinate(p, 1)) *
                              cells[0] + cell_coordinate(p, 0);
    cell_of[i] = static_cast<std::uint32_t>(c);
    ++cell_start_[c + 1];
  }
  for (std::size_t c = 0; c < cell_count; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_particles_.resize(n);
  {
    std::vector<std::uint32_t>& fill = cell_fill_;
    fill.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) cell_particles_[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  }
  cell_order_.assign(cell_particles_.begin(), cell_particles_.end());

  // Neighbour cell offsets per axis, deduplicated when a periodic axis has fewer than 3 cells.
  std::array<std::vector<int>, 3> offsets;
  for (int axis = 0; axis < 3; ++axis) {
    if (cells[axis] == 1) offsets[axis] = {0};
    else if (cells[axis] == 2 && box.periodic[axis]) offsets[axis] = {0, 1};
    else offsets[axis] = {-1, 0, 1};
  }
  // Pair search: per-thread buffers over contiguous blocks of particles (static schedule), concatenated in
  // thread order, so the list is identical to the serial one. The cells hold their particles in ascending index
  // order, so the partners j > i of a cell are a suffix of its range, found by binary search (no j <= i test per
  // candidate); the candidates are read from cell-ordered copies of the positions and radii (contiguous), and each
  // is appended without a branch (written, then kept or overwritten). Same pairs in the same order as a scan of
  // every candidate: the list does not depend on how it is searched.
  cell_position_.resize(n);
  cell_radius_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    cell_position_[k] = positions[cell_particles_[k]];
    cell_radius_[k] = radii[cell_particles_[k]];
  }
  const bool any_periodic = box.periodic[0] || box.periodic[1] || box.periodic[2];
#ifdef _OPENMP
  const int threads = n >= parallel_threshold ? omp_get_max_threads() : 1;
#else
  const int threads = 1;
#endif
  std::vector<std::vector<std::uint32_t>>& thread_first = thread_first_;
  std::vector<std::vector<std::uint32_t>>& thread_second = thread_second_;
  thread_first.resize(static_cast<std::size_t>(threads));
  thread_second.resize(static_cast<std::size_t>(threads));
  for (std::size_t t = 0; t < static_cast<std::size_t>(threads); ++t) {
    thread_first[t].clear();  // capacity kept from the last build (also for a thread the runtime does not start)
    thread_second[t].clear();
  }
  const std::uint32_t* cell_particles = cell_particles_.data();
  const std::uint32_t* cell_start = cell_start_.data();
  const Vec3* cell_position = cell_position_.data();
  const double* cell_radius = cell_radius_.data();
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
#ifdef _OPENMP
    const std::size_t thread = static_cast<std::size_t>(omp_get_thread_num());
#else
    const std::size_t thread = 0;
#endif
    // The thread fills vectors of its own (moved in and out), so that the vector headers it updates are not in a
    // cache line shared with the other threads' headers (false sharing). `second` is used as a buffer whose size
    // only grows; `count` is its filled length.
    std::vector<std::uint32_t> local_first = std::move(thread_first[thread]);
    std::vector<std::uint32_t> second = std::move(thread_second[thread]);
    second.resize(std::max<std::size_t>(second.capacity(), 256));
    std::size_t count = 0;
#pragma omp for schedule(static)
    for (std::ptrdiff_t ii = 0; ii < static_cast<std::ptrdiff_t>(n); ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      const Vec3 p = positions[i];
      const double radius_i = radii[i];
      const int c0[3] = {cell_coordinate(p, 0), cell_coordinate(p, 1), cell_coordinate(p, 2)};
      const std::size_t count_before = count;
      for (int dz : offsets[2]) {
        int cz = c0[2] + dz;
        if (cz < 0 || cz >= cells[2]) {
          if (!box.periodic[2]) continue;
          cz = (cz + cells[2]) % cells[2];
        }
        for (int dy : offsets[1]) {
          int cy = c0[1] + dy;
          if (cy < 0 || cy >= cells[1]) {
            if (!box.periodic[1]) continue;
            cy = (cy + cells[1]) % cells[1];
          }
          for (int dx : offsets[0]) {
            int cx = c0[0] + dx;
            if (cx < 0 || cx >= cells[0]) {
              if (!box.periodic[0]) continue;
              cx = (cx + cells[0]) % cells[0];
            }
            const std::size_t c = (static_cast<std::size_t>(cz) * cells[1] + cy) * cells[0] + cx;
            const std::uint32_t* begin = cell_particles + cell_start[c];
            const std::uint32_t* end = cell_particles + cell_start[c + 1];
            const std::uint32_t* it = std::upper_bound(begin, end, static_cast<std::uint32_t>(i));
            const auto candidates = static_cast<std::size_t>(end - it);
            if (candidates == 0) continue;
            if (count + candidates > second.size()) second.resize(std::max(2 * second.size(), count + candidates));
            std::uint32_t* out = second.data();
            for (auto k = static_cast<std::size_t>(it - cell_particles), k_end = k + candidates; k < k_end; ++k) {
              Vec3 d = p - cell_position[k];
              if (any_periodic) d = box.minimum_image(d);
              const double reach = radius_i + cell_radius[k] + extra_range_m + skin_m;  // as ordered in the brute force
              out[count] = cell_particles[k];
              count += norm2(d) < reach * reach ? 1 : 0;
            }
          }
        }
      }
      local_first.insert(local_first.end(), count - count_before, static_cast<std::uint32_t>(i));
    }
    second.resize(count);
    thread_first[thread] = std::move(local_first);
    thread_second[thread] = std::move(second);
  }
  std::size_t total = 0;
  for (std::size_t t = 0; t < static_cast<std::size_t>(threads); ++t) total += thread_first[t].size();
  first_.reserve(total);
  second_.reserve(total);
  for (std::size_t t = 0; t < static_cast<std::size_t>(threads); ++t) {
    first_.insert(first_.end(), thread_first[t].begin(), thread_first[t].end());
    second_.insert(second_.end(), thread_second[t].begin(), thread_second[t].end());
  }
}

bool NeighborList::needs_rebuild(const std::vector<Vec3>& positions) const {
  if (positions.size() != reference_positions_.size()) return true;
  const double limit2 = 0.25 * skin_ * skin_;
  for (std::size_t i = 0; i < positions.size(); ++i) {
    if (norm2(positions[i] - reference_positions_[i]) > limit2) return true;
  }
  return false;
}

}  // namespace auger::dem
