// The screw-conveyor experiment: set-up of the full conveyor and the periodic slice, the pre-fill, the particle
// factory, removal of discharged spheres, the per-step measurements and the steady-state analysis.
#include "auger/dem/conveyor.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>

#include "auger/core/atomic_file.hpp"
#include "auger/core/error.hpp"
#include "auger/core/progress.hpp"
#include "auger/dem/conveyor_walls.hpp"
#include "auger/dem/insertion.hpp"
#include "auger/dem/sensors.hpp"
#include "auger/dem/simulation.hpp"
#include "auger/dem/walls.hpp"

namespace auger::dem {

namespace {

constexpr double pi = std::numbers::pi;
constexpr double inf_length = std::numeric_limits<double>::infinity();

void require(bool ok, const std::string& key, double value, const std::string& fix) {
  if (!ok) throw InputError("conveyor case: " + key, "value " + format_value(value), fix);
}

double mean_cube_radius(const ParticleSpec& p) {
  // E[r³] for r uniform in [a, b]: (b⁴ − a⁴) / (4 (b − a)), r³ when a = b.
  const double a = p.radius_min_m, b = p.radius_max_m;
  if (b - a < 1e-15 * b) return a * a * a;
  return (b * b * b * b - a * a * a * a) / (4.0 * (b - a));
}

double tube_radius(const ConveyorCase& c) { return 0.5 * c.tube_inner_diameter_m; }
double hopper_base_z(const ConveyorCase& c) {
  const double r = tube_radius(c), w = 0.5 * c.hopper.width_m;
  return std::sqrt(std::max(0.0, r * r - w * w));
}
double lead(const ConveyorCase& c) { return c.screw.pitch_m; }
double periodic_length(const ConveyorCase& c) { return c.periodic_pitches * lead(c); }

// Strips that close the hopper's downstream end down to the tube surface (the tube is curved, the strips flat:
// each strip reaches the tube height at its inner edge, leaving gaps of at most the sagitta across one strip).
constexpr int hopper_end_strips = 16;

// A sphere past this plane (or below removal_z) has left the conveyor: it counts as discharged.
double removal_x(const ConveyorCase& c) { return c.tube_end_m + 2.0 * c.particles.radius_max_m + 0.005; }
double removal_z(const ConveyorCase& c) { return -tube_radius(c) - 2.0 * c.particles.radius_max_m; }

// The engine's box: the slice (periodic along x) or the tube, hopper and a margin past the removal plane.
Box simulation_box(const ConveyorCase& c) {
  Box box;
  const double r = tube_radius(c);
  const double rmax = c.particles.radius_max_m;
  if (c.mode == ConveyorMode::periodic) {
    const double m = 4.0 * rmax;
    box.lo = {0.0, -r - m, -r - m};
    box.hi = {periodic_length(c), r + m, r + m};
    box.periodic = {true, false, false};
    return box;
  }
  const double half_y = std::max(r, 0.5 * c.hopper.width_m) + 4.0 * rmax;
  const double top = hopper_base_z(c) + c.hopper.height_m + 4.0 * rmax;
  // Beyond the removal plane a discharged sphere drifts for at most one sample window before it is deleted.
  box.lo = {c.tube_start_m - 0.02 - 4.0 * rmax, -half_y, -r - 0.1};
  box.hi = {removal_x(c) + 0.05 + 4.0 * rmax, half_y, top};
  return box;
}

// --- restart state: a text file of named fields, doubles in hexadecimal (exact) ------------------------------------

constexpr const char* state_magic = "auger-conveyor-state";
// Version 2: discharged spheres are deleted (version 1 parked them on a lattice: its park slots cannot be resumed).
// Version 3: each sample carries the hopper level.
// Version 4: the run's end time and its extensions (run.min_steady_revolutions); version 3 is read as unextended.
constexpr int state_version = 4;

class StateWriter {
 public:
  void field(const char* name, double v) { out_ << name << ' ' << hex(v) << '\n'; }
  void field(const char* name, std::int64_t v) { out_ << name << ' ' << v << '\n'; }
  void field(const char* name, std::uint64_t v) { out_ << name << ' ' << v << '\n'; }
  void text(const char* name, const std::string& v) { out_ << name << ' ' << v << '\n'; }
  template <class T, class Put>
  void list(const char* name, const std::vector<T>& v, Put put) {
    out_ << name << ' ' << v.size();
    for (const auto& x : v) {
      out_ << ' ';
      put(out_, x);
    }
    out_ << '\n';
  }
  static std::string hex(double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%a", v);
    return b;
  }
  std::string str() const { return out_.str(); }

 private:
  std::ostringstream out_;
};

class StateReader {
 public:
  StateReader(std::string text, std::string path) : in_(std::move(text)), path_(std::move(path)) {}
  void expect(const char* name) {
    std::string got;
    if (!(in_ >> got) || got != name) fail("expected field '" + std::string(name) + "', found '" + got + "'");
  }
  /// The next field must be `name`; returns its value.
  double real(const char* name) {
    expect(name);
    return real();
  }
  double real() {
    std::string t;
    in_ >> t;
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (t.empty() || end != t.c_str() + t.size()) fail("'" + t + "' is not a number");
    return v;
  }
  std::int64_t integer() {
    std::int64_t v = 0;
    if (!(in_ >> v)) fail("an integer is missing");
    return v;
  }
  std::size_t count(std::size_t limit) {
    const std::int64_t n = integer();
    if (n < 0 || static_cast<std::uint64_t>(n) > limit) fail("count " + std::to_string(n) + " out of range");
    return static_cast<std::size_t>(n);
  }
  std::string word() {
    std::string t;
    if (!(in_ >> t)) fail("a word is missing");
    return t;
  }
  std::string rest_of_line() {
    std::string t;
    std::getline(in_ >> std::ws, t);
    return t;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw IoError("conveyor restart state '" + path_ + "': " + what + "; the file is damaged or from another version");
  }

