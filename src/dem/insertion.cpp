// Random sequential addition with a hash grid for the overlap test; the rate-driven particle factory.
#include "auger/dem/insertion.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include "auger/core/error.hpp"

namespace auger::dem {
namespace {

std::string vec(const Vec3& v) {
  std::ostringstream s;
  s << "(" << v.x << ", " << v.y << ", " << v.z << ")";
  return s.str();
}

/// Spheres hashed into cells of side >= the largest diameter; periodic axes wrap so that images meet.
class PlacementGrid {
 public:
  PlacementGrid(const Box& box, double largest_radius_m) : box_(box), cell_(2.0 * largest_radius_m) {
    for (int axis = 0; axis < 3; ++axis) {
      const double length = box_.hi[axis] - box_.lo[axis];
      cells_per_axis_[axis] = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::floor(length / cell_)));
    }
  }

  void add(const Vec3& c, double r) {
    const Vec3 w = box_.wrap(c);
    grid_[key(coordinate(w, 0), coordinate(w, 1), coordinate(w, 2))].push_back(
        static_cast<std::uint32_t>(spheres_.size()));
    spheres_.push_back({w, r});
  }

  /// True when a sphere (c, r) overlaps none of the stored spheres (touching is allowed).
  bool free(const Vec3& c, double r) const {
    const Vec3 w = box_.wrap(c);
    const std::int64_t cx = coordinate(w, 0), cy = coordinate(w, 1), cz = coordinate(w, 2);
    for (std::int64_t dz = -1; dz <= 1; ++dz) {
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        for (std::int64_t dx = -1; dx <= 1; ++dx) {
          const auto it = grid_.find(key(cx + dx, cy + dy, cz + dz));
          if (it == grid_.end()) continue;
          for (std::uint32_t k : it->second) {
            const double reach = r + spheres_[k].radius;
            if (norm2(box_.minimum_image(w - spheres_[k].centre)) < reach * reach) return false;
          }
        }
      }
    }
    return true;
  }

 private:
  struct Sphere {
    Vec3 centre;
    double radius;
  };
  std::int64_t coordinate(const Vec3& p, int axis) const {
    const double length = box_.hi[axis] - box_.lo[axis];
    const double size = box_.periodic[axis] ? length / static_cast<double>(cells_per_axis_[axis]) : cell_;
    return static_cast<std::int64_t>(std::floor((p[axis] - box_.lo[axis]) / size));
  }
  std::int64_t key(std::int64_t cx, std::int64_t cy, std::int64_t cz) const {
    auto wrap = [&](std::int64_t c, int axis) {
      if (!box_.periodic[axis]) return c;
      const std::int64_t n = cells_per_axis_[axis];
      return ((c % n) + n) % n;
    };
    return ((wrap(cx, 0) + (1 << 20)) * (1LL << 21) + (wrap(cy, 1) + (1 << 20))) * (1LL << 21) +
           (wrap(cz, 2) + (1 << 20));
  }

  Box box_;
  double cell_;
  std::array<std::int64_t, 3> cells_per_axis_{};
  std::vector<Sphere> spheres_;
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> grid_;
};

/// Deepest wall overlap of a sphere (> 0 when it overlaps) and the wall's index; thread-unsafe scratch.
double worst_wall_overlap(const Simulation& simulation, const Vec3& centre, double radius, std::size_t& wall_index,
                          std::vector<WallContact>& scratch) {
  double worst = 0.0;
  for (std::size_t w = 0; w < simulation.wall_count(); ++w) {
    scratch.clear();
    simulation.wall(w).find_contacts(centre, radius, 0.0, scratch);
    for (const WallContact& c : scratch) {
      const double overlap = radius - c.distance;
      if (overlap > worst) {
        worst = overlap;
        wall_index = w;
      }
    }
  }
  return worst;
}

double uniform01(std::mt19937_64& rng) { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; }

double sphere_mass(double radius, double density) {
  return density * (4.0 / 3.0) * std::numbers::pi * radius * radius * radius;
}

}  // namespace

