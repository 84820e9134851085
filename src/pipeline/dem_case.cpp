// DEM case cards: schemas, loading, running with VTK frames and the run record, density search output.
#include "auger/pipeline/dem_case.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>
#include <mutex>
#include <system_error>
#include <thread>

#include "auger/core/atomic_file.hpp"
#include "auger/core/error.hpp"
#include "auger/core/math.hpp"
#include "auger/core/progress.hpp"
#include "auger/core/text.hpp"
#include "auger/dem/contact/registry.hpp"
#include "auger/io/atomic_file.hpp"
#include "auger/io/chart.hpp"
#include "auger/io/csv.hpp"
#include "auger/io/vtk_writer.hpp"

namespace auger::pipeline {

namespace {
constexpr double inf = std::numeric_limits<double>::infinity();

/// The default law of a slot: the first row of its registry table.
template <class Law>
std::string law_default() {
  return std::string(dem::contact::law_table<Law>().front().name);
}

io::TableSpec pair_spec(const std::string& name, const std::string& doc) {
  io::TableSpec t(name, doc);
  t.real("restitution", "", 0.5, 1e-3, 1.0, "coefficient of restitution e")
      .real("friction", "", 0.5, 0.0, 10.0, "static (Coulomb) friction coefficient")
      .real("rolling_friction", "", 0.0, 0.0, 1.0, "rolling friction coefficient (dimensionless)")
      .real("surface_energy_j_m2", "J/m^2", 0.0, 0.0, 100.0, "JKR surface energy per surface (needs model.normal = jkr)")
      .real("rolling_damping_ratio", "", 0.3, 0.0, 10.0, "EPSD viscous rolling damping ratio");
  return t;
}

io::TableSpec make_geometry_spec() {
  io::TableSpec root("", "A conveyor geometry card: screw, tube, feed section and operating range (SI units).");
  root.string("name", std::nullopt, {}, "name of the geometry").string("description", std::string{}, {}, "in words");
  io::TableSpec s("screw", "the rotating helicoid screw (see include/auger/dem/helicoid.hpp)", false, true);
  s.real("pitch_m", "m", std::nullopt, 1e-4, 10.0, "lead of each flight (axial advance per revolution)")
      .real("shaft_diameter_m", "m", std::nullopt, 1e-4, 10.0, "shaft outer diameter = flight inner diameter")
      .real("flight_outer_diameter_m", "m", std::nullopt, 1e-4, 10.0, "flight outer diameter")
      .real("flight_thickness_m", "m", 0.003, 1e-5, 1.0, "flight thickness along the axis")
      .real("flight_start_m", "m", 0.0, -100.0, 100.0, "axial start of the flight solid")
      .real("flight_end_m", "m", 1.0, -100.0, 100.0, "axial end of the flight solid")
      .string("handedness", "right", {"right", "left"}, "hand of the helix")
      .integer("starts", 1, 1, 4, "number of flights")
      .real("phase_rad", "rad", 0.0, -100.0, 100.0, "body angle of the first flight's leading end face")
      .real("shaft_start_m", "m", 0.0, -100.0, 100.0, "axial start of the shaft")
      .real("shaft_end_m", "m", 1.0, -100.0, 100.0, "axial end of the shaft")
      .boolean("shaft_end_caps", true, "shaft end discs are contact surfaces")
      .reals("axis_origin_m", "m", std::vector<double>{0.0, 0.0, 0.0}, -100.0, 100.0, "a point on the rotation axis")
      .reals("axis_direction", "", std::vector<double>{1.0, 0.0, 0.0}, -1.0, 1.0, "rotation axis direction")
      .reals("reference_direction", "", std::vector<double>{0.0, 1.0, 0.0}, -1.0, 1.0, "body angle-0 direction");
  root.table(s);
  io::TableSpec t("tube", "the trough / tube around the screw", false, true);
  t.real("inner_diameter_m", "m", std::nullopt, 1e-4, 10.0, "inner diameter")
      .real("start_m", "m", 0.0, -100.0, 100.0, "axial start (inlet end plate)")
      .real("end_m", "m", 1.0, -100.0, 100.0, "axial end (open discharge, mass-flow sensor)");
  root.table(t);
  io::TableSpec f("feed", "the feed section under the hopper inlet");
  f.real("feed_length_m", "m", 0.5, 1e-3, 100.0, "length of the inlet opening from the tube start");
  root.table(f);
  io::TableSpec o("operation", "conveying direction and speeds");
  o.string("conveying_direction", "+axis", {"+axis", "-axis"}, "direction the screw moves the material")
      .reals("speeds_rpm", "r/min", std::vector<double>{}, 0.0, 1e4, "speeds of the study's verification runs")
      .real("calibration_speed_rpm", "r/min", 100.0, 0.0, 1e4, "speed of the calibration runs (the default speed)")
      .real("speed_min_rpm", "r/min", 0.0, 0.0, 1e4, "operating range, lower end")
      .real("speed_max_rpm", "r/min", 1e4, 0.0, 1e4, "operating range, upper end");
  root.table(o);
  return root;
}

io::TableSpec make_material_spec() {
  io::TableSpec root("", "A DEM material card: particle and wall materials, pair coefficients, contact model.");
  root.string("name", std::nullopt, {}, "name of the material").string("description", std::string{}, {}, "in words")
      .real("bulk_density_kg_m3", "kg/m^3", 500.13, 1.0, 1e5,
            "measured bulk density: the density calibration target and the reference of the fill ratio");
  io::TableSpec p("particles", "the spheres", false, true);
  p.real("radius_min_m", "m", std::nullopt, 1e-6, 1.0, "smallest radius (radii uniform in [min, max])")
      .real("radius_max_m", "m", std::nullopt, 1e-6, 1.0, "largest radius")
      .real("density_kg_m3", "kg/m^3", std::nullopt, 1.0, 1e5, "particle (solid) density")
      .real("youngs_modulus_pa", "Pa", std::nullopt, 1e3, 1e12, "Young's modulus")
      .real("poisson_ratio", "", 0.25, 0.0, 0.499, "Poisson's ratio");
  root.table(p);
  io::TableSpec w("wall", "screw, tube and hopper material");
  w.string("name", "stainless steel", {}, "name")
      .real("density_kg_m3", "kg/m^3", 7800.0, 1.0, 1e5, "density (unused by rigid walls)")
      .real("youngs_modulus_pa", "Pa", 2e11, 1e3, 1e12, "Young's modulus")
      .real("poisson_ratio", "", 0.3, 0.0, 0.499, "Poisson's ratio");
  root.table(w);
  root.table(pair_spec("particle_particle", "coefficients of particle–particle contacts"));
  root.table(pair_spec("particle_wall", "coefficients of particle–wall contacts"));
  io::TableSpec m("model", "contact model slots");
  // The choices of each slot are the law registry's names (dem/contact/registry.hpp), the default its first row.
  m.string("normal", law_default<dem::NormalLaw>(), dem::contact::law_names<dem::NormalLaw>(), "normal law")
      .string("tangential", law_default<dem::TangentialLaw>(), dem::contact::law_names<dem::TangentialLaw>(),
              "tangential law: mindlin (no-slip 8G*a spring, Coulomb cap; the fast default) or mindlin_deresiewicz "
              "(partial slip with loading history, ~1.9x the step cost; docs/dem.md)")
      .string("rolling", law_default<dem::RollingLaw>(), dem::contact::law_names<dem::RollingLaw>(),
              "rolling resistance")
      .string("damping", law_default<dem::DampingLaw>(), dem::contact::law_names<dem::DampingLaw>(), "damping")
      .string("friction_cap", law_default<dem::FrictionCap>(), dem::contact::law_names<dem::FrictionCap>(),
              "cohesive friction cap")
      .string("break_off", law_default<dem::JkrBreakOff>(), dem::contact::law_names<dem::JkrBreakOff>(),
              "JKR break-off rule");
  root.table(m);
  return root;
}

io::TableSpec make_case_spec() {
  io::TableSpec root("", "A DEM case card: which conveyor (geometry card), which material (material card), which "
                         "mode, how long. Paths are relative to the case card's directory.");
  root.string("name", std::nullopt, {}, "case name (first column of the run record)")
      .string("description", std::string{}, {}, "in words")
      .string("mode", std::nullopt, {"periodic", "full"},
              "periodic: a periodic slice at a fill level; full: hopper, factory, discharge and removal")
      .string("geometry", std::nullopt, {}, "geometry card (models/geometries/*.toml)")
      .string("material", std::nullopt, {}, "material card (models/materials/*.toml)");
  io::TableSpec g("geometry_override", "shorter conveyors for quick runs (0 keeps the geometry card's value)");
  g.real("screw_length_m", "m", 0.0, 0.0, 100.0, "flight, shaft and tube length from the tube start")
      .real("feed_length_m", "m", 0.0, 0.0, 100.0, "length of the inlet opening");
  root.table(g);
  io::TableSpec o("operation", "screw speed");
  o.real("speed_rpm", "r/min", 0.0, 0.0, 1e4, "speed magnitude (0: the geometry card's calibration speed)");
  root.table(o);
  io::TableSpec p("periodic", "periodic slice (Owen & Cleary 2009)");
  p.integer("pitches", 1, 1, 20, "domain length in leads")
      .real("fill_level", "", 0.4, 1e-3, dem::kMaxPeriodicFillLevel,
            "bulk volume (mass / bulk density) / free volume between the flights; above 1 the pitch holds the powder "
            "denser than its loose bulk density (a hopper-fed conveyor compacts it, docs/conveyor.md)");
  root.table(p);
  io::TableSpec h("hopper", "feed hopper over the inlet opening (full mode)");
  h.real("width_m", "m", 0.08, 1e-3, 10.0, "width across the axis (< tube inner diameter)")
      .real("height_m", "m", 0.2, 1e-3, 10.0, "height above the tube")
      .real("feed_interval_s", "s", 0.02, 1e-5, 100.0, "the factory tops up the hopper this often")
      .integer("max_per_feed", 400, 1, 1000000, "particles per top-up at most")
      .real("level_fraction", "", 0.9, 0.01, 1.0,
            "powder level the factory holds, fraction of height_m (the level of the hopper's mass at the loose bulk "
            "density)");
  root.table(h);
  io::TableSpec pf("prefill", "pre-filled start of the full conveyor (docs/conveyor.md, \"Pre-filled start\")");
  pf.real("fill_level", "", 0.0, 0.0, 2.0,
          "fill ratio (holdup / (bulk density x free volume), as the run's fill_ratio) of the conveying pitches at "
          "t = 0, placed bottom-up on a jittered lattice clear of flights, shaft and tube; the feed section and the "
          "hopper are charged too. 0: empty start (the factory alone fills, ~3.6 s to steady flow in study_full)");
  root.table(pf);
  io::TableSpec r("run", "duration, sampling and numerics");
  r.real("duration_s", "s", 2.0, 1e-6, 1e5, "simulated time")
      .real("min_steady_revolutions", "", 0.0, 0.0, 1e4,
            "full conveyor: when the steady-state analysis at duration_s leaves fewer steady revolutions after its "
            "MSER cut, the run goes on by the missing revolutions, again until it has them or reaches "
            "max_duration_s (0: stop at duration_s)")
      .real("max_duration_s", "s", 0.0, 0.0, 1e5, "cap of that extension (0: twice duration_s)")
      .real("sample_interval_s", "s", 0.01, 1e-6, 1e3, "time window of the flow samples")
      .real("output_interval_s", "s", 0.05, 1e-6, 1e3, "mass-balance check, progress line, VTK frame")
      .real("rayleigh_fraction", "", 0.2, 1e-3, 0.5, "time step as a fraction of the Rayleigh time")
      .real("time_step_s", "s", 0.0, 0.0, 1.0, "fixed time step (0: automatic)")
      .integer("seed", 1, 0, 1LL << 62, "random seed of the insertion")
      .integer("batches", 10, 2, 1000, "batches of the batch-means confidence interval")
      .real("confidence", "", 0.95, 0.5, 0.9999, "confidence level of the intervals");
  root.table(r);
  io::TableSpec d("density", "fill-and-scrape bulk-density test (`auger dem density`)");
  d.real("container_radius_m", "m", 0.1, 1e-4, 10.0, "container radius (the study: 0.1 m)")
      .real("container_height_m", "m", 0.1, 1e-4, 10.0, "container height (the study: 0.1 m)")
      .real("fill_excess", "", 1.35, 1.0, 5.0, "spheres poured / a 0.64-packed container's worth")
      .real("pour_solid_fraction", "", 0.2, 0.01, 0.3, "solid fraction of the random pour column")
      .real("settle_time_max_s", "s", 2.0, 1e-3, 100.0, "settling time limit")
      .real("blade_speed_m_s", "m/s", 0.3, 1e-3, 100.0, "scraper speed")
      .real("rayleigh_fraction", "", 0.25, 1e-3, 0.5, "time step as a fraction of the Rayleigh time")
      .real("relative_tolerance", "", 0.005, 1e-4, 0.2, "|bulk − target| <= tolerance × target")
      .integer("seeds", 3, 2, 100, "repeated fill tests at the result for the uncertainty");
  root.table(d);
  return root;
}

dem::Vec3 vec3(const std::vector<double>& v, const std::string& where) {
  if (v.size() != 3) throw InputError(where, std::to_string(v.size()) + " components", "give three numbers [x, y, z]");
  return {v[0], v[1], v[2]};
}

dem::InteractionProperties pair_from(const io::CardTable& t) {
  dem::InteractionProperties p;
  p.restitution = t.real("restitution");
  p.friction = t.real("friction");
  p.rolling_friction = t.real("rolling_friction");
  p.surface_energy_j_m2 = t.real("surface_energy_j_m2");
  p.rolling_damping_ratio = t.real("rolling_damping_ratio");
  return p;
}

std::filesystem::path resolve(const std::filesystem::path& card, const std::string& relative, const std::string& key) {
  std::filesystem::path p(relative);
  if (p.is_relative()) p = card.parent_path() / p;
  if (!std::filesystem::exists(p)) {
    throw InputError(card.string() + ": " + key, "file '" + p.string() + "' does not exist",
                     "give a path relative to the case card's directory");
  }
  return p;
}

std::string cell(double v) { return std::isfinite(v) ? io::format_double(v) : std::string{}; }

// --- overrides (--set KEY=VALUE) ---------------------------------------------------------------------------------

enum class CardKind { case_card, material, geometry };

struct ResolvedOverride {
  CardKind card = CardKind::case_card;
  std::vector<std::string> tables;  // path of tables below the root
  io::KeySpec spec;
  std::string key;                  // as given
  std::string value;
};

const io::KeySpec* find_key_path(const io::TableSpec& root, const std::vector<std::string>& parts) {
  const io::TableSpec* t = &root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    t = t->find_table(parts[i]);
    if (t == nullptr || t->repeated) return nullptr;
  }
  return t->find_key(parts.back());
}

void collect_keys(const io::TableSpec& spec, const std::string& prefix, std::vector<std::string>& out) {
  for (const auto& k : spec.keys) out.push_back(prefix + k.name);
  for (const auto& t : spec.tables) {
    if (!t.repeated) collect_keys(t, prefix + t.name + ".", out);
  }
}

ResolvedOverride resolve_override(const std::string& key, const std::string& value) {
  std::vector<std::string> parts = split(key, '.', false);
  for (const auto& part : parts) {
    if (part.empty()) throw InputError("--set " + key, "empty part in the key '" + key + "'", "write TABLE.KEY=VALUE");
  }
  struct Candidate {
    CardKind kind;
    const char* prefix;
    const io::TableSpec* spec;
  };
  const Candidate candidates[] = {{CardKind::case_card, "case", &dem_case_card_spec()},
                                  {CardKind::material, "material", &material_card_spec()},
                                  {CardKind::geometry, "geometry", &geometry_card_spec()}};
  const Candidate* only = nullptr;
  for (const auto& cand : candidates) {
    if (parts.size() > 1 && parts.front() == cand.prefix) only = &cand;
  }
  if (only != nullptr) parts.erase(parts.begin());
  for (const auto& cand : candidates) {
    if (only != nullptr && &cand != only) continue;
    if (const io::KeySpec* k = find_key_path(*cand.spec, parts)) {
      ResolvedOverride r;
      r.card = cand.kind;
      r.tables.assign(parts.begin(), parts.end() - 1);
      r.spec = *k;
      r.key = key;
      r.value = value;
      return r;
    }
  }
  std::vector<std::string> known;
  for (const auto& cand : candidates) {
    if (only == nullptr || &cand == only) collect_keys(*cand.spec, only ? std::string(cand.prefix) + "." : "", known);
  }
  const std::string near = closest_match(key, known);
  throw InputError("--set " + key, "unknown card key '" + key + "' (not in the case, material or geometry card)",
                   near.empty() ? "see docs/config-reference.md for the keys" : "did you mean '" + near + "'?");
}

// Validates the value with the key's own schema entry: a one-key card parsed by the card reader.
io::Value validated_value(const ResolvedOverride& r) {
  std::string text = r.value;
  if (r.spec.type == io::ValueType::String && (text.empty() || text.front() != '"')) {
    std::string quoted = "\"";
    for (char ch : text) {
      if (ch == '"' || ch == '\\') quoted += '\\';
      quoted += ch;
    }
    text = quoted + "\"";
  }
  io::TableSpec leaf(r.tables.empty() ? std::string{} : r.tables.back());
  leaf.keys.push_back(r.spec);
  for (std::size_t i = r.tables.size(); i-- > 0;) {
    io::TableSpec parent(i == 0 ? std::string{} : r.tables[i - 1]);
    parent.tables.push_back(leaf);
    leaf = parent;
  }
  std::string toml;
  if (!r.tables.empty()) {
    std::string dotted_tables;
    for (const auto& t : r.tables) dotted_tables += (dotted_tables.empty() ? "" : ".") + t;
    toml = "[" + dotted_tables + "]\n";
  }
  toml += r.spec.name + " = " + text + "\n";
  const io::CardTable parsed = io::parse_card(toml, "--set " + r.key, leaf);
  const io::CardTable* t = &parsed;
  for (const auto& name : r.tables) t = &t->table(name);
  return t->values.at(r.spec.name);
}

void apply_to(io::CardTable& card, const ResolvedOverride& r, const io::Value& v) {
  io::CardTable* t = &card;
  for (const auto& name : r.tables) t = &t->tables[name];
  t->values[r.spec.name] = v;
  t->given[r.spec.name] = true;
}

}  // namespace