 private:
  std::istringstream in_;
  std::string path_;
};


}  // namespace

void validate_conveyor_case(const ConveyorCase& c) {
  const auto& g = c.screw;
  require(std::isfinite(c.tube_inner_diameter_m) && c.tube_inner_diameter_m > g.flight_outer_diameter_m,
          "tube.inner_diameter_m", c.tube_inner_diameter_m,
          "the radial clearance (tube inner diameter - flight outer diameter)/2 = " +
              format_value(0.5 * (c.tube_inner_diameter_m - g.flight_outer_diameter_m)) +
              " m must be > 0: give a tube wider than the flight (screw.flight_outer_diameter_m = " +
              format_value(g.flight_outer_diameter_m) + " m)");
  require(g.shaft_diameter_m < g.flight_outer_diameter_m, "screw.shaft_diameter_m", g.shaft_diameter_m,
          "the shaft must be thinner than the flight (screw.flight_outer_diameter_m = " +
              format_value(g.flight_outer_diameter_m) + " m)");
  require(c.speed_rpm > 0.0 && std::isfinite(c.speed_rpm), "operation.speed_rpm", c.speed_rpm,
          "give a positive speed; the sense follows from the hand and conveying_direction");
  require(c.conveying_direction == 1 || c.conveying_direction == -1, "operation.conveying_direction",
          c.conveying_direction, "use +1 (+axis) or -1 (-axis)");
  require(c.particles.radius_min_m > 0.0 && c.particles.radius_max_m >= c.particles.radius_min_m,
          "particles.radius_max_m", c.particles.radius_max_m, "give 0 < radius_min <= radius_max");
  require(c.bulk_density_kg_m3 > 0.0 && c.bulk_density_kg_m3 < c.particles.material.density_kg_m3,
          "bulk_density_kg_m3", c.bulk_density_kg_m3,
          "give the bulk density (> 0, below the particle density " + format_value(c.particles.material.density_kg_m3) +
              " kg/m^3)");
  require(c.duration_s > 0.0, "run.duration_s", c.duration_s, "give a positive duration");
  require(std::isfinite(c.min_steady_revolutions) && c.min_steady_revolutions >= 0.0, "run.min_steady_revolutions",
          c.min_steady_revolutions, "give a number of revolutions >= 0 (0: no extension)");
  require(c.min_steady_revolutions == 0.0 || c.mode == ConveyorMode::full, "run.min_steady_revolutions",
          c.min_steady_revolutions,
          "the extension counts whole screw revolutions of the full conveyor's outlet: use 0 for the periodic slice "
          "(its length is run.duration_s)");
  require(std::isfinite(c.max_duration_s) && (c.max_duration_s == 0.0 || c.max_duration_s >= c.duration_s),
          "run.max_duration_s", c.max_duration_s, "give 0 (twice run.duration_s) or at least run.duration_s");
  require(c.sample_interval_s > 0.0 && c.sample_interval_s <= c.duration_s, "run.sample_interval_s",
          c.sample_interval_s, "give 0 < sample interval <= duration");
  require(c.output_interval_s >= c.sample_interval_s, "run.output_interval_s", c.output_interval_s,
          "give an output interval >= the sample interval");
  require(c.batches >= 2, "run.batches", static_cast<double>(c.batches), "use at least 2 batches (10–30 usual)");
  const Vec3 axis = normalized_or_zero(g.axis_direction);
  if (std::abs(axis.x - 1.0) > 1e-12 || norm(g.axis_origin) != 0.0) {
    throw InputError("conveyor case: screw.axis_direction",
                     "the conveyor set-up needs the screw axis along +x through the origin",
                     "set axis_direction = [1, 0, 0] and axis_origin_m = [0, 0, 0]");
  }
  if (c.mode == ConveyorMode::periodic) {
    require(c.periodic_pitches >= 1 && c.periodic_pitches <= 20, "periodic.pitches", c.periodic_pitches,
            "use 1..20 pitches");
    require(c.prefill_fill_level == 0.0, "prefill.fill_level", c.prefill_fill_level,
            "the pre-fill is for the full conveyor; the periodic slice is filled by periodic.fill_level: set 0");
    require(c.fill_level > 0.0 && c.fill_level <= kMaxPeriodicFillLevel, "periodic.fill_level", c.fill_level,
            "give 0 < fill <= " + format_value(kMaxPeriodicFillLevel));
    require(periodic_length(c) > 2.0 * (2.0 * c.particles.radius_max_m) * 2.0, "periodic.pitches",
            periodic_length(c), "the periodic length must exceed four particle diameters");
  } else {
    require(c.conveying_direction == 1, "operation.conveying_direction", c.conveying_direction,
            "the full conveyor discharges at tube end_m > start_m: use +1 (mirror the geometry otherwise)");
    require(c.tube_end_m > c.tube_start_m, "tube.end_m", c.tube_end_m, "give end_m > start_m");
    require(c.tube_end_m > c.tube_start_m + c.feed_length_m, "tube.end_m", c.tube_end_m,
            "the mass-flow sensor plane x = tube.end_m must lie past the feed section (tube.start_m + "
            "feed.feed_length_m = " + format_value(c.tube_start_m + c.feed_length_m) + " m)");
    require(c.feed_length_m > 4.0 * c.particles.radius_max_m && c.tube_start_m + c.feed_length_m < c.tube_end_m,
            "feed.feed_length_m", c.feed_length_m, "the feed section must fit in the tube and hold a few particles");
    require(c.hopper.width_m > 4.0 * c.particles.radius_max_m, "hopper.width_m", c.hopper.width_m,
            "give a hopper wider than 4 particle radii (" + format_value(4.0 * c.particles.radius_max_m) + " m)");
    require(c.hopper.width_m < c.tube_inner_diameter_m, "hopper.width_m", c.hopper.width_m,
            "the hopper outlet must lie on the tube's inlet opening: give a width below the tube inner diameter " +
                format_value(c.tube_inner_diameter_m) + " m (wider walls miss the tube)");
    require(c.hopper.height_m > 8.0 * c.particles.radius_max_m, "hopper.height_m", c.hopper.height_m,
            "give a hopper taller than 8 particle radii");
    require(c.hopper.feed_interval_s > 0.0, "hopper.feed_interval_s", c.hopper.feed_interval_s, "give > 0");
    require(std::isfinite(c.hopper.level_fraction) && c.hopper.level_fraction > 0.0 && c.hopper.level_fraction <= 1.0,
            "hopper.level_fraction", c.hopper.level_fraction,
            "give the powder level the factory holds as a fraction of the hopper height, in (0, 1]");
    require(std::isfinite(c.prefill_fill_level) && c.prefill_fill_level >= 0.0 && c.prefill_fill_level <= 2.0,
            "prefill.fill_level", c.prefill_fill_level,
            "give a fill ratio in [0, 2] (0: empty start; 1: the card's bulk density in the free volume)");
    require(g.flight_start_m >= c.tube_start_m - 1e-12 && g.flight_end_m <= c.tube_end_m + 1e-12,
            "screw.flight_end_m", g.flight_end_m, "keep the screw inside the tube [start_m, end_m]");
  }
}

HelicoidGeometry conveyor_screw_geometry(const ConveyorCase& c) {
  HelicoidGeometry g = c.screw;
  if (c.mode == ConveyorMode::periodic) {
    const double extra = lead(c) + 4.0 * c.particles.radius_max_m;
    g.flight_start_m = -extra;
    g.flight_end_m = periodic_length(c) + extra;
    g.shaft_start_m = g.flight_start_m;
    g.shaft_end_m = g.flight_end_m;
    g.shaft_end_caps = false;
  }
  return g;
}

double conveyor_signed_speed_rpm(const ConveyorCase& c) {
  return HelicoidScrew::signed_speed_rpm(c.screw.handedness, c.speed_rpm, c.conveying_direction);
}

double plug_flow_bound_kg_s(const ConveyorCase& c) {
  const double d_out = c.screw.flight_outer_diameter_m, d_in = c.screw.shaft_diameter_m;
  return c.bulk_density_kg_m3 * 0.25 * pi * (d_out * d_out - d_in * d_in) * c.screw.pitch_m * c.speed_rpm / 60.0;
}

TriangleMesh conveyor_static_mesh(const ConveyorCase& c) {
  const double r = tube_radius(c);
  TriangleMesh mesh;
  auto append = [&mesh](const TriangleMesh& m, int part) {
    const std::size_t base = mesh.vertices.size();
    mesh.vertices.insert(mesh.vertices.end(), m.vertices.begin(), m.vertices.end());
    for (const auto& t : m.triangles) {
      mesh.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
      mesh.triangle_part.push_back(part);
    }
  };
  if (c.mode == ConveyorMode::periodic) {
    ShellCylinderWall tube({0, 0, 0}, {1, 0, 0}, {0, 0, 1}, r, 0.0, periodic_length(c), 1);
    append(tube.tessellate(48, 4 * c.periodic_pitches), 0);
    return mesh;
  }
  ShellCylinderWall tube({0, 0, 0}, {1, 0, 0}, {0, 0, 1}, r, c.tube_start_m, c.tube_end_m, 1);
  const double half_angle = std::asin(std::min(1.0, 0.5 * c.hopper.width_m / r));
  tube.set_window(c.tube_start_m, c.tube_start_m + c.feed_length_m, half_angle);
  append(tube.tessellate(48, 40), 0);
  const double z0 = hopper_base_z(c), h = c.hopper.height_m, w = 0.5 * c.hopper.width_m;
  const double plate_lo = -r - 0.002, plate_hi = z0 + h;
  append_rectangle(mesh, {c.tube_start_m, 0, 0.5 * (plate_lo + plate_hi)}, {1, 0, 0}, {0, 1, 0}, r + 0.002,
                   0.5 * (plate_hi - plate_lo), 1);
  const double xm = c.tube_start_m + 0.5 * c.feed_length_m;
  for (double side : {-1.0, 1.0}) {
    append_rectangle(mesh, {xm, side * w, z0 + 0.5 * h}, {0, -side, 0}, {1, 0, 0}, 0.5 * c.feed_length_m, 0.5 * h, 2);
  }
  const double xe = c.tube_start_m + c.feed_length_m;
  for (int k = 0; k < hopper_end_strips; ++k) {
    const double y0 = -w + 2.0 * w * k / hopper_end_strips, y1 = y0 + 2.0 * w / hopper_end_strips;
    const double inner = std::min(std::abs(y0), std::abs(y1));
    const double zb = (y0 < 0.0 && y1 > 0.0) ? r : std::sqrt(r * r - inner * inner);
    append_rectangle(mesh, {xe, 0.5 * (y0 + y1), 0.5 * (zb + z0 + h)}, {-1, 0, 0}, {0, 1, 0}, 0.5 * (y1 - y0),
                     0.5 * (z0 + h - zb), 2);
  }
  return mesh;
}

OverlapStatistics conveyor_overlaps(const ParticleArrays& p, const std::vector<unsigned char>& active_by_id,
                                    const HelicoidScrew& screw, double tube_radius_m, double tube_start_m,
                                    double tube_end_m, double period_x_m, const ShellCylinderWall* shell) {
  OverlapStatistics out;
  double sum = 0.0;
  auto add = [&](double overlap, double radius) {
    if (overlap <= 0.0) return;
    const double ratio = overlap / radius;
    sum += ratio;
    out.max_ratio = std::max(out.max_ratio, ratio);
    ++out.contacts;
  };
  std::vector<std::size_t> members;
  double rmax = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.id[i] >= active_by_id.size() || !active_by_id[p.id[i]]) continue;
    members.push_back(i);
    rmax = std::max(rmax, p.radius_m[i]);
  }
  if (members.empty()) return out;
  // Cell hash of width 2 r_max: touching spheres lie in the same or neighbouring cells.
  const double cell = 2.0 * rmax;
  const bool wrap = period_x_m > 0.0;
  const long nx_period = wrap ? std::max(1L, static_cast<long>(std::floor(period_x_m / cell))) : 0;
  const double cell_x = wrap ? period_x_m / static_cast<double>(nx_period) : cell;
  auto key_of = [&](long ix, long iy, long iz) {
    if (wrap) ix = ((ix % nx_period) + nx_period) % nx_period;
    return (static_cast<std::uint64_t>(ix + (1L << 20)) << 42) | (static_cast<std::uint64_t>(iy + (1L << 20)) << 21) |
           static_cast<std::uint64_t>(iz + (1L << 20));
  };
  auto coord = [&](std::size_t i) {
    const Vec3& x = p.position_m[i];
    double xx = x.x;
    if (wrap) xx -= period_x_m * std::floor(xx / period_x_m);
    return std::array<long, 3>{static_cast<long>(std::floor(xx / cell_x)), static_cast<long>(std::floor(x.y / cell)),
                               static_cast<long>(std::floor(x.z / cell))};
  };
  std::vector<std::pair<std::uint64_t, std::size_t>> keyed;
  keyed.reserve(members.size());
  for (std::size_t i : members) {
    const auto c = coord(i);
    keyed.emplace_back(key_of(c[0], c[1], c[2]), i);
  }
  std::sort(keyed.begin(), keyed.end());
  for (std::size_t i : members) {
    const auto c = coord(i);
    std::vector<long> xs;  // distinct neighbouring x cells (a short period maps several offsets to one cell)
    for (long dx = -1; dx <= 1; ++dx) {
      long ix = c[0] + dx;
      if (wrap) ix = ((ix % nx_period) + nx_period) % nx_period;
      if (std::find(xs.begin(), xs.end(), ix) == xs.end()) xs.push_back(ix);
    }
    for (long ix : xs) {
      for (long dy = -1; dy <= 1; ++dy) {
        for (long dz = -1; dz <= 1; ++dz) {
          const std::uint64_t key = key_of(ix, c[1] + dy, c[2] + dz);
          auto it = std::lower_bound(keyed.begin(), keyed.end(), std::make_pair(key, std::size_t{0}));
          for (; it != keyed.end() && it->first == key; ++it) {
            const std::size_t j = it->second;
            if (j <= i) continue;  // each pair once
            Vec3 d = p.position_m[j] - p.position_m[i];
            if (wrap) d.x -= period_x_m * std::round(d.x / period_x_m);
            add(p.radius_m[i] + p.radius_m[j] - norm(d), std::min(p.radius_m[i], p.radius_m[j]));
          }
        }
      }
    }
  }
  for (std::size_t i : members) {
    const Vec3& x = p.position_m[i];
    const double r = p.radius_m[i];
    add(r - screw.closest_point(x).signed_distance, r);
    if (shell != nullptr) {
      // The wall itself: a sphere passing through the inlet window (from the hopper into the tube) touches nothing.
      double distance = 0.0;
      shell->closest_point(x, distance);
      add(r - distance, r);
    } else if (tube_radius_m > 0.0 && x.x >= tube_start_m && x.x <= tube_end_m) {
      // Two-sided shell: touched from inside or outside; spheres in the hopper above the tube do not touch it.
      add(r - std::abs(std::hypot(x.y, x.z) - tube_radius_m), r);
    }
  }
  if (out.contacts > 0) out.mean_ratio = sum / static_cast<double>(out.contacts);
  return out;
}

