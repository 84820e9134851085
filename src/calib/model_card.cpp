#include "auger/calib/model_card.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <toml++/toml.h>
#include <vector>

#include "auger/core/error.hpp"
#include "auger/core/math.hpp"

namespace auger::calib {
namespace {

constexpr std::int64_t kSchemaVersion = 1;
// Bounds on what the reader accepts (docs/reliability.md): file size, and the number of model cells the card asks
// for, screw_length_m / pitch_m * cells_per_pitch (the state and Jacobian grow with it).
constexpr std::size_t kMaxCardBytes = 1u << 20;
constexpr double kMaxModelCells = 10'000;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Field tables: one place lists every key with the member it maps to, its unit, range and meaning; the schema, the
// writer and the reader are all built from them.
struct DoubleField {
  const char* key;
  double* value;
  const char* unit;
  double min, max;
  const char* doc;
};

std::vector<DoubleField> geometry_fields(reduced::ScrewGeometry& g) {
  return {{"pitch_m", &g.pitch_m, "m", 0, kInf, "flight pitch p (> 0)"},
          {"shaft_diameter_m", &g.shaft_diameter_m, "m", 0, kInf, "shaft diameter d_s"},
          {"flight_diameter_m", &g.flight_diameter_m, "m", 0, kInf, "flight outer diameter D_f (> d_s)"},
          {"tube_diameter_m", &g.tube_diameter_m, "m", 0, kInf, "tube inner diameter D_t (>= D_f)"},
          {"feed_length_m", &g.feed_length_m, "m", 0, kInf, "feed (intake) section under the hopper (> 0)"},
          {"screw_length_m", &g.screw_length_m, "m", 0, kInf,
           "feed + conveying section (>= feed_length_m; screw_length_m / pitch_m * cells_per_pitch <= 10000)"}};
}
std::vector<DoubleField> parameter_fields(reduced::ReducedModelParameters& p) {
  return {
      {"bulk_density_kg_m3", &p.bulk_density_kg_m3, "kg/m^3", 0, kInf, "rho_b, loose bulk density (> 0)"},
      {"volumetric_efficiency", &p.volumetric_efficiency, "", 0, 1.5,
       "eta0, axial bulk advance per revolution / pitch at low fill (Roberts 1999; > 0)"},
      {"fill_efficiency_slope", &p.fill_efficiency_slope, "", -2, 1,
       "c_phi: eta = eta0 (1 - c_phi phi), in (-2, 1); negative: the bulk advances faster when the pitch is fuller"},
      {"max_fill", &p.max_fill, "", 0, 2.0,
       "phi_max, fill the feed cells tend to (loose-bulk fraction of the flight volume; above 1: compacted)"},
      {"intake_time_constant_s", &p.intake_time_constant_s, "s", 0, kInf, "tau_in, feed-cell filling time (> 0)"},
      {"backflow_coefficient", &p.backflow_coefficient, "", 0, kInf,
       "kappa_b, holdup fraction slipping back per cell passage"}};
}
// Keys added after schema version 1 appeared: optional on reading (defaults), always written.
std::vector<DoubleField> optional_parameter_fields(reduced::ReducedModelParameters& p) {
  return {
      {"efficiency_speed_slope", &p.efficiency_speed_slope, "", -kInf, kInf,
       "s_eta: eta0(n) = eta0 + s_eta (n / n_ref - 1)"},
      {"reference_speed_rpm", &p.reference_speed_rpm, "r/min", 0, kInf,
       "n_ref of efficiency_speed_slope and intake_speed_exponent (> 0)"},
      {"intake_speed_exponent", &p.intake_speed_exponent, "", 0, 2,
       "beta: tau_in(n) = tau_in (n_ref / n)^beta; 1: the intake fills a feed cell in a fixed number of revolutions"}};
}
struct OptionFields {
  const char* name;
  bool* enabled;
  const char* doc;
  std::vector<DoubleField> values;
};
std::vector<OptionFields> option_fields(reduced::ReducedModelParameters& p) {
  return {{"clearance_leak",
           &p.clearance_leak.enabled,
           "speed-independent leak back through the flight-tube clearance, q_L phi / (phi + phi_h)",
           {{"leak_mass_flow_kg_s", &p.clearance_leak.leak_mass_flow_kg_s, "kg/s", 0, kInf, "q_L"},
            {"half_fill", &p.clearance_leak.half_fill, "", 0, kInf, "phi_h, fill of half leak (> 0)"}}},
          {"intake_saturation",
           &p.intake_saturation.enabled,
           "hopper discharge limit q -> q / (1 + |q| / q_max)",
           {{"max_intake_mass_flow_kg_s", &p.intake_saturation.max_intake_mass_flow_kg_s, "kg/s", 0, kInf,
             "q_max over the feed section (> 0)"}}},
          {"centrifugal_roll_off",
           &p.centrifugal_roll_off.enabled,
           "eta *= 1 / (1 + c (Fr - Fr_c)^2) above Fr_c, Fr = omega^2 R / g",
           {{"critical_froude", &p.centrifugal_roll_off.critical_froude, "", 0, kInf, "Fr_c (> 0)"},
            {"strength", &p.centrifugal_roll_off.strength, "", 0, kInf, "c"}}},
          {"bulk_density_drift",
           &p.bulk_density_drift.enabled,
           "aeration at speed, rho_b,eff = rho_b / (1 + c_a Fr)",
           {{"aeration_coefficient", &p.bulk_density_drift.aeration_coefficient, "", -1, kInf, "c_a (> -1)"}}}};
}

struct ProvenanceField {
  const char* key;
  std::string ModelCardProvenance::*member;
  const char* doc;
};
const std::vector<ProvenanceField>& provenance_fields() {
  static const std::vector<ProvenanceField> fields = {
      {"source", &ModelCardProvenance::source, "where the parameters come from"},
      {"method", &ModelCardProvenance::method, "how they were obtained (closures, fit)"},
      {"date", &ModelCardProvenance::date, "ISO 8601 date"},
      {"notes", &ModelCardProvenance::notes, "free text (e.g. the calibration report)"},
      {"truth_table", &ModelCardProvenance::truth_table, "DEM truth table the card was fitted on"},
      {"truth_sha256", &ModelCardProvenance::truth_sha256, "SHA-256 of the truth table"},
      {"code_version", &ModelCardProvenance::code_version, "auger version that ran the DEM truth"},
      {"code_commit", &ModelCardProvenance::code_commit, "git commit that ran the DEM truth"},
      {"dem_cases", &ModelCardProvenance::dem_cases, "DEM case cards and their SHA-256"},
      {"fitted_runs", &ModelCardProvenance::fitted_runs, "truth runs used in the fit"},
      {"held_out_runs", &ModelCardProvenance::held_out_runs, "truth runs held out, with the prediction error"}};
  return fields;
}

io::TableSpec build_spec() {
  ReducedModelCard defaults;
  reduced::ReducedModelParameters& p = defaults.parameters;
  io::TableSpec root("", "Reduced screw-throughput model card (auger::reduced; docs/reduced-model.md)");
  io::TableSpec card("card", "what the file is", false, true);
  card.string("kind", std::nullopt, {"reduced-model"}, "card type")
      .string("name", std::string(), {}, "card name")
      .integer("schema_version", std::nullopt, kSchemaVersion, kSchemaVersion, "card format version");
  root.table(card);
  io::TableSpec provenance("provenance", "where the parameters came from");
  for (const ProvenanceField& f : provenance_fields()) provenance.string(f.key, std::string(), {}, f.doc);
  root.table(provenance);
  io::TableSpec geometry("geometry", "screw geometry (all required)", false, true);
  for (const DoubleField& f : geometry_fields(p.geometry)) geometry.real(f.key, f.unit, std::nullopt, f.min, f.max, f.doc);
  root.table(geometry);
  io::TableSpec parameters("parameters", "model parameters at the contact reference point", false, true);
  parameters.integer("cells_per_pitch", std::nullopt, 1, 64, "k, finite-volume cells per pitch");
  for (const DoubleField& f : parameter_fields(p)) parameters.real(f.key, f.unit, std::nullopt, f.min, f.max, f.doc);
  for (const DoubleField& f : optional_parameter_fields(p)) parameters.real(f.key, f.unit, *f.value, f.min, f.max, f.doc);
  root.table(parameters);
  io::TableSpec options("options", "named model extensions, each off unless enabled");
  for (const OptionFields& o : option_fields(p)) {
    io::TableSpec t(o.name, o.doc);
    t.boolean("enabled", *o.enabled, "switch the extension on");
    for (const DoubleField& f : o.values) t.real(f.key, f.unit, *f.value, f.min, f.max, f.doc);
    options.table(t);
  }
  root.table(options);
  io::TableSpec contact("contact", "a DEM contact parameter the parameters depend on (settable with --set)", true);
  contact.string("name", std::nullopt, {}, "contact parameter name, e.g. friction_pp")
      .real("reference", "", std::nullopt, -kInf, kInf, "x_ref: [parameters] hold the values at x = x_ref")
      .real("scale", "", std::nullopt, 0, kInf, "x_scale (> 0): terms are linear in (x - x_ref) / x_scale")
      .string("unit", std::string(), {}, "unit of the contact parameter");
  root.table(contact);
  std::vector<std::string> targets = settable_parameter_names();
  io::TableSpec term("contact_term", "theta = theta_card + coefficient ((x - x_ref) / x_scale)^power", true);
  term.string("parameter", std::nullopt, targets, "model parameter the term acts on")
      .string("contact", std::nullopt, {}, "name of a [[contact]]")
      .real("coefficient", "", std::nullopt, -kInf, kInf, "change of the parameter per unit normalised contact (to the power)")
      .integer("power", 1, 1, 3, "1: affine term; 2: square term (curvature); 3: cube term (a closure that bends twice)")
      .string("contact2", std::string(), {}, "second [[contact]] of an interaction term coefficient u u2 (empty: none)");
  root.table(term);
  io::TableSpec unc("uncertainty", "the fit's coefficient covariance and residual scatter (prediction intervals; written by auger reduced fit)");
  unc.string("coefficients", std::string(), {}, "fitted coefficients, comma-separated, in the fit's order (e.g. volumetric_efficiency.base,volumetric_efficiency.speed)")
      .reals("covariance", "", std::vector<double>{}, -kInf, kInf, "their covariance matrix, row by row")
      .real("residual_sd_kg_s", "kg/s", 0.0, 0.0, kInf, "standard deviation of a DEM run's steady flow about the fitted model")
      .integer("degrees_of_freedom", 0, 0, 1000000, "degrees of freedom of the fit");
  root.table(unc);
  return root;
}

void insert_real(toml::table& t, const char* key, double value) { t.insert(key, value); }

}  // namespace

const io::TableSpec& reduced_model_card_spec() {
  static const io::TableSpec spec = build_spec();
  return spec;
}

std::vector<std::string> settable_parameter_names() {
  reduced::ReducedModelParameters p;
  std::vector<std::string> names;
  for (const DoubleField& f : parameter_fields(p)) names.emplace_back(f.key);
  for (const DoubleField& f : optional_parameter_fields(p)) names.emplace_back(f.key);
  for (const DoubleField& f : geometry_fields(p.geometry)) names.emplace_back(f.key);
  for (const OptionFields& o : option_fields(p))
    for (const DoubleField& f : o.values) names.push_back(std::string(o.name) + "." + f.key);
  return names;
}

double& settable_parameter(reduced::ReducedModelParameters& p, const std::string& name) {
  for (const DoubleField& f : parameter_fields(p))
    if (name == f.key) return *f.value;
  for (const DoubleField& f : optional_parameter_fields(p))
    if (name == f.key) return *f.value;
  for (const DoubleField& f : geometry_fields(p.geometry))
    if (name == f.key) return *f.value;
  for (const OptionFields& o : option_fields(p))
    for (const DoubleField& f : o.values)
      if (name == std::string(o.name) + "." + f.key) return *f.value;
  const std::vector<std::string> names = settable_parameter_names();
  const std::string near = closest_match(name, names);
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  throw InputError("parameter '" + name + "'", "is not a model parameter (settable: " + list + ")",
                   near.empty() ? "name one of the settable parameters" : "did you mean '" + near + "'?");
}

reduced::ReducedModelParameters resolve_card_parameters(const ReducedModelCard& card,
                                                        const std::vector<std::pair<std::string, double>>& settings) {
  std::map<std::string, double> contact_values;
  for (const ContactInput& c : card.contacts) contact_values[c.name] = c.reference;
  std::vector<std::pair<std::string, double>> direct;
  for (const auto& [name, value] : settings) {
    if (!std::isfinite(value))
      throw InputError("setting " + name, "value " + format_value(value) + " is not finite", "give a finite number");
    auto it = contact_values.find(name);
    if (it != contact_values.end()) it->second = value;
    else direct.emplace_back(name, value);
  }
  reduced::ReducedModelParameters p = card.parameters;
  for (const ContactTerm& t : card.contact_terms) {
    const auto c = std::find_if(card.contacts.begin(), card.contacts.end(),
                                [&](const ContactInput& in) { return in.name == t.contact; });
    if (c == card.contacts.end())
      throw InputError("contact term on " + t.parameter, "names contact '" + t.contact + "', which the card lacks",
                       "add a [[contact]] with that name");
    const double u = (contact_values[c->name] - c->reference) / c->scale;
    double u2 = 1.0;
    if (!t.contact2.empty()) {
      const auto c2 = std::find_if(card.contacts.begin(), card.contacts.end(),
                                   [&](const ContactInput& in) { return in.name == t.contact2; });
      if (c2 == card.contacts.end())
        throw InputError("contact term on " + t.parameter, "names contact '" + t.contact2 + "', which the card lacks",
                         "add a [[contact]] with that name");
      u2 = (contact_values[c2->name] - c2->reference) / c2->scale;
    }
    const double u_power = t.power == 3 ? u * u * u : t.power == 2 ? u * u : u;
    settable_parameter(p, t.parameter) += t.coefficient * u_power * u2;
  }
  for (const auto& [name, value] : direct) {
    try {
      settable_parameter(p, name) = value;
    } catch (const InputError& e) {
      std::string fix = e.fix();
      if (!card.contacts.empty()) {
        std::vector<std::string> contacts;
        for (const ContactInput& c : card.contacts) contacts.push_back(c.name);
        const std::string near = closest_match(name, contacts);
        if (!near.empty()) fix = "did you mean the contact parameter '" + near + "'?";
      }
      throw InputError(e.where(), e.what_wrong(), fix);
    }
  }
  reduced::validate(p);
  return p;
}

std::string format_reduced_model_card(const ReducedModelCard& card_in) {
  ReducedModelCard card = card_in;  // field tables need non-const pointers
  toml::table root;
  root.insert("card", toml::table{{"kind", "reduced-model"}, {"name", card.name}, {"schema_version", kSchemaVersion}});
  toml::table provenance;
  for (const ProvenanceField& f : provenance_fields()) provenance.insert(f.key, card.provenance.*f.member);
  root.insert("provenance", provenance);
  toml::table geometry;
  for (const DoubleField& f : geometry_fields(card.parameters.geometry)) insert_real(geometry, f.key, *f.value);
  root.insert("geometry", geometry);
  toml::table parameters;
  parameters.insert("cells_per_pitch", static_cast<std::int64_t>(card.parameters.cells_per_pitch));
  for (const DoubleField& f : parameter_fields(card.parameters)) insert_real(parameters, f.key, *f.value);
  for (const DoubleField& f : optional_parameter_fields(card.parameters)) insert_real(parameters, f.key, *f.value);
  root.insert("parameters", parameters);
  toml::table options;
  for (const OptionFields& o : option_fields(card.parameters)) {
    toml::table t;
    t.insert("enabled", *o.enabled);
    for (const DoubleField& f : o.values) insert_real(t, f.key, *f.value);
    options.insert(o.name, t);
  }
  root.insert("options", options);
  if (!card.contacts.empty()) {  // an empty array would not read back as an array of tables
    toml::array contacts;
    for (const ContactInput& c : card.contacts)
      contacts.push_back(toml::table{{"name", c.name}, {"reference", c.reference}, {"scale", c.scale}, {"unit", c.unit}});
    root.insert("contact", contacts);
  }
  if (!card.contact_terms.empty()) {
    toml::array terms;
    for (const ContactTerm& t : card.contact_terms)
      if (!t.contact2.empty())
        terms.push_back(toml::table{{"parameter", t.parameter}, {"contact", t.contact}, {"coefficient", t.coefficient},
                                    {"contact2", t.contact2}});
      else if (t.power == 1)
        terms.push_back(toml::table{{"parameter", t.parameter}, {"contact", t.contact}, {"coefficient", t.coefficient}});
      else
        terms.push_back(toml::table{{"parameter", t.parameter}, {"contact", t.contact}, {"coefficient", t.coefficient},
                                    {"power", static_cast<std::int64_t>(t.power)}});
    root.insert("contact_term", terms);
  }
  if (!card.uncertainty.empty()) {
    std::string names;
    for (const auto& n : card.uncertainty.coefficients) names += (names.empty() ? "" : ",") + n;
    toml::array cov;
    for (double v : card.uncertainty.covariance) cov.push_back(v);
    root.insert("uncertainty", toml::table{{"coefficients", names}, {"covariance", cov},
                                           {"residual_sd_kg_s", card.uncertainty.residual_sd_kg_s},
                                           {"degrees_of_freedom", static_cast<std::int64_t>(card.uncertainty.degrees_of_freedom)}});
  }
  std::ostringstream out;
  out << "# Reduced screw-throughput model card (auger::reduced); SI units, see docs/reduced-model.md\n" << root << "\n";
  return out.str();
}

ReducedModelCard parse_reduced_model_card(std::string_view text, const std::string& source_name) {
  io::CardLimits limits;
  limits.max_bytes = kMaxCardBytes;
  limits.max_string_length = 256u << 10;  // provenance notes carry the calibration report
  limits.max_table_array_length = 1000;
  const io::CardTable root = io::parse_card(std::string(text), source_name, reduced_model_card_spec(), limits);
  ReducedModelCard card;
  card.name = root.table("card").string("name");
  const io::CardTable& prov = root.table("provenance");
  for (const ProvenanceField& f : provenance_fields()) card.provenance.*f.member = prov.string(f.key);
  const io::CardTable& geometry = root.table("geometry");
  for (const DoubleField& f : geometry_fields(card.parameters.geometry)) *f.value = geometry.real(f.key);
  const io::CardTable& parameters = root.table("parameters");
  card.parameters.cells_per_pitch = static_cast<int>(parameters.integer("cells_per_pitch"));  // range 1..64 checked
  for (const DoubleField& f : parameter_fields(card.parameters)) *f.value = parameters.real(f.key);
  for (const DoubleField& f : optional_parameter_fields(card.parameters)) *f.value = parameters.real(f.key);
  const io::CardTable& options = root.table("options");
  for (OptionFields& o : option_fields(card.parameters)) {
    const io::CardTable& t = options.table(o.name);
    *o.enabled = t.boolean("enabled");
    for (const DoubleField& f : o.values) *f.value = t.real(f.key);
  }
  for (const io::CardTable& c : root.array("contact")) {
    ContactInput in{c.string("name"), c.real("reference"), c.real("scale"), c.string("unit")};
    if (!(in.scale > 0))
      throw InputError(source_name + ": " + c.path + ".scale", "is " + format_value(in.scale) + ", not > 0",
                       "give the contact's scale, e.g. half its design range");
    for (const ContactInput& other : card.contacts)
      if (other.name == in.name)
        throw InputError(source_name + ": " + c.path, "contact '" + in.name + "' is declared twice", "remove one");
    card.contacts.push_back(in);
  }
  for (const io::CardTable& t : root.array("contact_term")) {
    ContactTerm term{t.string("parameter"), t.string("contact"), t.real("coefficient"), static_cast<int>(t.integer("power")),
                     t.string("contact2")};
    std::vector<std::string> names;
    for (const ContactInput& c : card.contacts) names.push_back(c.name);
    if (std::find(names.begin(), names.end(), term.contact) == names.end()) {
      const std::string near = closest_match(term.contact, names);
      throw InputError(source_name + ": " + t.path + ".contact", "'" + term.contact + "' is not a declared [[contact]]",
                       near.empty() ? "declare it in a [[contact]] table" : "did you mean '" + near + "'?");
    }
    if (!term.contact2.empty() && std::find(names.begin(), names.end(), term.contact2) == names.end()) {
      const std::string near = closest_match(term.contact2, names);
      throw InputError(source_name + ": " + t.path + ".contact2", "'" + term.contact2 + "' is not a declared [[contact]]",
                       near.empty() ? "declare it in a [[contact]] table" : "did you mean '" + near + "'?");
    }
    if (!term.contact2.empty() && term.power != 1)
      throw InputError(source_name + ": " + t.path, "an interaction term (contact2) with power " + std::to_string(term.power),
                       "interaction terms are bilinear: drop power");
    card.contact_terms.push_back(term);
  }
  try {
    reduced::validate(card.parameters);
  } catch (const InputError& e) {
    throw InputError(source_name + ": " + e.where(), e.what_wrong(), e.fix());
  }
  {
    const io::CardTable& u = root.table("uncertainty");
    std::stringstream names(u.string("coefficients"));
    for (std::string n; std::getline(names, n, ',');)
      if (!n.empty()) card.uncertainty.coefficients.push_back(n);
    card.uncertainty.covariance = u.reals("covariance");
    card.uncertainty.residual_sd_kg_s = u.real("residual_sd_kg_s");
    card.uncertainty.degrees_of_freedom = static_cast<int>(u.integer("degrees_of_freedom"));
    const std::size_t n = card.uncertainty.coefficients.size();
    if (card.uncertainty.covariance.size() != n * n)
      throw InputError(source_name + ": [uncertainty] covariance",
                       std::to_string(card.uncertainty.covariance.size()) + " values for " + std::to_string(n) + " coefficients",
                       "give " + std::to_string(n * n) + " values (the matrix row by row), or remove [uncertainty]");
    if (n > 0) {
      try {
        uncertainty_coefficients(card);
      } catch (const InputError& e) {
        throw InputError(source_name + ": [uncertainty] coefficients", e.what_wrong(), e.fix());
      }
    }
  }
  const auto& g = card.parameters.geometry;
  const double cells = g.screw_length_m / g.pitch_m * card.parameters.cells_per_pitch;
  if (!(cells <= kMaxModelCells))
    throw InputError(source_name + ":[geometry]",
                     "screw_length_m / pitch_m * cells_per_pitch = " + format_value(cells) + " model cells, over the limit of " +
                         format_value(kMaxModelCells),
                     "check the units of screw_length_m and pitch_m (metres) or lower cells_per_pitch");
  return card;
}

std::vector<double*> uncertainty_coefficients(ReducedModelCard& card) {
  std::vector<double*> out;
  std::size_t next_term = 0;
  for (const std::string& name : card.uncertainty.coefficients) {
    const auto dot = name.find('.');
    if (dot == std::string::npos)
      throw InputError("coefficient '" + name + "'", "has no parameter prefix", "name it PARAMETER.base, PARAMETER.speed or PARAMETER.TERM");
    const std::string parameter = name.substr(0, dot), term = name.substr(dot + 1);
    if (term == "base") {
      out.push_back(&settable_parameter(card.parameters, parameter));
    } else if (term == "speed") {
      if (parameter != "volumetric_efficiency")
        throw InputError("coefficient '" + name + "'", "is a speed term of " + parameter, "only the efficiency has a speed slope on a card");
      out.push_back(&card.parameters.efficiency_speed_slope);
    } else {
      if (next_term >= card.contact_terms.size())
        throw InputError("coefficient '" + name + "'", "has no [[contact_term]] left to match",
                         "list the coefficients in the fit's order, one per [[contact_term]]");
      ContactTerm& t = card.contact_terms[next_term++];
      const bool speed_contact = term.rfind("speed*", 0) == 0;
      const std::string expected = speed_contact ? "efficiency_speed_slope" : parameter;
      if (t.parameter != expected)
        throw InputError("coefficient '" + name + "'", "meets the [[contact_term]] of " + t.parameter + " on " + t.contact,
                         "list the coefficients in the fit's order, one per [[contact_term]]");
      out.push_back(&t.coefficient);
    }
  }
  return out;
}

void write_reduced_model_card(const ReducedModelCard& card, const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw IoError("cannot open '" + path.string() + "' for writing; check the directory exists and is writable");
  out << format_reduced_model_card(card);
  if (!out) throw IoError("writing '" + path.string() + "' failed; check free disk space");
}

ReducedModelCard read_reduced_model_card(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot open model card '" + path.string() + "'; check the path");
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  if (!ec && bytes > kMaxCardBytes)
    throw InputError(path.string(), "card is " + std::to_string(bytes) + " bytes, over the limit of " +
                                        std::to_string(kMaxCardBytes),
                     "a reduced-model card is a few kilobytes; check the file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_reduced_model_card(text.str(), path.string());
}

}  // namespace auger::calib