std::pair<std::string, std::string> parse_override(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos) {
    throw InputError("--set", "'" + text + "' has no '='", "write KEY=VALUE, e.g. particle_particle.friction=0.3");
  }
  const std::vector<std::string> key = split(text.substr(0, eq), ' ');
  const std::vector<std::string> value = split(text.substr(eq + 1), ' ');
  if (key.size() != 1 || value.empty()) {
    throw InputError("--set", "'" + text + "' needs one key and a value", "write KEY=VALUE without spaces in the key");
  }
  std::string v = text.substr(eq + 1);
  const auto first = v.find_first_not_of(" \t"), last = v.find_last_not_of(" \t");
  return {key.front(), v.substr(first, last - first + 1)};
}

std::string overrides_text(const CardOverrides& overrides) {
  std::string out;
  for (const auto& [k, v] : overrides) out += (out.empty() ? "" : ";") + k + "=" + v;
  return out;
}

const io::TableSpec& geometry_card_spec() {
  static const io::TableSpec spec = make_geometry_spec();
  return spec;
}
const io::TableSpec& material_card_spec() {
  static const io::TableSpec spec = make_material_spec();
  return spec;
}
const io::TableSpec& dem_case_card_spec() {
  static const io::TableSpec spec = make_case_spec();
  return spec;
}