namespace {
double mean_sphere_mass_kg(const ConveyorCase& c) {
  return c.particles.material.density_kg_m3 * 4.0 / 3.0 * pi * mean_cube_radius(c.particles);
}
double free_volume_per_pitch_m3(const ConveyorCase& c) {
  return HelicoidScrew(conveyor_screw_geometry(c), conveyor_signed_speed_rpm(c)).free_volume_per_pitch_m3();
}
}  // namespace

std::size_t periodic_fill_sphere_count(const ConveyorCase& c) {
  const double target_mass = c.fill_level * free_volume_per_pitch_m3(c) * c.periodic_pitches * c.bulk_density_kg_m3;
  return static_cast<std::size_t>(std::llround(target_mass / mean_sphere_mass_kg(c)));
}

std::size_t full_conveyor_sphere_capacity(const ConveyorCase& c) {
  // The pre-fill's rule (prefill() below): the feed section and the hopper at the loose lattice's solid fraction,
  // the conveying pitches at the fill ratio, at least 1.
  constexpr double kLooseLatticeSolidFraction = 0.74 / (1.1 * 1.1 * 1.1);
  const double per_pitch_m3 = free_volume_per_pitch_m3(c);
  const double feed_m3 = per_pitch_m3 * c.feed_length_m / lead(c);
  const double conveying_m3 = per_pitch_m3 * (c.tube_end_m - c.tube_start_m - c.feed_length_m) / lead(c);
  const double hopper_m3 = c.hopper.width_m * c.feed_length_m * c.hopper.height_m;
  const double mass_kg = (feed_m3 + hopper_m3) * kLooseLatticeSolidFraction * c.particles.material.density_kg_m3 +
                         conveying_m3 * std::max(1.0, c.prefill_fill_level) * c.bulk_density_kg_m3;
  return static_cast<std::size_t>(std::llround(mass_kg / mean_sphere_mass_kg(c)));
}