std::size_t insert_random_spheres(Simulation& simulation, const InsertionRequest& request) {
  if (!request.sizes && (!(request.radius_min_m > 0.0) || request.radius_max_m < request.radius_min_m)) {
    throw InputError("sphere insertion", "radius range [" + format_value(request.radius_min_m) + ", " +
                                             format_value(request.radius_max_m) + "] m",
                     "give 0 < radius_min <= radius_max");
  }
  for (int axis = 0; axis < 3; ++axis) {
    if (!(request.hi[axis] >= request.lo[axis])) {
      throw InputError("sphere insertion", "insertion box has hi < lo along axis " + std::to_string(axis),
                       "give lo <= hi on every axis");
    }
  }
  const Box& box = simulation.settings().box;
  const ParticleArrays& existing = simulation.particles();
  double r_max = request.sizes ? request.sizes->max_radius_m() : request.radius_max_m;
  for (double r : existing.radius_m) r_max = std::max(r_max, r);
  PlacementGrid grid(box, r_max);
  for (std::size_t i = 0; i < existing.size(); ++i) grid.add(existing.position_m[i], existing.radius_m[i]);

  std::mt19937_64 rng(request.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<WallContact> scratch;
  const std::size_t attempts = request.max_attempts > 0 ? request.max_attempts : 1000 * std::max<std::size_t>(1, request.count);
  std::size_t inserted = 0;
  for (std::size_t attempt = 0; attempt < attempts && inserted < request.count; ++attempt) {
    const double r = request.sizes ? request.sizes->sample(rng)
                                   : request.radius_min_m + (request.radius_max_m - request.radius_min_m) * unit(rng);
    Vec3 c;
    for (int axis = 0; axis < 3; ++axis) c[axis] = request.lo[axis] + (request.hi[axis] - request.lo[axis]) * unit(rng);
    if (request.accept && !request.accept(c, r)) continue;
    if (!grid.free(c, r)) continue;
    std::size_t wall_index = 0;
    if (request.avoid_walls && worst_wall_overlap(simulation, c, r, wall_index, scratch) > 0.0) continue;
    grid.add(c, r);
    simulation.add_particle(c, request.velocity_m_s, r, request.material);
    ++inserted;
  }
  return inserted;
}

// --------------------------------------------------------------------------------------------- region

InsertionRegion InsertionRegion::box(const Vec3& lo, const Vec3& hi) {
  InsertionRegion region;
  region.shape = Shape::box;
  region.lo = lo;
  region.hi = hi;
  return region;
}

InsertionRegion InsertionRegion::cylinder(const Vec3& axis_point, const Vec3& axis, double radius_m,
                                          double axial_min_m, double axial_max_m) {
  InsertionRegion region;
  region.shape = Shape::cylinder;
  region.axis_point = axis_point;
  region.axis = axis;
  region.radius_m = radius_m;
  region.axial_min_m = axial_min_m;
  region.axial_max_m = axial_max_m;
  return region;
}

std::string InsertionRegion::describe() const {
  if (shape == Shape::box) return "box " + vec(lo) + " to " + vec(hi) + " m";
  return "cylinder of radius " + format_value(radius_m) + " m along " + vec(axis) + " through " + vec(axis_point) +
         ", axial range [" + format_value(axial_min_m) + ", " + format_value(axial_max_m) + "] m";
}

// ------------------------------------------------------------------------------------------- factory

namespace {

constexpr const char* factory = "particle factory";
const char* axis_name(int axis) { return axis == 0 ? "x" : (axis == 1 ? "y" : "z"); }

}  // namespace

RateInserter::RateInserter(const Simulation& simulation, const RateInsertionSettings& settings)
    : settings_(settings), rng_(settings_.seed) {
  RateInsertionSettings& s = settings_;
  const bool by_count = s.particles_per_s > 0.0, by_mass = s.mass_kg_per_s > 0.0;
  if (by_count == by_mass || !std::isfinite(s.particles_per_s) || !std::isfinite(s.mass_kg_per_s) ||
      s.particles_per_s < 0.0 || s.mass_kg_per_s < 0.0) {
    throw InputError(factory,
                     "particles_per_s = " + format_value(s.particles_per_s) + ", mass_kg_per_s = " +
                         format_value(s.mass_kg_per_s),
                     "give exactly one of the two rates, finite and > 0");
  }
  if (by_mass && (!(s.density_kg_m3 > 0.0) || !std::isfinite(s.density_kg_m3))) {
    throw InputError(factory, "density_kg_m3 = " + format_value(s.density_kg_m3) + " with a mass rate",
                     "give the density of the inserted material (> 0 kg/m^3)");
  }
  if (!std::isfinite(s.start_s) || !(s.stop_s >= s.start_s)) {
    throw InputError(factory, "start_s = " + format_value(s.start_s) + ", stop_s = " + format_value(s.stop_s),
                     "give a finite start and stop >= start");
  }
  if (s.attempts_per_particle == 0) {
    throw InputError(factory, "attempts_per_particle = 0", "give at least 1 attempt per particle");
  }
  const Box& box = simulation.settings().box;
  InsertionRegion& region = s.region;
  Vec3 lo, hi;  // bounding box of the region
  const double r_min = s.sizes.min_radius_m();
  if (region.shape == InsertionRegion::Shape::box) {
    for (int axis = 0; axis < 3; ++axis) {
      if (!std::isfinite(region.lo[axis]) || !std::isfinite(region.hi[axis]) ||
          !(region.hi[axis] - region.lo[axis] >= 2.0 * r_min)) {
        throw InputError(factory,
                         std::string("region lo.") + axis_name(axis) + " = " + format_value(region.lo[axis]) +
                             " m, hi." + axis_name(axis) + " = " + format_value(region.hi[axis]) + " m",
                         "give hi - lo at least the smallest particle diameter " + format_value(2.0 * r_min) + " m");
      }
    }
    lo = region.lo;
    hi = region.hi;
  } else {
    const double length = norm(region.axis);
    if (!(length > 0.0) || !std::isfinite(length)) {
      throw InputError(factory, "region axis " + vec(region.axis), "give a non-zero finite axis direction");
    }
    region.axis = region.axis / length;
    if (!(region.radius_m >= r_min) || !std::isfinite(region.radius_m)) {
      throw InputError(factory, "region radius_m = " + format_value(region.radius_m) + " m",
                       "give a cylinder radius at least the smallest particle radius " + format_value(r_min) + " m");
    }
    if (!(region.axial_max_m - region.axial_min_m >= 2.0 * r_min) || !std::isfinite(region.axial_min_m) ||
        !std::isfinite(region.axial_max_m)) {
      throw InputError(factory,
                       "region axial range [" + format_value(region.axial_min_m) + ", " +
                           format_value(region.axial_max_m) + "] m",
                       "give axial_max - axial_min at least the smallest diameter " + format_value(2.0 * r_min) + " m");
    }
    const Vec3 p0 = region.axis_point + region.axis * region.axial_min_m;
    const Vec3 p1 = region.axis_point + region.axis * region.axial_max_m;
    for (int axis = 0; axis < 3; ++axis) {
      const double a = region.axis[axis];
      const double spread = region.radius_m * std::sqrt(std::max(0.0, 1.0 - a * a));
      lo[axis] = std::min(p0[axis], p1[axis]) - spread;
      hi[axis] = std::max(p0[axis], p1[axis]) + spread;
    }
  }
  for (int axis = 0; axis < 3; ++axis) {
    if (lo[axis] < box.lo[axis] || hi[axis] > box.hi[axis]) {
      throw InputError(factory,
                       "insertion region (" + region.describe() + ") spans [" + format_value(lo[axis]) + ", " +
                           format_value(hi[axis]) + "] m along " + axis_name(axis) +
                           ", outside the simulation box [" + format_value(box.lo[axis]) + ", " +
                           format_value(box.hi[axis]) + "] m",
                       "move or shrink the region, or enlarge the simulation box");
    }
  }
  next_radius_m_ = s.sizes.sample(rng_);
}

InsertionReport RateInserter::update(Simulation& simulation) { return update(simulation, simulation.time_s()); }

bool RateInserter::place(Simulation& simulation, double radius, Vec3& centre) {
  (void)simulation;
  const InsertionRegion& region = settings_.region;
  if (region.shape == InsertionRegion::Shape::box) {
    for (int axis = 0; axis < 3; ++axis) {
      const double span = std::max(0.0, region.hi[axis] - region.lo[axis] - 2.0 * radius);
      centre[axis] = region.lo[axis] + radius + span * uniform01(rng_);
    }
    return region.hi.x - region.lo.x >= 2.0 * radius && region.hi.y - region.lo.y >= 2.0 * radius &&
           region.hi.z - region.lo.z >= 2.0 * radius;
  }
  const Vec3 helper = std::abs(region.axis.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  const Vec3 e1 = normalized_or_zero(helper - region.axis * dot(helper, region.axis));
  const Vec3 e2 = cross(region.axis, e1);
  const double reach = std::max(0.0, region.radius_m - radius);
  const double rho = reach * std::sqrt(uniform01(rng_));  // uniform over the disc: r² uniform
  const double phi = 2.0 * std::numbers::pi * uniform01(rng_);
  const double span = std::max(0.0, region.axial_max_m - region.axial_min_m - 2.0 * radius);
  const double axial = region.axial_min_m + radius + span * uniform01(rng_);
  centre = region.axis_point + region.axis * axial + (e1 * std::cos(phi) + e2 * std::sin(phi)) * rho;
  return region.radius_m >= radius && region.axial_max_m - region.axial_min_m >= 2.0 * radius;
}

InsertionReport RateInserter::update(Simulation& simulation, double time_s) {
  InsertionReport report;
  const RateInsertionSettings& s = settings_;
  const double elapsed = std::min(time_s, s.stop_s) - s.start_s;
  if (!(elapsed >= 0.0)) return report;
  const bool by_mass = s.mass_kg_per_s > 0.0;
  // How many are due now (the mass schedule inserts while the scheduled mass including the next one fits).
  auto due = [&]() {
    if (!by_mass) {
      // Relative 1e-12 slack so that t = k/rate lands on k despite round-off.
      const double target = s.particles_per_s * elapsed * (1.0 + 1e-12);
      return static_cast<double>(scheduled_) + 1.0 <= target;
    }
    const double target = s.mass_kg_per_s * elapsed * (1.0 + 1e-12);
    return scheduled_mass_kg_ + sphere_mass(next_radius_m_, s.density_kg_m3) <= target;
  };
  if (!due()) return report;

  const ParticleArrays& existing = simulation.particles();
  double r_max = s.sizes.max_radius_m();
  for (double r : existing.radius_m) r_max = std::max(r_max, r);
  PlacementGrid grid(simulation.settings().box, r_max);
  for (std::size_t i = 0; i < existing.size(); ++i) grid.add(existing.position_m[i], existing.radius_m[i]);
  std::vector<WallContact> scratch;
  while (due()) {
    const double r = next_radius_m_;
    const double nominal_mass = by_mass ? sphere_mass(r, s.density_kg_m3) : 0.0;
    bool placed = false;
    Vec3 c;
    for (std::size_t attempt = 0; attempt < s.attempts_per_particle && !placed; ++attempt) {
      if (!place(simulation, r, c)) break;
      if (!grid.free(c, r)) continue;
      std::size_t wall_index = 0;
      if (worst_wall_overlap(simulation, c, r, wall_index, scratch) > 0.0) continue;
      placed = true;
    }
    ++scheduled_;
    if (placed) {
      simulation.add_particle(c, s.velocity_m_s, r, s.material);
      grid.add(c, r);
      const double mass = simulation.particles().mass_kg.back();
      if (by_mass && !density_checked_) {
        if (std::abs(mass - nominal_mass) > 1e-9 * mass) {
          throw InputError(factory,
                           "density_kg_m3 = " + format_value(s.density_kg_m3) + " but material " +
                               std::to_string(s.material) + " has density " +
                               format_value(mass / sphere_mass(r, 1.0)) + " kg/m^3",
                           "give the density of the inserted material");
        }
        density_checked_ = true;
      }
      ++report.inserted;
      report.inserted_mass_kg += mass;
      scheduled_mass_kg_ += by_mass ? nominal_mass : mass;
    } else {
      const double mass = by_mass ? nominal_mass : 0.0;
      ++report.not_placed;
      report.not_placed_mass_kg += mass;
      scheduled_mass_kg_ += mass;
    }
    next_radius_m_ = s.sizes.sample(rng_);
  }
  total_.inserted += report.inserted;
  total_.not_placed += report.not_placed;
  total_.inserted_mass_kg += report.inserted_mass_kg;
  total_.not_placed_mass_kg += report.not_placed_mass_kg;
  return report;
}

void check_clear_of_walls(const Simulation& simulation, const Vec3& centre, double radius_m) {
  std::vector<WallContact> scratch;
  std::size_t wall_index = 0;
  const double overlap = worst_wall_overlap(simulation, centre, radius_m, wall_index, scratch);
  if (overlap > 0.0) {
    throw InputError("DEM particles",
                     "particle at " + vec(centre) + " m with radius " + format_value(radius_m) + " m overlaps wall " +
                         std::to_string(wall_index) + " (" + simulation.wall(wall_index).describe() + ") by " +
                         format_value(overlap) + " m",
                     "move the particle clear of the wall or make it smaller");
  }
}

std::uint32_t add_particle_clear_of_walls(Simulation& simulation, const Vec3& position, const Vec3& velocity,
                                          double radius_m, int material) {
  check_clear_of_walls(simulation, position, radius_m);
  return simulation.add_particle(position, velocity, radius_m, material);
}

}  // namespace auger::dem