DemCase load_dem_case(const std::filesystem::path& case_card, const CardOverrides& overrides) {
  std::vector<ResolvedOverride> resolved;
  std::vector<io::Value> values;
  for (const auto& [key, value] : overrides) {
    resolved.push_back(resolve_override(key, value));
    values.push_back(validated_value(resolved.back()));
  }
  auto apply_all = [&](io::CardTable& card, CardKind kind) {
    for (std::size_t i = 0; i < resolved.size(); ++i) {
      if (resolved[i].card == kind) apply_to(card, resolved[i], values[i]);
    }
  };
  io::CardTable k = io::load_card(case_card, dem_case_card_spec());
  apply_all(k, CardKind::case_card);
  DemCase out;
  out.name = k.string("name");
  out.source = case_card.string();
  out.overrides = overrides;
  const auto geometry_path = resolve(case_card, k.string("geometry"), "geometry");
  const auto material_path = resolve(case_card, k.string("material"), "material");
  out.geometry_source = geometry_path.string();
  out.material_source = material_path.string();
  io::CardTable g = io::load_card(geometry_path, geometry_card_spec());
  io::CardTable m = io::load_card(material_path, material_card_spec());
  apply_all(g, CardKind::geometry);
  apply_all(m, CardKind::material);

  dem::ConveyorCase& c = out.conveyor;
  c.name = out.name;
  c.mode = k.string("mode") == "full" ? dem::ConveyorMode::full : dem::ConveyorMode::periodic;
  const auto& s = g.table("screw");
  c.screw.pitch_m = s.real("pitch_m");
  c.screw.shaft_diameter_m = s.real("shaft_diameter_m");
  c.screw.flight_outer_diameter_m = s.real("flight_outer_diameter_m");
  c.screw.flight_thickness_m = s.real("flight_thickness_m");
  c.screw.flight_start_m = s.real("flight_start_m");
  c.screw.flight_end_m = s.real("flight_end_m");
  c.screw.handedness = s.string("handedness") == "left" ? dem::Handedness::Left : dem::Handedness::Right;
  c.screw.starts = static_cast<int>(s.integer("starts"));
  c.screw.phase_rad = s.real("phase_rad");
  c.screw.shaft_start_m = s.real("shaft_start_m");
  c.screw.shaft_end_m = s.real("shaft_end_m");
  c.screw.shaft_end_caps = s.boolean("shaft_end_caps");
  c.screw.axis_origin = vec3(s.reals("axis_origin_m"), geometry_path.string() + ": screw.axis_origin_m");
  c.screw.axis_direction = vec3(s.reals("axis_direction"), geometry_path.string() + ": screw.axis_direction");
  c.screw.reference_direction = vec3(s.reals("reference_direction"), geometry_path.string() + ": screw.reference_direction");
  const auto& t = g.table("tube");
  c.tube_inner_diameter_m = t.real("inner_diameter_m");
  c.tube_start_m = t.real("start_m");
  c.tube_end_m = t.real("end_m");
  c.feed_length_m = g.table("feed").real("feed_length_m");
  const auto& op = g.table("operation");
  c.conveying_direction = op.string("conveying_direction") == "-axis" ? -1 : 1;
  c.speed_rpm = op.real("calibration_speed_rpm");
  const auto& go = k.table("geometry_override");
  if (go.real("screw_length_m") > 0.0) {
    const double length = go.real("screw_length_m");
    c.screw.flight_start_m = c.screw.shaft_start_m = c.tube_start_m;
    c.screw.flight_end_m = c.screw.shaft_end_m = c.tube_end_m = c.tube_start_m + length;
  }
  if (go.real("feed_length_m") > 0.0) c.feed_length_m = go.real("feed_length_m");
  if (k.table("operation").real("speed_rpm") > 0.0) c.speed_rpm = k.table("operation").real("speed_rpm");
  const double speed_min = op.real("speed_min_rpm"), speed_max = op.real("speed_max_rpm");
  if (c.speed_rpm < speed_min || c.speed_rpm > speed_max) {
    throw InputError(case_card.string() + ": operation.speed_rpm",
                     "speed " + format_value(c.speed_rpm) + " r/min outside the machine's range [" +
                         format_value(speed_min) + ", " + format_value(speed_max) + "] r/min of " +
                         geometry_path.string(),
                     "choose a speed in the operating range");
  }
  const auto& pr = k.table("periodic");
  c.periodic_pitches = static_cast<int>(pr.integer("pitches"));
  c.fill_level = pr.real("fill_level");
  const auto& h = k.table("hopper");
  c.hopper.width_m = h.real("width_m");
  c.hopper.height_m = h.real("height_m");
  c.hopper.feed_interval_s = h.real("feed_interval_s");
  c.hopper.max_per_feed = static_cast<std::size_t>(h.integer("max_per_feed"));
  c.hopper.level_fraction = h.real("level_fraction");
  c.prefill_fill_level = k.table("prefill").real("fill_level");
  const auto& r = k.table("run");
  c.duration_s = r.real("duration_s");
  c.min_steady_revolutions = r.real("min_steady_revolutions");
  c.max_duration_s = r.real("max_duration_s");
  c.sample_interval_s = r.real("sample_interval_s");
  c.output_interval_s = r.real("output_interval_s");
  c.rayleigh_fraction = r.real("rayleigh_fraction");
  c.time_step_s = r.real("time_step_s");
  c.seed = static_cast<std::uint64_t>(r.integer("seed"));
  c.batches = static_cast<std::size_t>(r.integer("batches"));
  c.confidence = r.real("confidence");

  const auto& p = m.table("particles");
  c.particles.radius_min_m = p.real("radius_min_m");
  c.particles.radius_max_m = p.real("radius_max_m");
  if (c.particles.radius_max_m < c.particles.radius_min_m) {
    throw InputError(material_path.string() + ": particles.radius_max_m",
                     "radius_max_m " + format_value(c.particles.radius_max_m) + " m < radius_min_m " +
                         format_value(c.particles.radius_min_m) + " m",
                     "give radius_max_m >= radius_min_m");
  }
  c.particles.material = dem::Material{m.string("name"), p.real("density_kg_m3"), p.real("youngs_modulus_pa"),
                                       p.real("poisson_ratio")};
  const auto& w = m.table("wall");
  c.contacts.wall_material = dem::Material{w.string("name"), w.real("density_kg_m3"), w.real("youngs_modulus_pa"),
                                           w.real("poisson_ratio")};
  c.contacts.particle_particle = pair_from(m.table("particle_particle"));
  c.contacts.particle_wall = pair_from(m.table("particle_wall"));
  const auto& mo = m.table("model");
  const std::string model_where = material_path.string() + ": model.";
  c.contacts.model.normal = dem::contact::law_from_name<dem::NormalLaw>(mo.string("normal"), model_where + "normal");
  c.contacts.model.tangential =
      dem::contact::law_from_name<dem::TangentialLaw>(mo.string("tangential"), model_where + "tangential");
  c.contacts.model.rolling = dem::contact::law_from_name<dem::RollingLaw>(mo.string("rolling"), model_where + "rolling");
  c.contacts.model.damping = dem::contact::law_from_name<dem::DampingLaw>(mo.string("damping"), model_where + "damping");
  c.contacts.model.friction_cap =
      dem::contact::law_from_name<dem::FrictionCap>(mo.string("friction_cap"), model_where + "friction_cap");
  c.contacts.model.break_off =
      dem::contact::law_from_name<dem::JkrBreakOff>(mo.string("break_off"), model_where + "break_off");
  c.bulk_density_kg_m3 = m.real("bulk_density_kg_m3");
  out.target_bulk_density_kg_m3 = c.bulk_density_kg_m3;
  try {
    dem::validate_conveyor_case(c);
  } catch (const InputError& e) {
    throw InputError(case_card.string(), e.what(), "fix the case, geometry or material card");
  }

  const auto& d = k.table("density");
  dem::BulkDensityCase& b = out.density;
  b.container_radius_m = d.real("container_radius_m");
  b.container_height_m = d.real("container_height_m");
  b.fill_excess = d.real("fill_excess");
  b.pour_solid_fraction = d.real("pour_solid_fraction");
  b.settle_time_max_s = d.real("settle_time_max_s");
  b.blade_speed_m_s = d.real("blade_speed_m_s");
  b.rayleigh_fraction = d.real("rayleigh_fraction");
  b.particles = c.particles;
  b.contacts = c.contacts;
  b.seed = c.seed;
  out.density_tolerance = d.real("relative_tolerance");
  out.density_seeds = static_cast<int>(d.integer("seeds"));
  return out;
}