ConveyorResult run_conveyor(const ConveyorCase& c, const ConveyorObserver& observer, const ConveyorRunControl& control) {
  validate_conveyor_case(c);
  if (control.threads > 0) omp_set_num_threads(control.threads);
  const bool resuming = !control.resume_dir.empty();
  if (control.checkpoint_every > 0 && control.checkpoint_dir.empty()) {
    throw InputError("conveyor run: checkpoint_dir", "checkpoints every " + std::to_string(control.checkpoint_every) +
                                                         " output steps but no directory",
                     "give a checkpoint directory");
  }
  const bool periodic = c.mode == ConveyorMode::periodic;
  const double r_tube = tube_radius(c);
  const Vec3 axis{1.0, 0.0, 0.0}, origin{0.0, 0.0, 0.0};
  const double direction = static_cast<double>(c.conveying_direction);

  SimulationSettings settings;
  settings.box = simulation_box(c);
  settings.rayleigh_fraction = c.rayleigh_fraction;
  settings.time_step_s = c.time_step_s;
  settings.model = c.contacts.model;
  // Verlet skin from the case's largest radius (the engine's default rule, 0.3 r_max, would take r_max of the
  // particles present at the first initialisation: a resumed run would then choose another skin).
  settings.skin_m = 0.3 * c.particles.radius_max_m;
  Simulation sim(settings);
  const int particle_material = sim.add_material(c.particles.material);
  const int wall_material = sim.add_material(c.contacts.wall_material);
  sim.set_interaction(particle_material, particle_material, c.contacts.particle_particle);
  sim.set_interaction(particle_material, wall_material, c.contacts.particle_wall);

  ConveyorResult result;
  result.signed_speed_rpm = conveyor_signed_speed_rpm(c);
  const HelicoidGeometry screw_geometry = conveyor_screw_geometry(c);
  auto screw_owned = std::make_unique<HelicoidScrew>(screw_geometry, result.signed_speed_rpm, 0.0, wall_material);
  HelicoidScrew* screw = screw_owned.get();
  result.conveying_direction = screw->conveying_direction();
  const std::size_t screw_index = sim.add_wall(std::move(screw_owned));
  const double omega = screw->omega_rad_s();

  // Section in which holdup, fill ratio and axial velocity are measured.
  double section_lo = 0.0, section_hi = 0.0, bins_start = 0.0;
  std::size_t bins = 0;
  const ShellCylinderWall* tube_shell = nullptr;  // the full conveyor's tube (the overlap statistic reads its surface)
  if (periodic) {
    sim.add_wall(std::make_unique<CylinderWall>(origin, axis, r_tube, screw_geometry.flight_start_m,
                                                screw_geometry.flight_end_m, true, wall_material));
    section_lo = 0.0;
    section_hi = periodic_length(c);
    bins_start = 0.0;
    bins = static_cast<std::size_t>(c.periodic_pitches);
  } else {
    auto tube = std::make_unique<ShellCylinderWall>(origin, axis, Vec3{0, 0, 1}, r_tube, c.tube_start_m,
                                                    c.tube_end_m, wall_material);
    const double half_angle = std::asin(std::min(1.0, 0.5 * c.hopper.width_m / r_tube));
    tube->set_window(c.tube_start_m, c.tube_start_m + c.feed_length_m, half_angle);
    tube_shell = tube.get();  // owned by the engine from here on
    sim.add_wall(std::move(tube));
    const double z0 = hopper_base_z(c), h = c.hopper.height_m, w = 0.5 * c.hopper.width_m;
    const double plate_lo = -r_tube - 0.002, plate_hi = z0 + h;
    sim.add_wall(std::make_unique<RectangleWall>(Vec3{c.tube_start_m, 0, 0.5 * (plate_lo + plate_hi)}, Vec3{1, 0, 0},
                                                 Vec3{0, 1, 0}, r_tube + 0.002, 0.5 * (plate_hi - plate_lo),
                                                 wall_material));
    const double xm = c.tube_start_m + 0.5 * c.feed_length_m, xe = c.tube_start_m + c.feed_length_m;
    for (double side : {-1.0, 1.0}) {
      sim.add_wall(std::make_unique<RectangleWall>(Vec3{xm, side * w, z0 + 0.5 * h}, Vec3{0, -side, 0}, Vec3{1, 0, 0},
                                                   0.5 * c.feed_length_m, 0.5 * h, wall_material));
    }
    for (int k = 0; k < hopper_end_strips; ++k) {
      const double y0 = -w + 2.0 * w * k / hopper_end_strips, y1 = y0 + 2.0 * w / hopper_end_strips;
      const double inner = std::min(std::abs(y0), std::abs(y1));
      const double zb = (y0 < 0.0 && y1 > 0.0) ? r_tube : std::sqrt(r_tube * r_tube - inner * inner);
      sim.add_wall(std::make_unique<RectangleWall>(Vec3{xe, 0.5 * (y0 + y1), 0.5 * (zb + z0 + h)}, Vec3{-1, 0, 0},
                                                   Vec3{0, 1, 0}, 0.5 * (y1 - y0), 0.5 * (z0 + h - zb),
                                                   wall_material));
    }
    section_lo = c.tube_start_m + c.feed_length_m;
    section_hi = c.tube_end_m;
    bins_start = c.tube_start_m;
    bins = static_cast<std::size_t>(std::ceil((c.tube_end_m - c.tube_start_m) / lead(c) - 1e-9));
  }
  const double free_volume_per_pitch = screw->free_volume_per_pitch_m3();
  const double section_pitches = (section_hi - section_lo) / lead(c);

  // Bookkeeping by persistent id (ids are never reused).
  std::vector<unsigned char> active;  // 1 in the system, 0 discharged (deleted or waiting for deletion)
  std::vector<double> entry_time;
  std::vector<std::uint32_t> to_remove;  // discharged, still in the engine until the next flush
  auto grow = [&](std::uint32_t id) {
    if (id >= active.size()) {
      active.resize(id + 1, 0);
      entry_time.resize(id + 1, 0.0);
    }
  };
  const double sensor_x = periodic ? 0.5 * periodic_length(c) : c.tube_end_m;
  const double backflow_x = periodic ? 0.5 * periodic_length(c) : 0.5 * (section_lo + section_hi);
  CrossingCounter discharge_sensor({sensor_x, 0, 0}, axis, periodic ? periodic_length(c) : 0.0);
  CrossingAnnulus clearance;
  clearance.axis_point = origin;
  clearance.axis = axis;
  clearance.r_min_m = 0.5 * c.screw.flight_outer_diameter_m;
  clearance.r_max_m = r_tube;
  CrossingCounter backflow_sensor({backflow_x, 0, 0}, axis, periodic ? periodic_length(c) : 0.0, clearance);

  std::mt19937_64 rng(c.seed);

  auto register_insert = [&](std::uint32_t id, double mass) {
    grow(id);
    active[id] = 1;
    entry_time[id] = sim.time_s();
    result.ledger.record_insert(mass);
    discharge_sensor.forget(id);
    backflow_sensor.forget(id);
  };

  // --- initial fill (periodic) ----------------------------------------------------------------------------------
  if (periodic && !resuming) {
    const std::size_t target_count = periodic_fill_sphere_count(c);
    ProgressStage fill_progress(control.progress, "fill", "spheres", static_cast<double>(target_count));
    const double r_shaft = 0.5 * c.screw.shaft_diameter_m;
    constexpr int kPlacementRounds = 30;
    for (int round = 0; round < kPlacementRounds && sim.particles().size() < target_count; ++round) {
      InsertionRequest request;
      request.lo = {0.0, -r_tube, -r_tube};
      request.hi = {periodic_length(c), r_tube, r_tube};
      request.count = target_count - sim.particles().size();
      request.radius_min_m = c.particles.radius_min_m;
      request.radius_max_m = c.particles.radius_max_m;
      request.material = particle_material;
      request.seed = c.seed * 1000003u + static_cast<std::uint64_t>(round);
      request.max_attempts = 200 * request.count + 1000;
      request.accept = [&](const Vec3& centre, double radius) {
        const double rr = std::hypot(centre.y, centre.z);
        if (rr > r_tube - radius || rr < r_shaft + radius) return false;
        return screw->closest_point(centre).signed_distance > 1.02 * radius;
      };
      const std::size_t before = sim.particles().size();
      insert_random_spheres(sim, request);
      const auto& p = sim.particles();
      for (std::size_t i = 0; i < p.size(); ++i) {
        if (p.id[i] >= active.size() || !active[p.id[i]]) register_insert(p.id[i], p.mass_kg[i]);
      }
      if (sim.particles().size() == before && round > 0) break;
      if (sim.particles().size() == 0) break;
      if (sim.particles().size() < target_count) {  // let the spheres settle, then fill the space above them
        fill_progress.update(static_cast<double>(sim.particles().size()),
                             "round " + std::to_string(round + 1) + ", settling 0.03 s");
        sim.initialize();
        sim.run_steps(static_cast<std::size_t>(std::ceil(0.03 / sim.time_step_s())));
      }
    }
    fill_progress.finish_at(static_cast<double>(sim.particles().size()));
    if (sim.particles().size() == 0) {
      throw InputError("conveyor case: periodic.fill_level", "no particle fits in the periodic slice",
                       "use smaller particles or a larger fill level");
    }
    result.achieved_fill_level = result.ledger.inserted_mass_kg() /
                                 (c.bulk_density_kg_m3 * free_volume_per_pitch * c.periodic_pitches);
    // Placement by settled rounds reaches the loose packing and somewhat beyond; a fill it cannot reach is an
    // error, not a silently emptier slice (slack: 1 % of the count, at least one sphere).
    if (sim.particles().size() + std::max<std::size_t>(1, target_count / 100) < target_count) {
      throw InputError("conveyor case: periodic.fill_level",
                       "fill " + format_value(c.fill_level) + " not reached: " +
                           std::to_string(sim.particles().size()) + " of " + std::to_string(target_count) +
                           " spheres placed (fill " + format_value(result.achieved_fill_level) +
                           ") by " + std::to_string(kPlacementRounds) + " rounds of random placement with settling",
                       "give a fill of at most " + format_value(result.achieved_fill_level) +
                           ", or smaller particles");
    }
  }

  // --- factory (full) -------------------------------------------------------------------------------------------
  // The hopper's powder level: the mass of the active spheres above the tube window and inside the hopper's
  // footprint, spread at the loose bulk density over that footprint, as a fraction of the hopper height.
  const double hopper_footprint_m2 = c.feed_length_m * c.hopper.width_m;
  auto hopper_level = [&]() {
    const double base = hopper_base_z(c), w = 0.5 * c.hopper.width_m;
    const double x_lo = c.tube_start_m, x_hi = c.tube_start_m + c.feed_length_m;
    const auto& p = sim.particles();
    double mass = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec3& x = p.position_m[i];
      if (!active[p.id[i]] || x.z < base || x.x < x_lo || x.x > x_hi || std::abs(x.y) > w) continue;
      mass += p.mass_kg[i];
    }
    return mass / (c.bulk_density_kg_m3 * hopper_footprint_m2 * c.hopper.height_m);
  };
  // Every feed_interval_s: random sequential insertion, clear of every sphere, in the band from the hopper's
  // powder level (at least 4 radii below the target) up to the target level, of at most the mass that brings the
  // level to the target and at most max_per_feed spheres, so that the hopper holds its level whatever the screw
  // draws (up to max_per_feed spheres per interval). Clearance is checked on a grid of cells 2 r_max wide.
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto feed = [&]() {
    const double base = hopper_base_z(c), h = c.hopper.height_m;
    const double rmax = c.particles.radius_max_m;
    const double level = hopper_level();
    if (level >= c.hopper.level_fraction) return;
    const double band_hi = std::min(base + c.hopper.level_fraction * h, base + h - rmax);
    const double band_lo = std::max(base + rmax, std::min(base + level * h, band_hi - 4.0 * rmax));
    if (band_hi <= band_lo) return;
    const double deficit_kg = (c.hopper.level_fraction - level) * c.bulk_density_kg_m3 * hopper_footprint_m2 * h;
    const double mean_particle_mass =
        c.particles.material.density_kg_m3 * 4.0 / 3.0 * pi * mean_cube_radius(c.particles);
    const std::size_t wanted = std::min<std::size_t>(
        c.hopper.max_per_feed, static_cast<std::size_t>(std::ceil(deficit_kg / mean_particle_mass)));
    const double w = 0.5 * c.hopper.width_m;
    const double cell = 2.0 * rmax;
    const Vec3 lo{c.tube_start_m - cell, -w - cell, band_lo - cell};
    const auto cells_along = [&](double extent) { return static_cast<std::size_t>(std::ceil(extent / cell)) + 1; };
    const std::size_t nx = cells_along(c.feed_length_m + 2.0 * cell), ny = cells_along(2.0 * w + 2.0 * cell),
                      nz = cells_along(band_hi - band_lo + 2.0 * cell);
    std::vector<std::vector<std::pair<Vec3, double>>> grid(nx * ny * nz);
    auto cell_of = [&](const Vec3& x, std::size_t& ix, std::size_t& iy, std::size_t& iz) {
      const double fx = (x.x - lo.x) / cell, fy = (x.y - lo.y) / cell, fz = (x.z - lo.z) / cell;
      if (fx < 0.0 || fy < 0.0 || fz < 0.0) return false;
      ix = static_cast<std::size_t>(fx), iy = static_cast<std::size_t>(fy), iz = static_cast<std::size_t>(fz);
      return ix < nx && iy < ny && iz < nz;
    };
    const auto& p = sim.particles();
    for (std::size_t i = 0; i < p.size(); ++i) {
      std::size_t ix = 0, iy = 0, iz = 0;
      if (!active[p.id[i]] || !cell_of(p.position_m[i], ix, iy, iz)) continue;
      grid[(iz * ny + iy) * nx + ix].emplace_back(p.position_m[i], p.radius_m[i]);
    }
    std::size_t inserted = 0;
    const std::size_t attempts = 30 * c.hopper.max_per_feed;
    for (std::size_t a = 0; a < attempts && inserted < wanted; ++a) {
      const double radius =
          c.particles.radius_min_m + (c.particles.radius_max_m - c.particles.radius_min_m) * unit(rng);
      const Vec3 centre{c.tube_start_m + radius + (c.feed_length_m - 2.0 * radius) * unit(rng),
                        -w + radius + (2.0 * (w - radius)) * unit(rng), band_lo + (band_hi - band_lo) * unit(rng)};
      std::size_t ix = 0, iy = 0, iz = 0;
      cell_of(centre, ix, iy, iz);  // inside the grid: the grid spans the band with a cell of margin
      bool clear = true;
      for (std::size_t jz = iz - 1; jz <= iz + 1 && clear; ++jz)
        for (std::size_t jy = iy - 1; jy <= iy + 1 && clear; ++jy)
          for (std::size_t jx = ix - 1; jx <= ix + 1 && clear; ++jx)
            for (const auto& [other, other_radius] : grid[(jz * ny + jy) * nx + jx]) {
              const double gap = other_radius + radius;
              if (norm2(other - centre) < gap * gap) {
                clear = false;
                break;
              }
            }
      if (!clear) continue;
      grid[(iz * ny + iy) * nx + ix].emplace_back(centre, radius);
      ++inserted;
      const std::uint32_t id = sim.add_particle(centre, Vec3{}, radius, particle_material);
      register_insert(id, sim.particles().mass_kg.back());
    }
  };

  // A sphere that left the conveyor: discharged now (ledger, residence time, out of every measurement); deleted
  // from the engine at the next flush, together with the others (one neighbour-list rebuild for all of them).
  auto discharge = [&](std::size_t i) {
    const auto& p = sim.particles();
    const std::uint32_t id = p.id[i];
    active[id] = 0;
    const double residence = sim.time_s() - entry_time[id];
    result.residence_time_mean_s += residence;  // sums for now
    result.residence_time_sd_s += residence * residence;
    ++result.residence_count;
    result.ledger.record_discharge(p.mass_kg[i]);
    to_remove.push_back(id);
  };
  auto flush_removals = [&]() {
    if (to_remove.empty()) return;
    sim.remove_particles(to_remove);
    to_remove.clear();
  };

  // --- pre-fill (full) -------------------------------------------------------------------------------------------
  // Spheres on an FCC lattice of nearest-neighbour distance 2 r_max (1 + gap), each site jittered by at most
  // gap·r_max (so no two spheres can touch), kept where the sphere lies in the tube (or the hopper column) and at
  // least 1 % of its radius clear of every wall (screw, tube with its window, end plate, hopper). The conveying
  // pitches (bins of one lead from the end of the feed section) are filled bottom-up, lowest sites first, until
  // each bin holds its share of prefill_fill_level · ρ_b · V_free (to within half a sphere); the loosest gap of a
  // short list that holds the fill is used. The feed section and the hopper below the factory's band get every
  // site of a loose lattice (gap 0.1: solid fraction 0.74/1.1³ = 0.56 inside, about a poured bed's), i.e. the
  // hopper is charged as a flood-fed screw's is.
  auto prefill = [&]() {
    const double rmax = c.particles.radius_max_m, rmin = c.particles.radius_min_m;
    const double x_feed = c.tube_start_m + c.feed_length_m, x_end = c.tube_end_m;
    const double w = 0.5 * c.hopper.width_m;
    const double z_charge_top = hopper_base_z(c) + c.hopper.height_m - 5.0 * rmax;  // the factory's band starts here
    struct Site {
      Vec3 x;
      double r = 0.0, mass = 0.0;
    };
    std::vector<WallContact> scratch;
    auto clear_of_walls = [&](const Vec3& q, double radius) {
      for (std::size_t wall = 0; wall < sim.wall_count(); ++wall) {
        scratch.clear();
        sim.wall(wall).find_contacts(q, radius, 0.05 * radius, scratch);
        for (const WallContact& contact : scratch) {
          if (contact.distance < 1.01 * radius) return false;
        }
      }
      return true;
    };
    // Sites of one lattice in [x_lo, x_hi] (centres), inside the tube or (with hopper) the hopper column.
    auto lattice = [&](double gap, double x_lo, double x_hi, bool hopper, std::uint64_t stream) {
      std::mt19937_64 site_rng(c.seed * 0x9E3779B97F4A7C15ull + stream);
      std::uniform_real_distribution<double> u(-1.0, 1.0);
      const double a = 2.0 * rmax * (1.0 + gap), cube = a * std::sqrt(2.0);
      const double jitter = gap * rmax / std::sqrt(3.0) * (1.0 - 1e-9);
      const double z_hi = hopper ? z_charge_top : r_tube;
      const double y_hi = r_tube;
      const std::array<Vec3, 4> basis{Vec3{0, 0, 0}, Vec3{0.5, 0.5, 0}, Vec3{0.5, 0, 0.5}, Vec3{0, 0.5, 0.5}};
      std::vector<Site> out;
      const auto nx = static_cast<long>(std::ceil((x_hi - x_lo) / cube)) + 1;
      const auto ny = static_cast<long>(std::ceil(2.0 * y_hi / cube)) + 1;
      const auto nz = static_cast<long>(std::ceil((z_hi + r_tube) / cube)) + 1;
      for (long iz = 0; iz < nz; ++iz) {
        for (long iy = 0; iy < ny; ++iy) {
          for (long ix = 0; ix < nx; ++ix) {
            for (const Vec3& b : basis) {
              Vec3 q{x_lo + (static_cast<double>(ix) + b.x) * cube, -y_hi + (static_cast<double>(iy) + b.y) * cube,
                     -r_tube + (static_cast<double>(iz) + b.z) * cube};
              q += Vec3{u(site_rng), u(site_rng), u(site_rng)} * jitter;  // always three draws: same sites per seed
              const double radius = rmin + (rmax - rmin) * 0.5 * (1.0 + u(site_rng));
              if (q.x < x_lo || q.x > x_hi) continue;
              const bool in_tube = std::hypot(q.y, q.z) <= r_tube - 1.01 * radius;
              const bool in_hopper = hopper && q.z > 0.0 && q.z <= z_charge_top && std::abs(q.y) <= w - 1.01 * radius;
              if (!in_tube && !in_hopper) continue;
              if (!clear_of_walls(q, radius)) continue;
              out.push_back({q, radius, c.particles.material.density_kg_m3 * 4.0 / 3.0 * pi * radius * radius * radius});
            }
          }
        }
      }
      return out;
    };
    // Conveying bins: one lead each from the end of the feed section (the last one may be shorter).
    const auto nbins = static_cast<std::size_t>(std::ceil((x_end - x_feed) / lead(c) - 1e-9));
    std::vector<double> target(nbins);
    for (std::size_t k = 0; k < nbins; ++k) {
      const double length = std::min(lead(c), x_end - (x_feed + static_cast<double>(k) * lead(c)));
      target[k] = c.prefill_fill_level * c.bulk_density_kg_m3 * free_volume_per_pitch * length / lead(c);
    }
    auto bin_of = [&](const Site& site) {
      return std::min(nbins - 1, static_cast<std::size_t>(std::floor((site.x.x - x_feed) / lead(c))));
    };
    std::vector<Site> chosen;
    double best_fill = 0.0;
    bool filled = false;
    for (double gap : {0.10, 0.07, 0.05, 0.035, 0.025, 0.015, 0.01}) {
      std::vector<Site> sites = lattice(gap, x_feed + rmax, x_end - rmax, false, 1);
      std::stable_sort(sites.begin(), sites.end(), [](const Site& p1, const Site& p2) { return p1.x.z < p2.x.z; });
      std::vector<double> mass(nbins, 0.0);
      std::vector<Site> take;
      for (const Site& site : sites) {
        const std::size_t k = bin_of(site);
        if (mass[k] + 0.5 * site.mass > target[k]) continue;  // this bin is full (to within half a sphere)
        mass[k] += site.mass;
        take.push_back(site);
      }
      double worst = std::numeric_limits<double>::infinity();
      bool ok = true;
      for (std::size_t k = 0; k < nbins; ++k) {
        worst = std::min(worst, mass[k] / target[k] * c.prefill_fill_level);
        if (mass[k] + 0.5 * 4.0 / 3.0 * pi * rmax * rmax * rmax * c.particles.material.density_kg_m3 < target[k]) ok = false;
      }
      best_fill = std::max(best_fill, worst);
      if (ok) {
        chosen = std::move(take);
        result.prefill_gap_ratio = gap;
        filled = true;
        break;
      }
    }
    if (!filled) {
      throw InputError("conveyor case: prefill.fill_level", "fill ratio " + format_value(c.prefill_fill_level) +
                                                               " does not fit the pre-fill lattice",
                       "give at most " + format_value(best_fill) +
                           " (reached by the densest lattice, spheres 1 % of a diameter apart, in every pitch)");
    }
    const std::vector<Site> charge = lattice(0.10, c.tube_start_m, x_feed - rmax, true, 2);
    for (const std::vector<Site>* group : std::array<const std::vector<Site>*, 2>{&charge, &chosen}) {
      for (const Site& site : *group) {
        const std::uint32_t id = add_particle_clear_of_walls(sim, site.x, Vec3{}, site.r, particle_material);
        register_insert(id, sim.particles().mass_kg.back());
      }
    }
    result.prefill_count = charge.size() + chosen.size();
    const auto section = axial_holdup_kg(sim.particles(), origin, axis, section_lo, section_hi - section_lo, 1, &active);
    result.prefill_fill_ratio = section[0] / (c.bulk_density_kg_m3 * free_volume_per_pitch * section_pitches);
  };
  if (!periodic && !resuming && c.prefill_fill_level > 0.0) prefill();

  if (!periodic && !resuming) feed();  // the engine needs particles to choose its time step
  if (!resuming && sim.particles().size() == 0) {
    throw InputError("conveyor case: particles", "the factory could not place any particle in the hopper",
                     "check the hopper size against the particle radius");
  }
  if (!resuming) sim.initialize();
  double t0 = sim.time_s();
  double t_end = t0 + c.duration_s;  // moves on when the run is extended (run.min_steady_revolutions)

  // Window accumulators.
  double window_start = t0, window_flow = 0.0, window_torque = 0.0, window_time = 0.0;
  // Full conveyor: the sample window is made a whole fraction of the revolution (the nearest one to the card's
  // interval), so that the revolution-synchronous batches consist of whole windows.
  const double revolution_s = 60.0 / c.speed_rpm;
  const double sample_interval =
      periodic ? c.sample_interval_s
               : revolution_s / std::max(1.0, std::round(revolution_s / c.sample_interval_s));
  result.sample_interval_s = sample_interval;
  double next_window = t0 + sample_interval, next_output = t0, next_feed = t0 + c.hopper.feed_interval_s;
  std::size_t output_index = 0;
  double last_output_time = -std::numeric_limits<double>::infinity();

  // --- restart state (everything the driver remembers besides the engine's checkpoint) --------------------------
  const std::string engine_file = "engine.ckpt", state_file = "conveyor.state";
  // A restart point is the PAIR engine.ckpt + conveyor.state, published as one directory: both files are written
  // into a fresh staging directory beside `dir`, which then replaces `dir` in one atomic step
  // (auger::publish_directory). A kill at any moment leaves either the previous complete pair or the new one, plus
  // at most a staging leftover that recover_directory removes (docs/reliability.md, "Kill and resume").
  auto save_state = [&](const std::string& dir) {
    (void)recover_directory(dir);
    const std::filesystem::path staging = make_staging_directory(dir);
    try {
      sim.write_checkpoint((staging / engine_file).string());
      StateWriter w;
      w.text(state_magic, std::to_string(state_version));
      w.text("case", c.name.empty() ? std::string("-") : c.name);
      w.field("time", sim.time_s());
      w.field("steps", static_cast<std::uint64_t>(result.steps));
      w.field("t0", t0);
      w.field("time_step", result.time_step_s);
      w.field("t_end", t_end);
      w.field("extensions", static_cast<std::uint64_t>(result.extensions));
      w.field("achieved_fill_level", result.achieved_fill_level);
      w.field("window_start", window_start);
      w.field("window_flow", window_flow);
      w.field("window_torque", window_torque);
      w.field("window_time", window_time);
      w.field("next_window", next_window);
      w.field("next_output", next_output);
      w.field("next_feed", next_feed);
      w.field("output_index", static_cast<std::uint64_t>(output_index));
      w.field("last_output_time", last_output_time);
      w.field("residence_sum", result.residence_time_mean_s);
      w.field("residence_sum2", result.residence_time_sd_s);
      w.field("residence_count", result.residence_count);
      w.field("ledger_inserted_count", result.ledger.inserted_count());
      w.field("ledger_discharged_count", result.ledger.discharged_count());
      w.field("ledger_inserted_mass", result.ledger.inserted_mass_kg());
      w.field("ledger_discharged_mass", result.ledger.discharged_mass_kg());
      w.field("ledger_checks", static_cast<std::uint64_t>(result.ledger.checks()));
      std::ostringstream rng_text;
      rng_text << rng;
      w.text("rng", rng_text.str());
      auto put_u = [](std::ostream& o, auto v) { o << static_cast<std::uint64_t>(v); };
      auto put_d = [](std::ostream& o, double v) { o << StateWriter::hex(v); };
      w.list("active", active, put_u);
      w.list("entry_time", entry_time, put_d);
      w.field("prefill_count", static_cast<std::uint64_t>(result.prefill_count));
      w.field("prefill_fill_ratio", result.prefill_fill_ratio);
      w.field("prefill_gap_ratio", result.prefill_gap_ratio);
      for (const CrossingCounter* counter : {&discharge_sensor, &backflow_sensor}) {
        const CrossingCounter::State cs = counter->state();
        w.list("sensor_last", cs.last, [](std::ostream& o, const Vec3& v) {
          o << StateWriter::hex(v.x) << ' ' << StateWriter::hex(v.y) << ' ' << StateWriter::hex(v.z);
        });
        w.list("sensor_tracked", cs.tracked, put_u);
        w.field("sensor_counts", cs.forward_count);
        w.field("sensor_counts_back", cs.backward_count);
        w.field("sensor_mass", cs.forward_mass);
        w.field("sensor_mass_back", cs.backward_mass);
        w.field("sensor_window", cs.window_forward);
        w.field("sensor_window_back", cs.window_backward);
      }
      w.list("samples", result.samples, [](std::ostream& o, const FlowSample& f) {
        for (double v : {f.time_s, f.mass_flow_kg_s, f.forward_kg_s, f.backward_kg_s, f.backflow_kg_s,
                         f.axial_velocity_m_s, f.holdup_kg, f.fill_ratio, f.load_torque_nm, f.drive_power_w,
                         f.kinetic_energy_j, f.mean_overlap_ratio, f.max_overlap_ratio, f.hopper_level}) {
          o << StateWriter::hex(v) << ' ';
        }
        o << f.contact_count << ' ' << f.particle_count;
      });
      w.text("end", "1");
      write_file_atomic(staging / state_file, w.str());
      publish_directory(staging, dir);
    } catch (...) {
      std::error_code ignored;
      std::filesystem::remove_all(staging, ignored);  // the previous restart point stays as it was
      throw;
    }
  };
  auto load_state = [&](const std::string& dir) {
    (void)recover_directory(dir);  // a kill while publishing: staging leftovers are never read
    const std::filesystem::path path = std::filesystem::path(dir) / state_file;
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      throw IoError("cannot read the conveyor restart state '" + path.string() +
                    "'; give the directory a run with --checkpoint-every wrote");
    }
    std::ostringstream text;
    text << in.rdbuf();
    StateReader r(text.str(), path.string());
    r.expect(state_magic);
    const std::string version = r.word();
    if (version == "1") {
      throw IoError("conveyor restart state '" + path.string() +
                    "' has format version 1 (discharged spheres parked on a lattice); this build deletes them and "
                    "reads version " + std::to_string(state_version) +
                    " only: rerun the case from the start (without --resume)");
    }
    if (version != std::to_string(state_version) && version != "3") r.fail("unknown version '" + version + "'");
    r.expect("case");
    const std::string state_case = r.rest_of_line();
    if (state_case != (c.name.empty() ? std::string("-") : c.name)) {
      throw InputError("resume: " + path.string(),
                       "the checkpoint is of case '" + state_case + "', not '" + c.name + "'",
                       "resume with the case card (and --set options) that wrote it");
    }
    constexpr std::size_t big = std::size_t{1} << 32;
    const double time = r.real("time");
    r.expect("steps");
    result.steps = r.count(std::numeric_limits<std::size_t>::max() / 2);
    t0 = r.real("t0");
    result.time_step_s = r.real("time_step");
    t_end = t0 + c.duration_s;
    if (version != "3") {
      t_end = std::max(t_end, r.real("t_end"));  // a longer run.duration_s lengthens a resumed run
      r.expect("extensions");
      result.extensions = r.count(big);
    }
    result.achieved_fill_level = r.real("achieved_fill_level");
    window_start = r.real("window_start");
    window_flow = r.real("window_flow");
    window_torque = r.real("window_torque");
    window_time = r.real("window_time");
    next_window = r.real("next_window");
    next_output = r.real("next_output");
    next_feed = r.real("next_feed");
    r.expect("output_index");
    output_index = r.count(big);
    last_output_time = r.real("last_output_time");
    result.residence_time_mean_s = r.real("residence_sum");
    result.residence_time_sd_s = r.real("residence_sum2");
    r.expect("residence_count");
    result.residence_count = r.integer();
    r.expect("ledger_inserted_count");
    const std::int64_t ic = r.integer();
    r.expect("ledger_discharged_count");
    const std::int64_t dc = r.integer();
    const double im = r.real("ledger_inserted_mass");
    const double dm = r.real("ledger_discharged_mass");
    r.expect("ledger_checks");
    const std::size_t checks = r.count(big);
    result.ledger.restore(ic, dc, im, dm, checks);
    r.expect("rng");
    std::istringstream rng_text(r.rest_of_line());
    rng_text >> rng;
    if (!rng_text) r.fail("the random generator state is unreadable");
    auto read_u = [&](auto& v, const char* name) {
      r.expect(name);
      v.resize(r.count(big));
      using T = typename std::remove_reference_t<decltype(v)>::value_type;
      for (auto& x : v) x = static_cast<T>(r.count(std::numeric_limits<std::uint32_t>::max()));
    };
    auto read_d = [&](std::vector<double>& v, const char* name) {
      r.expect(name);
      v.resize(r.count(big));
      for (auto& x : v) x = r.real();
    };
    read_u(active, "active");
    read_d(entry_time, "entry_time");
    if (entry_time.size() != active.size()) r.fail("entry times and in-system flags differ in length");
    r.expect("prefill_count");
    result.prefill_count = r.count(big);
    result.prefill_fill_ratio = r.real("prefill_fill_ratio");
    result.prefill_gap_ratio = r.real("prefill_gap_ratio");
    for (CrossingCounter* counter : {&discharge_sensor, &backflow_sensor}) {
      CrossingCounter::State cs;
      r.expect("sensor_last");
      cs.last.resize(r.count(big));
      for (auto& v : cs.last) v = Vec3{r.real(), r.real(), r.real()};
      read_u(cs.tracked, "sensor_tracked");
      r.expect("sensor_counts");
      cs.forward_count = r.integer();
      r.expect("sensor_counts_back");
      cs.backward_count = r.integer();
      cs.forward_mass = r.real("sensor_mass");
      cs.backward_mass = r.real("sensor_mass_back");
      cs.window_forward = r.real("sensor_window");
      cs.window_backward = r.real("sensor_window_back");
      counter->restore(cs);
    }
    r.expect("samples");
    result.samples.resize(r.count(big));
    for (auto& f : result.samples) {
      for (double* v : {&f.time_s, &f.mass_flow_kg_s, &f.forward_kg_s, &f.backward_kg_s, &f.backflow_kg_s,
                        &f.axial_velocity_m_s, &f.holdup_kg, &f.fill_ratio, &f.load_torque_nm, &f.drive_power_w,
                        &f.kinetic_energy_j, &f.mean_overlap_ratio, &f.max_overlap_ratio, &f.hopper_level}) {
        *v = r.real();
      }
      f.contact_count = r.integer();
      f.particle_count = r.integer();
    }
    r.expect("end");
    sim.read_checkpoint((std::filesystem::path(dir) / engine_file).string());
    if (sim.time_s() != time) {
      r.fail("its time " + format_value(time) + " s differs from the engine checkpoint's " +
             format_value(sim.time_s()) + " s (written by different runs)");
    }
    for (std::uint32_t id : sim.particles().id) {
      if (id >= active.size() || !active[id]) r.fail("particle id " + std::to_string(id) + " is not flagged in the system");
    }
  };
  if (resuming) {
    load_state(control.resume_dir);
    result.resumed_at_s = sim.time_s();
  }
  result.time_step_s = sim.time_step_s();
  // One member of every sample so far, in time order.
  auto series = [&](auto member) {
    std::vector<double> v;
    v.reserve(result.samples.size());
    for (const auto& s : result.samples) v.push_back(member(s));
    return v;
  };
  auto sample_time = [](const FlowSample& s) { return s.time_s; };
  // The steady-state analysis of the mass flow so far: the extension's test and the run's result. Full conveyor:
  // the discharge pulsates once per revolution (the flight end passing the outlet), so batches are whole
  // revolutions (cycle means, conveyor_statistics.hpp); the periodic slice has no such forcing at its flux average
  // and keeps MSER-5 + batch means of the samples.
  auto mass_flow_estimate = [&]() {
    const std::vector<double> flow = series([](const FlowSample& s) { return s.mass_flow_kg_s; });
    const std::vector<double> times = series(sample_time);
    return periodic ? steady_state_mean(flow, times, c.batches, c.confidence)
                    : cycle_steady_state_mean(flow, times, t0, 60.0 / c.speed_rpm, c.batches, c.confidence);
  };
  // The extension's cap (run.min_steady_revolutions, run.max_duration_s).
  const double t_cap = t0 + (c.max_duration_s > 0.0 ? c.max_duration_s : 2.0 * c.duration_s);
  std::size_t checkpoints_written = 0;
  auto in_system = [&](std::int64_t& count, double& mass) {
    count = 0;
    mass = 0.0;
    const auto& p = sim.particles();
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!active[p.id[i]]) continue;
      ++count;
      mass += p.mass_kg[i];
    }
  };
  auto output = [&]() {
    last_output_time = sim.time_s();
    std::int64_t count = 0;
    double mass = 0.0;
    in_system(count, mass);
    result.ledger.check(count, mass, sim.time_s());
    if (observer.on_output) {
      ConveyorFrame frame;
      frame.time_s = sim.time_s();
      frame.run_start_s = t0;
      frame.index = output_index;
      frame.particles = &sim.particles();
      frame.active_by_id = &active;
      frame.screw = screw;
      frame.last_sample = result.samples.empty() ? nullptr : &result.samples.back();
      observer.on_output(frame);
    }
    ++output_index;
  };
  if (!resuming) {
    output();
    next_output = t0 + c.output_interval_s;
  }

  const double exit_x = removal_x(c), exit_z = removal_z(c);
  ProgressStage run_progress(control.progress, "run", "s", t_end - t0, sim.time_s() - t0);
  std::string run_detail;                          // the last window's figures
  constexpr std::size_t kProgressEverySteps = 32;  // the renderers throttle by wall time; this bounds the calls
  for (;;) {
    while (sim.time_s() < t_end - 1e-12) {
      sim.step();
      ++result.steps;
      if (run_progress.active() && result.steps % kProgressEverySteps == 0) {
        run_progress.update(sim.time_s() - t0, run_detail);
      }
      const double dt = sim.time_step_s();
      const auto& p = sim.particles();
      if (!periodic) {
        for (std::size_t i = 0; i < p.size(); ++i) {
          if (!active[p.id[i]]) continue;  // discharged, waiting for the flush
          const Vec3& x = p.position_m[i];
          if (x.x > exit_x || x.z < exit_z) discharge(i);
        }
      }
      discharge_sensor.update(p, &active);
      backflow_sensor.update(p, &active);
      if (periodic) window_flow += direction * periodic_mass_flow_rate(p, axis, periodic_length(c)) * dt;
      window_torque += axial_torque_nm(sim.wall_loads()[screw_index], origin, axis) * dt;
      window_time += dt;

      if (sim.time_s() >= next_window - 1e-12) {
        FlowSample s;
        s.time_s = sim.time_s();
        const double span = sim.time_s() - window_start;
        const auto crossings = discharge_sensor.take_window();
        const auto back = backflow_sensor.take_window();
        const double fwd = direction > 0 ? crossings.forward_kg : crossings.backward_kg;
        const double bwd = direction > 0 ? crossings.backward_kg : crossings.forward_kg;
        s.forward_kg_s = fwd / span;
        s.backward_kg_s = bwd / span;
        s.mass_flow_kg_s = periodic ? window_flow / window_time : (fwd - bwd) / span;
        const double back_against =
            direction > 0 ? back.backward_kg - back.forward_kg : back.forward_kg - back.backward_kg;
        s.backflow_kg_s = back_against / span;
        s.axial_velocity_m_s =
            direction * mass_weighted_axial_velocity(p, origin, axis, section_lo, section_hi, &active);
        const auto holdup = axial_holdup_kg(p, origin, axis, section_lo, section_hi - section_lo, 1, &active);
        s.holdup_kg = holdup[0];
        s.fill_ratio = s.holdup_kg / (c.bulk_density_kg_m3 * free_volume_per_pitch * section_pitches);
        s.load_torque_nm = window_torque / window_time;
        s.drive_power_w = -s.load_torque_nm * omega;
        for (std::size_t i = 0; i < p.size(); ++i) {
          if (!active[p.id[i]]) continue;
          ++s.particle_count;
          s.kinetic_energy_j += 0.5 * p.mass_kg[i] * norm2(p.velocity_m_s[i]) +
                                0.5 * p.inertia_kg_m2[i] * norm2(p.angular_velocity_rad_s[i]);
        }
        s.contact_count = static_cast<std::int64_t>(sim.active_contacts());
        if (!periodic) s.hopper_level = hopper_level();
        const OverlapStatistics overlaps =
            conveyor_overlaps(p, active, *screw, r_tube, periodic ? -inf_length : c.tube_start_m,
                              periodic ? inf_length : c.tube_end_m, periodic ? periodic_length(c) : 0.0, tube_shell);
        s.mean_overlap_ratio = overlaps.mean_ratio;
        s.max_overlap_ratio = overlaps.max_ratio;
        result.samples.push_back(s);
        if (run_progress.active()) {
          char detail[128];
          std::snprintf(detail, sizeof detail, "mass flow %.4g kg/s, fill ratio %.3g, %lld spheres", s.mass_flow_kg_s,
                        s.fill_ratio, static_cast<long long>(s.particle_count));
          run_detail = detail;
        }
        window_start = sim.time_s();
        window_flow = window_torque = window_time = 0.0;
        next_window += sample_interval;
        flush_removals();
      }
      bool output_now = false;
      if (sim.time_s() >= next_output - 1e-12) {
        output();
        next_output += c.output_interval_s;
        output_now = true;
      }
      if (!periodic && sim.time_s() >= next_feed - 1e-12) {
        flush_removals();  // the feed's new spheres make the engine rebuild its list anyway
        feed();
        next_feed += c.hopper.feed_interval_s;
      }
      if (output_now && control.checkpoint_every > 0 && (output_index - 1) % control.checkpoint_every == 0 &&
          sim.time_s() < t_end - 1e-12) {
        flush_removals();  // the state file keeps no list of spheres waiting for deletion
        save_state(control.checkpoint_dir);
        // Continue from the checkpoint just written, exactly as a resumed run does (the engine rebuilds its
        // neighbour list on reading), so that an interrupted and resumed run repeats this one bit for bit.
        sim.read_checkpoint((std::filesystem::path(control.checkpoint_dir) / engine_file).string());
        ++checkpoints_written;
        if (control.stop_after_checkpoints > 0 && checkpoints_written >= control.stop_after_checkpoints) {
          result.interrupted = true;
          result.simulated_time_s = sim.time_s() - t0;
          result.particles_total = sim.particles().size();
          return result;
        }
      }
    }
    // Extension: too few steady revolutions after the cut at t_end: go on by the missing ones (whole revolutions).
    if (periodic || c.min_steady_revolutions <= 0.0 || t_end >= t_cap - 1e-12) break;
    const SteadyStateEstimate so_far = mass_flow_estimate();
    const double missing = c.min_steady_revolutions - static_cast<double>(so_far.cycles - so_far.warmup_cycles);
    if (missing <= 0.0) break;
    t_end = std::min(t_cap, t_end + std::ceil(missing - 1e-9) * 60.0 / c.speed_rpm);
    ++result.extensions;
    run_progress.extend_total(t_end - t0);
  }
  if (sim.time_s() > last_output_time) output();
  run_progress.finish(run_detail);

  // --- steady state ----------------------------------------------------------------------------------------------
  result.revolution_period_s = 60.0 / c.speed_rpm;
  const double period = result.revolution_period_s;
  result.mass_flow = mass_flow_estimate();
  const std::vector<double> times = series(sample_time);
  result.mass_flow_kg_s = result.mass_flow.estimate.mean;
  result.mass_flow_ci_kg_s = result.mass_flow.estimate.half_width;
  result.steady_start_s = result.mass_flow.steady_start_time_s;
  const std::size_t first = result.mass_flow.warmup_samples;
  auto steady = [&](auto member) {
    SteadyValue out;
    if (!periodic) {
      const auto e =
          cycle_batch_means(series(member), times, t0, period, result.mass_flow.warmup_cycles, c.batches, c.confidence);
      out.mean = e.mean;
      out.ci_half_width = e.half_width;
      return out;
    }
    std::vector<double> v;
    for (std::size_t k = first; k < result.samples.size(); ++k) v.push_back(member(result.samples[k]));
    if (v.size() >= 2) {
      const std::size_t k = v.size() >= 2 * c.batches ? c.batches : std::max<std::size_t>(2, v.size() / 2);
      const auto e = batch_means(v, k, c.confidence);
      out.mean = e.mean;
      out.ci_half_width = e.half_width;
    } else if (!v.empty()) {
      out.mean = v.front();
      out.ci_half_width = std::numeric_limits<double>::infinity();
    }
    return out;
  };
  result.fill_ratio = steady([](const FlowSample& s) { return s.fill_ratio; });
  result.axial_velocity_m_s = steady([](const FlowSample& s) { return s.axial_velocity_m_s; });
  result.backflow_kg_s = steady([](const FlowSample& s) { return s.backflow_kg_s; });
  const SteadyValue load = steady([](const FlowSample& s) { return s.load_torque_nm; });
  result.load_torque_nm = load.mean;
  // Drive torque in the sense of rotation: −(load torque)·sign(ω), positive when the particles resist.
  const double sense = omega >= 0.0 ? 1.0 : -1.0;
  result.torque_nm = {-load.mean * sense, load.ci_half_width};
  result.power_w = steady([](const FlowSample& s) { return s.drive_power_w; });
  result.hopper_level = steady([](const FlowSample& s) { return s.hopper_level; });
  result.hopper_level_min = first < result.samples.size() ? result.samples[first].hopper_level : 0.0;
  for (std::size_t k = first; k < result.samples.size(); ++k) {
    result.mean_overlap_ratio += result.samples[k].mean_overlap_ratio;
    result.max_overlap_ratio = std::max(result.max_overlap_ratio, result.samples[k].max_overlap_ratio);
    result.hopper_level_min = std::min(result.hopper_level_min, result.samples[k].hopper_level);
  }
  if (result.samples.size() > first) result.mean_overlap_ratio /= static_cast<double>(result.samples.size() - first);

  const auto& p = sim.particles();
  result.holdup_per_pitch_kg = axial_holdup_kg(p, origin, axis, bins_start, lead(c), bins, &active);
  for (double m : result.holdup_per_pitch_kg) {
    result.fill_ratio_per_pitch.push_back(m / (c.bulk_density_kg_m3 * free_volume_per_pitch));
  }
  if (result.residence_count > 0) {
    const double n = static_cast<double>(result.residence_count);
    const double mean = result.residence_time_mean_s / n;
    const double var = n > 1 ? std::max(0.0, (result.residence_time_sd_s - n * mean * mean) / (n - 1.0)) : 0.0;
    result.residence_time_mean_s = mean;
    result.residence_time_sd_s = std::sqrt(var);
  } else {
    result.residence_time_mean_s = std::numeric_limits<double>::quiet_NaN();  // none discharged (null in JSON)
    result.residence_time_sd_s = std::numeric_limits<double>::quiet_NaN();
  }
  in_system(result.in_system_count, result.in_system_mass_kg);
  result.plug_flow_bound_kg_s = plug_flow_bound_kg_s(c);
  result.simulated_time_s = sim.time_s() - t0;
  result.particles_total = p.size();
  return result;
}

}  // namespace auger::dem
