#include "auger/calib/reduced_fit_table.hpp"

#include <algorithm>

#include "auger/core/error.hpp"
#include "auger/core/math.hpp"
#include "auger/core/text.hpp"

namespace auger::calib {

CalibratedParameter parse_calibrated_parameter(const std::string& name, const std::string& spec) {
  using CP = CalibratedParameter;
  const CP all[] = {CP::volumetric_efficiency,      CP::max_fill,
                    CP::backflow_coefficient,       CP::intake_time_constant_s,
                    CP::fill_efficiency_slope,      CP::clearance_leak_mass_flow_kg_s,
                    CP::intake_saturation_max_kg_s, CP::roll_off_critical_froude,
                    CP::roll_off_strength,          CP::aeration_coefficient};
  std::vector<std::string> names;
  for (CP c : all) {
    if (to_string(c) == name) return c;
    names.push_back(to_string(c));
  }
  const std::string near = closest_match(name, names);
  throw InputError("closure " + spec, "'" + name + "' is not a calibratable parameter",
                   near.empty() ? "use one of the model's parameter names" : "did you mean '" + near + "'?");
}

namespace {

/// The columns the closures name, each fetched (and checked) once.
class ContactColumns {
 public:
  explicit ContactColumns(const TruthTableColumns& table) : table_(table) {}
  std::size_t index(const std::string& name) {
    for (std::size_t j = 0; j < names_.size(); ++j)
      if (names_[j] == name) return j;
    values_.push_back(table_.required(name));  // InputError with a suggestion when the column is missing
    names_.push_back(name);
    return names_.size() - 1;
  }
  const std::vector<std::string>& names() const { return names_; }
  const std::vector<std::vector<double>>& values() const { return values_; }

 private:
  const TruthTableColumns& table_;
  std::vector<std::string> names_;
  std::vector<std::vector<double>> values_;
};

bool ends_with(const std::string& name, const char* tail) {
  return name.size() > 2 && name.compare(name.size() - 2, 2, tail) == 0;
}

/// PARAM[:speed][:CONTACT,...] with the contact terms' suffixes (^2, ^3, A*B, speed*NAME).
ParameterClosure parse_closure(const std::string& spec, reduced::ReducedModelParameters base,
                               ContactColumns& contacts) {
  const auto parts = split(spec, ':', false);
  if (parts.empty() || parts.size() > 3 || parts[0].empty())
    throw InputError("closure " + spec, "a closure is written PARAM[:speed][:CONTACT,CONTACT...]",
                     "e.g. volumetric_efficiency:speed:friction_pp,friction_pw");
  ParameterClosure c;
  c.parameter = parse_calibrated_parameter(parts[0], spec);
  c.initial_value = settable_parameter(base, parts[0]);
  std::size_t next = 1;
  if (parts.size() > next && parts[next] == "speed") {
    c.speed_term = true;
    ++next;
  }
  if (parts.size() > next) {
    for (const auto& name : split(parts[next], ',')) {
      if (name.rfind("speed*", 0) == 0) {
        if (!c.speed_term)
          throw InputError("closure " + spec, "'" + name + "' without the speed part", "write PARAM:speed:...," + name);
        c.speed_contact_terms.push_back(contacts.index(name.substr(6)));
      } else if (const auto star = name.find('*'); star != std::string::npos) {
        c.product_terms.emplace_back(contacts.index(name.substr(0, star)), contacts.index(name.substr(star + 1)));
      } else if (ends_with(name, "^2")) {
        c.square_terms.push_back(contacts.index(name.substr(0, name.size() - 2)));
      } else if (ends_with(name, "^3")) {
        c.cube_terms.push_back(contacts.index(name.substr(0, name.size() - 2)));
      } else {
        c.contact_terms.push_back(contacts.index(name));
      }
    }
    ++next;
  }
  if (next != parts.size())
    throw InputError("closure " + spec, "the middle part may only be 'speed'", "e.g. max_fill:fill_level");
  return c;
}

bool observes(const ReducedFitSpec& spec, const char* what) {
  return std::find(spec.observe.begin(), spec.observe.end(), what) != spec.observe.end();
}

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ",") + s;
  return out;
}

}  // namespace

ReducedFitProblem make_reduced_fit_problem(const TruthTableColumns& table, const ReducedFitSpec& spec) {
  ReducedFitProblem out;
  out.setup.base = spec.base;
  for (const auto& w : spec.observe)
    if (w != "flow" && w != "fill" && w != "velocity" && w != "backflow")
      throw InputError("observe " + joined(spec.observe), "'" + w + "' is not an observable",
                       "choose from flow,fill,velocity,backflow");
  ContactColumns contacts(table);
  if (spec.closures.empty()) {
    ParameterClosure eta;
    eta.parameter = CalibratedParameter::volumetric_efficiency;
    eta.initial_value = spec.base.volumetric_efficiency;
    eta.speed_term = spec.speed_term;
    for (const auto& c : spec.contacts) eta.contact_terms.push_back(contacts.index(c));
    out.setup.closures.push_back(eta);
    if (table.has("backflow_kg_s") && observes(spec, "backflow")) {
      ParameterClosure kb;
      kb.parameter = CalibratedParameter::backflow_coefficient;
      kb.initial_value = 0.01;
      out.setup.closures.push_back(kb);
    }
  } else {
    for (const auto& c : spec.closures) out.setup.closures.push_back(parse_closure(c, spec.base, contacts));
  }
  for (const auto& c : spec.inputs) contacts.index(c);  // inputs without a term
  out.setup.use_mass_flow = observes(spec, "flow");
  out.setup.use_fill = observes(spec, "fill");
  out.setup.use_axial_velocity = observes(spec, "velocity");
  out.setup.use_backflow = observes(spec, "backflow");
  out.setup.uncertainty.mass_flow_kg_s = spec.flow_sd_kg_s;
  out.setup.uncertainty.conveying_fill = spec.fill_sd;

  const std::size_t n_rows = table.rows;
  std::vector<bool> held_out(n_rows, false);
  for (std::size_t r : spec.hold_out_rows) {
    if (r < 1 || r > n_rows)
      throw InputError("hold-out row " + std::to_string(r), "not a data-row number 1.." + std::to_string(n_rows),
                       "list 1-based row numbers of the truth table, e.g. 2,7");
    held_out[r - 1] = true;
  }
  const auto rpm = table.required("rpm");
  const auto q = table.required("mass_flow_kg_s");
  const auto fill = table.optional("fill_ratio");
  const auto vel = table.optional("axial_velocity_m_s");
  const auto back = table.optional("backflow_kg_s");
  out.contact_names = contacts.names();
  out.fitted.contact_parameter_names = out.held_out.contact_parameter_names = out.contact_names;
  for (std::size_t i = 0; i < n_rows; ++i) {
    DemObservation ob;
    ob.speed_rpm = rpm[i];
    ob.mass_flow_kg_s = q[i];
    ob.conveying_fill = fill[i];
    ob.axial_velocity_m_s = vel[i];
    ob.backflow_kg_s = back[i];
    for (const auto& c : contacts.values()) ob.contact_parameters.push_back(c[i]);
    (held_out[i] ? out.held_out : out.fitted).rows.push_back(ob);
    (held_out[i] ? out.held_out_rows : out.fitted_rows).push_back(i + 1);
  }
  return out;
}

}  // namespace auger::calib