void apply_overrides(DemCase& c, const CardOverrides& overrides) {
  CardOverrides all = c.overrides;
  all.insert(all.end(), overrides.begin(), overrides.end());
  c = load_dem_case(c.source, all);
}

double steady_revolutions(const dem::ConveyorResult& r) {
  if (r.mass_flow.period_s > 0.0) return static_cast<double>(r.mass_flow.cycles - r.mass_flow.warmup_cycles);
  return r.revolution_period_s > 0.0 ? (r.simulated_time_s - r.steady_start_s) / std::abs(r.revolution_period_s) : 0.0;
}

io::Json run_record_json(const dem::RunRecord& record, const dem::ConveyorResult& r) {
  io::Json j;
  for (const auto& [k, v] : record.labels) j[k] = v;
  io::Json cols = io::Json::object();
  for (const auto& [k, v] : record.values) cols[k] = io::json_number(v);
  j["columns"] = cols;
  io::Json holdup = io::Json::array(), fill = io::Json::array();
  for (double v : r.holdup_per_pitch_kg) holdup.push_back(io::json_number(v));
  for (double v : r.fill_ratio_per_pitch) fill.push_back(io::json_number(v));
  j["holdup_per_pitch_kg"] = holdup;
  j["fill_ratio_per_pitch"] = fill;
  const bool cycles = r.mass_flow.period_s > 0.0;
  j["steady_state"] = {
      {"method", cycles ? "revolution-synchronous: means over whole screw revolutions, MSER truncation of the "
                          "revolution means (White 1997, batch size 1), then batch means of whole revolutions with a "
                          "Student-t interval"
                        : "MSER-5 truncation (White 1997), then non-overlapping batch means with a Student-t interval"},
      {"warmup_samples", r.mass_flow.warmup_samples},
      {"steady_start_s", io::json_number(r.steady_start_s)},
      {"batches", r.mass_flow.estimate.batches},
      {"batch_size", r.mass_flow.estimate.batch_size},
      {"batch_unit", cycles ? "revolutions" : "samples"},
      {"revolution_period_s", io::json_number(r.revolution_period_s)},
      {"revolutions", r.mass_flow.cycles},
      {"warmup_revolutions", r.mass_flow.warmup_cycles},
      {"steady_revolutions", io::json_number(steady_revolutions(r))},
      {"enough_data", r.mass_flow.enough_data},
      {"simulated_time_s", io::json_number(r.simulated_time_s)},
      {"extensions", r.extensions},
      {"lag1_batch_correlation", io::json_number(r.mass_flow.estimate.lag1_batch_correlation)}};
  j["prefill"] = {{"fill_ratio", io::json_number(r.prefill_fill_ratio)},
                  {"spheres", r.prefill_count},
                  {"lattice_gap_ratio", io::json_number(r.prefill_gap_ratio)}};
  j["mass_balance"] = {{"inserted_count", r.ledger.inserted_count()},
                       {"in_system_count", r.in_system_count},
                       {"discharged_count", r.ledger.discharged_count()},
                       {"inserted_mass_kg", io::json_number(r.ledger.inserted_mass_kg())},
                       {"in_system_mass_kg", io::json_number(r.in_system_mass_kg)},
                       {"discharged_mass_kg", io::json_number(r.ledger.discharged_mass_kg())},
                       {"checks", r.ledger.checks()}};
  return j;
}

std::string run_record_csv(const dem::RunRecord& record) {
  io::CsvWriter w(record.header());
  std::vector<std::string> cells;
  for (const auto& kv : record.labels) cells.push_back(kv.second);
  for (const auto& kv : record.values) cells.push_back(cell(kv.second));
  w.row(cells);
  return w.str();
}

DemRunOutcome run_dem_case(const DemCase& c, const DemRunOptions& options) {
  dem::ConveyorCase cc = c.conveyor;
  if (options.rpm) {
    if (!(*options.rpm > 0.0) || !std::isfinite(*options.rpm)) {
      throw InputError("--rpm", "speed " + format_value(*options.rpm) + " r/min", "give a positive speed");
    }
    cc.speed_rpm = *options.rpm;
  }
  if (options.vtk_every < 0) throw InputError("--vtk-every", std::to_string(options.vtk_every), "give >= 0");
  if (options.checkpoint_every < 0) {
    throw InputError("--checkpoint-every", std::to_string(options.checkpoint_every), "give >= 0");
  }
  const bool files = !options.out_dir.empty();
  if (options.checkpoint_every > 0 && !files) {
    throw InputError("--checkpoint-every", "checkpoints need an output directory", "add --out DIR");
  }
  dem::ConveyorRunControl control;
  control.threads = options.threads;
  control.checkpoint_every = static_cast<std::size_t>(options.checkpoint_every);
  if (files) control.checkpoint_dir = (options.out_dir / "checkpoint").string();
  control.resume_dir = options.resume_dir.string();
  control.stop_after_checkpoints = options.stop_after_checkpoints;
  control.progress = options.progress_sink;
  std::filesystem::path staging;
  if (files) {
    io::ensure_writable_directory(options.out_dir);
    // OUT/output.staging-<pid>-<random> (auger/core/atomic_file.hpp); folders a killed run left are removed first.
    const std::filesystem::path staging_target = options.out_dir / "output";
    recover_directory(staging_target);
    staging = make_staging_directory(staging_target);
    std::filesystem::create_directories(staging / "vtk");
  }
  DemRunOutcome out;
  try {
    std::vector<io::PvdEntry> pvd;
    std::size_t frame_count = 0;
    if (files && options.vtk_every > 0) {
      const dem::TriangleMesh mesh = dem::conveyor_static_mesh(cc);
      std::vector<double> xyz;
      for (const auto& v : mesh.vertices) xyz.insert(xyz.end(), {v.x, v.y, v.z});
      io::write_triangles_vtp(staging / "vtk" / "static.vtp", xyz, mesh.triangles);
    }
    dem::ConveyorObserver obs;
    obs.on_output = [&](const dem::ConveyorFrame& f) {
      if (!files || options.vtk_every <= 0 || f.index % static_cast<std::size_t>(options.vtk_every) != 0) return;
      if (f.time_s < options.vtk_start_s - 1e-12) return;
      char stem[32];  // numbered by output step, so a resumed run continues the series
      std::snprintf(stem, sizeof stem, "%05zu", f.index / static_cast<std::size_t>(options.vtk_every));
      ++frame_count;
      const auto& p = *f.particles;
      std::vector<double> xyz, radius, velocity, id;
      for (std::size_t i = 0; i < p.size(); ++i) {
        if (!(*f.active_by_id)[p.id[i]]) continue;
        xyz.insert(xyz.end(), {p.position_m[i].x, p.position_m[i].y, p.position_m[i].z});
        radius.push_back(p.radius_m[i]);
        velocity.insert(velocity.end(), {p.velocity_m_s[i].x, p.velocity_m_s[i].y, p.velocity_m_s[i].z});
        id.push_back(static_cast<double>(p.id[i]));
      }
      const std::string particles_file = std::string("vtk/particles_") + stem + ".vtp";
      io::write_points_vtp(staging / particles_file, xyz,
                           {{"radius", 1, radius}, {"velocity", 3, velocity}, {"id", 1, id}});
      const dem::TriangleMesh mesh = f.screw->tessellate(64, 3);
      std::vector<double> sxyz;
      for (const auto& v : mesh.vertices) sxyz.insert(sxyz.end(), {v.x, v.y, v.z});
      const std::string screw_file = std::string("vtk/screw_") + stem + ".vtp";
      io::write_triangles_vtp(staging / screw_file, sxyz, mesh.triangles);
      pvd.push_back({f.time_s, particles_file, 0});
      pvd.push_back({f.time_s, screw_file, 1});
      pvd.push_back({f.time_s, "vtk/static.vtp", 2});
    };
    out.result = dem::run_conveyor(cc, obs, control);
    if (out.result.interrupted) {  // stopped at a checkpoint on purpose: nothing but the checkpoint stays
      if (files) std::filesystem::remove_all(staging);
      return out;
    }
    out.record = dem::make_run_record(cc, out.result);
    out.record.labels.push_back({"overrides", overrides_text(c.overrides)});
    if (files) {
      io::write_json(staging / "run.json", run_record_json(out.record, out.result));
      io::write_file_atomic(staging / "run.csv", run_record_csv(out.record));
      io::CsvWriter samples({"time_s", "mass_flow_kg_s", "forward_kg_s", "backward_kg_s", "backflow_kg_s",
                             "axial_velocity_m_s", "holdup_kg", "fill_ratio", "load_torque_Nm", "drive_power_W",
                             "kinetic_energy_J", "contacts", "particles", "hopper_level"});
      for (const auto& s : out.result.samples) {
        samples.row(std::vector<double>{s.time_s, s.mass_flow_kg_s, s.forward_kg_s, s.backward_kg_s, s.backflow_kg_s,
                                        s.axial_velocity_m_s, s.holdup_kg, s.fill_ratio, s.load_torque_nm,
                                        s.drive_power_w, s.kinetic_energy_j, static_cast<double>(s.contact_count),
                                        static_cast<double>(s.particle_count), s.hopper_level});
      }
      samples.write(staging / "samples.csv");
      if (!pvd.empty()) io::write_pvd(staging / "conveyor.pvd", pvd);
      // Move into place: the VTK folder first, the run record last (its presence marks a complete run).
      std::vector<std::string> order;
      if (!pvd.empty()) {
        std::filesystem::remove_all(options.out_dir / "vtk");
        std::filesystem::rename(staging / "vtk", options.out_dir / "vtk");
        out.files.push_back(options.out_dir / "vtk");
        order.push_back("conveyor.pvd");
      }
      for (const char* name : {"samples.csv", "run.csv", "run.json"}) order.push_back(name);
      for (const auto& name : order) {
        std::filesystem::rename(staging / name, options.out_dir / name);
        out.files.push_back(options.out_dir / name);
      }
      std::filesystem::remove_all(staging);
    }
  } catch (...) {
    if (files) {
      std::error_code ec;
      std::filesystem::remove_all(staging, ec);
    }
    throw;
  }
  return out;
}

namespace {
// OpenMP threads of each sweep run when DemSweepOptions::threads_per_run is 0: the user's OMP_NUM_THREADS (its
// first, outermost value) when set, otherwise the cores shared out among the parallel runs. (Each run's thread
// count is set explicitly, because a std::thread does not inherit the caller's omp_set_num_threads.)
int sweep_threads_per_run(int jobs) {
  if (const char* env = std::getenv("OMP_NUM_THREADS")) {
    const std::string text(env);
    const std::string first = text.substr(0, text.find(','));
    char* end = nullptr;
    const long n = std::strtol(first.c_str(), &end, 10);
    if (first.empty() || end != first.c_str() + first.size() || n < 1 || n > 4096) {
      throw InputError("OMP_NUM_THREADS", "'" + text + "' is not a thread count",
                       "set OMP_NUM_THREADS to a positive integer (or unset it)");
    }
    return static_cast<int>(n);
  }
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  return std::max(1, cores / std::max(1, jobs));
}
}  // namespace

DemSweepResult run_dem_sweep(const DemCase& c, const std::vector<double>& rpms, const DemSweepOptions& options) {
  if (rpms.empty()) throw InputError("dem sweep", "no speed given", "give at least one speed");
  if (options.jobs < 1) throw InputError("--jobs", std::to_string(options.jobs), "give at least 1");
  if (!std::isfinite(options.revolutions) || options.revolutions < 0.0) {
    throw InputError("--revolutions", io::format_double(options.revolutions),
                     "give a positive number of screw revolutions per run (0: the card's run.duration_s)");
  }
  // Each speed goes through the case card's own check (positive, inside the geometry's operating range); a
  // duration in revolutions goes through run.duration_s's range.
  std::vector<DemCase> cases;
  for (double rpm : rpms) {
    DemCase ci = c;
    // One call: each apply_overrides reloads the case from its cards.
    CardOverrides per_speed = {{"operation.speed_rpm", io::format_double(rpm)}};
    if (options.revolutions > 0.0) {
      per_speed.emplace_back("run.duration_s", io::format_double(options.revolutions * 60.0 / rpm));
    }
    apply_overrides(ci, per_speed);
    cases.push_back(std::move(ci));
  }
  DemSweepResult out;
  out.jobs = std::min<int>(options.jobs, static_cast<int>(rpms.size()));
  if (options.threads_per_run < 0) {
    throw InputError("--threads", std::to_string(options.threads_per_run), "give a thread count >= 1 (0: the default)");
  }
  const int threads_per_run = options.threads_per_run > 0 ? options.threads_per_run : sweep_threads_per_run(out.jobs);
  if (!options.out_dir.empty()) {
    io::ensure_writable_directory(options.out_dir);
  }
  std::vector<DemRunOutcome> outcomes(rpms.size());
  std::vector<double> wall(rpms.size(), 0.0);
  std::vector<std::exception_ptr> errors(rpms.size());
  std::atomic<std::size_t> next{0};
  std::mutex progress_mutex;
  auto say = [&](const std::string& line) {
    if (!options.progress) return;
    std::lock_guard<std::mutex> lock(progress_mutex);
    options.progress(line);
  };
  const auto sweep_start = std::chrono::steady_clock::now();
  ProgressStage speeds_stage(options.progress_sink, "speeds", "runs", static_cast<double>(rpms.size()));
  std::size_t finished = 0;
  auto worker = [&]() {
    for (std::size_t k = next++; k < rpms.size(); k = next++) {
      const std::string label = io::format_double(rpms[k]) + " r/min";
      DemRunOptions ro;
      ro.threads = threads_per_run;
      if (!options.out_dir.empty()) ro.out_dir = options.out_dir / ("rpm_" + io::format_double(rpms[k]));
      ro.progress = [&, label](const std::string& line) { say(label + ": " + line); };
      PrefixedProgressSink run_stages(options.progress_sink, label);
      if (options.progress_sink != nullptr) ro.progress_sink = &run_stages;
      say(label + ": started");
      const auto start = std::chrono::steady_clock::now();
      try {
        outcomes[k] = run_dem_case(cases[k], ro);
      } catch (...) {
        errors[k] = std::current_exception();
        next = rpms.size();  // stop handing out further speeds
        say(label + ": failed");
        continue;
      }
      wall[k] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      char line[160];
      std::snprintf(line, sizeof line, "done in %.3g s: mass flow %.4g +- %.3g kg/s", wall[k],
                    outcomes[k].result.mass_flow_kg_s, outcomes[k].result.mass_flow_ci_kg_s);
      say(label + ": " + line);
      const std::lock_guard<std::mutex> lock(progress_mutex);
      speeds_stage.update(static_cast<double>(++finished), label + " done");
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(out.jobs));
  for (int j = 0; j < out.jobs; ++j) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  for (const auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  speeds_stage.finish();
  out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - sweep_start).count();
  for (std::size_t k = 0; k < rpms.size(); ++k) {
    const auto& r = outcomes[k].result;
    DemSweepRow row;
    row.rpm = rpms[k];
    row.duration_s = cases[k].conveyor.duration_s;
    row.batches = r.mass_flow.estimate.batches;
    row.enough_data = r.mass_flow.enough_data;
    row.mass_flow_kg_s = r.mass_flow_kg_s;
    row.mass_flow_ci_kg_s = r.mass_flow_ci_kg_s;
    row.fill_ratio = r.fill_ratio.mean;
    row.axial_velocity_m_s = r.axial_velocity_m_s.mean;
    row.torque_nm = r.torque_nm.mean;
    row.power_w = r.power_w.mean;
    row.plug_flow_bound_kg_s = r.plug_flow_bound_kg_s;
    row.volumetric_efficiency = r.plug_flow_bound_kg_s > 0.0 ? r.mass_flow_kg_s / r.plug_flow_bound_kg_s : 0.0;
    row.steady_start_s = r.steady_start_s;
    row.wall_time_s = wall[k];
    out.rows.push_back(row);
    out.records.push_back(outcomes[k].record);
    for (const auto& f : outcomes[k].files) out.files.push_back(f);
  }
  if (!options.out_dir.empty()) {
    io::CsvWriter table({"rpm", "mass_flow_kg_s", "mass_flow_ci_kg_s", "fill_ratio", "axial_velocity_m_s",
                         "torque_Nm", "power_W", "plug_flow_bound_kg_s", "volumetric_efficiency", "steady_start_s",
                         "wall_time_s", "duration_s", "batches", "enough_data"});
    for (const auto& row : out.rows) {
      table.row(std::vector<double>{row.rpm, row.mass_flow_kg_s, row.mass_flow_ci_kg_s, row.fill_ratio,
                                    row.axial_velocity_m_s, row.torque_nm, row.power_w, row.plug_flow_bound_kg_s,
                                    row.volumetric_efficiency, row.steady_start_s, row.wall_time_s, row.duration_s,
                                    static_cast<double>(row.batches), row.enough_data ? 1.0 : 0.0});
    }
    table.write(options.out_dir / "sweep.csv");
    out.files.push_back(options.out_dir / "sweep.csv");
    io::write_json(options.out_dir / "sweep.json", sweep_json(c, out));
    out.files.push_back(options.out_dir / "sweep.json");
    if (io::chart_renderer_available()) {
      io::XYChart chart;
      chart.title = "DEM mass flow against screw speed: " + c.name;
      chart.x_label = "screw speed [r/min]";
      chart.y_label = "mass flow [kg/s]";
      io::Series flow{"DEM steady mass flow (95 % CI, batch means)", {}, {}, {}, io::SeriesStyle::ErrorBars};
      io::Series bound{"plug-flow bound rho_b A p n", {}, {}, {}, io::SeriesStyle::Lines};
      for (const auto& row : out.rows) {
        flow.x.push_back(row.rpm);
        flow.y.push_back(row.mass_flow_kg_s);
        flow.y_error.push_back(row.mass_flow_ci_kg_s);
      }
      // The bound is proportional to the speed: drawn a little beyond the speeds run, so that the outermost
      // points and their error bars lie inside the frame.
      double lo = out.rows.front().rpm, hi = lo;
      for (const auto& row : out.rows) {
        lo = std::min(lo, row.rpm);
        hi = std::max(hi, row.rpm);
      }
      const double pad = 0.08 * std::max(hi - lo, 0.2 * hi);
      const double bound_per_rpm = out.rows.front().plug_flow_bound_kg_s / out.rows.front().rpm;
      for (double x : {std::max(0.0, lo - pad), hi + pad}) {
        bound.x.push_back(x);
        bound.y.push_back(bound_per_rpm * x);
      }
      chart.series = {flow, bound};
      io::render_png(chart, options.out_dir / "mass_flow_vs_speed.png");
      out.files.push_back(options.out_dir / "mass_flow_vs_speed.png");
    } else if (options.progress) {
      say("gnuplot not found: no mass_flow_vs_speed.png (install gnuplot-nox)");
    }
  }
  return out;
}

io::Json sweep_json(const DemCase& c, const DemSweepResult& sweep) {
  io::Json rows = io::Json::array();
  for (std::size_t k = 0; k < sweep.rows.size(); ++k) {
    const auto& row = sweep.rows[k];
    rows.push_back({{"rpm", io::json_number(row.rpm)},
                    {"mass_flow_kg_s", io::json_number(row.mass_flow_kg_s)},
                    {"mass_flow_ci_kg_s", io::json_number(row.mass_flow_ci_kg_s)},
                    {"fill_ratio", io::json_number(row.fill_ratio)},
                    {"axial_velocity_m_s", io::json_number(row.axial_velocity_m_s)},
                    {"torque_Nm", io::json_number(row.torque_nm)},
                    {"power_W", io::json_number(row.power_w)},
                    {"plug_flow_bound_kg_s", io::json_number(row.plug_flow_bound_kg_s)},
                    {"volumetric_efficiency", io::json_number(row.volumetric_efficiency)},
                    {"steady_start_s", io::json_number(row.steady_start_s)},
                    {"wall_time_s", io::json_number(row.wall_time_s)},
                    {"duration_s", io::json_number(row.duration_s)},
                    {"batches", row.batches},
                    {"enough_data", row.enough_data}});
  }
  return {{"case", c.name},
          {"overrides", overrides_text(c.overrides)},
          {"jobs", sweep.jobs},
          {"wall_time_s", io::json_number(sweep.wall_time_s)},
          {"confidence_interval", c.conveyor.mode == dem::ConveyorMode::full
                                      ? "revolution-synchronous batch means (whole revolutions) with a Student-t "
                                        "interval (run.json per speed)"
                                      : "MSER-5 truncation, then batch means with a Student-t interval (run.json per "
                                        "speed)"},
          {"rows", rows}};
}

io::Json density_search_json(const DemCase& c, const dem::DensitySearchResult& r, double target) {
  io::Json evals = io::Json::array();
  for (std::size_t k = 0; k < r.evaluated_particle_density.size(); ++k) {
    evals.push_back({{"particle_density_kg_m3", io::json_number(r.evaluated_particle_density[k])},
                     {"bulk_density_kg_m3", io::json_number(r.evaluated_bulk_density[k])}});
  }
  return {{"case", c.name},
          {"target_bulk_density_kg_m3", io::json_number(target)},
          {"particle_density_kg_m3", io::json_number(r.particle_density_kg_m3)},
          {"standard_error_kg_m3", io::json_number(r.standard_error_kg_m3)},
          {"seed_sd_kg_m3", io::json_number(r.seed_sd_kg_m3)},
          {"bulk_density_kg_m3", io::json_number(r.bulk_density_kg_m3)},
          {"relative_error", io::json_number(r.relative_error)},
          {"converged", r.converged},
          {"converged_within_noise", r.converged_within_noise},
          {"search_noise_sd_kg_m3", io::json_number(r.search_noise_sd_kg_m3)},
          {"status", r.status},
          {"packing_fraction_mean", io::json_number(r.packing_fraction_mean)},
          {"packing_fraction_sd", io::json_number(r.packing_fraction_sd)},
          {"rigid_sphere_estimate_kg_m3", io::json_number(r.estimate_from_packing_kg_m3)},
          {"method", "regula falsi on bulk(rho_p) - target in a bracket around the rigid-sphere start target/phi, "
                     "stopping within the tolerance or once the bracket is narrower than the pour-to-pour noise "
                     "(best point taken); uncertainty from repeated seeds at the result"},
          {"fill_tests", evals}};
}

}  // namespace auger::pipeline
