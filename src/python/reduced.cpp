// auger._auger: the reduced screw-throughput model (cards, parameters, steady predictions, transients) and its
// calibration on a table of averaged DEM runs.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>
#include <limits>

#include "auger/calib/model_card.hpp"
#include "auger/calib/reduced_calibration.hpp"
#include "auger/calib/reduced_fit_table.hpp"
#include "auger/core/error.hpp"
#include "auger/core/math.hpp"
#include "auger/core/speed_list.hpp"
#include "auger/reduced/simulation.hpp"
#include "auger/reduced/steady_state.hpp"
#include "auger/reduced/transient_metrics.hpp"
#include "bindings.hpp"

namespace auger::python {

namespace {

using Parameters = reduced::ReducedModelParameters;
using Settings = std::vector<std::pair<std::string, double>>;

/// Cell-centre positions along the screw (m, from the closed hopper end).
std::vector<double> cell_positions_m(const Parameters& p, Eigen::Index cells) {
  const double dx = p.geometry.pitch_m / p.cells_per_pitch;
  std::vector<double> x;
  for (Eigen::Index i = 0; i < cells; ++i) x.push_back((static_cast<double>(i) + 0.5) * dx);
  return x;
}

py::dict steady_state(const Parameters& p, double speed_rpm) {
  const auto s = reduced::solve_steady_state(p, speed_rpm);
  py::dict d;
  d["rpm"] = speed_rpm;
  d["mass_flow_kg_s"] = s.mass_flow_kg_s;
  d["full_fill_capacity_kg_s"] = reduced::full_fill_capacity_kg_s(p, speed_rpm);
  d["conveying_fill"] = s.conveying_fill;
  d["axial_velocity_m_s"] = s.axial_velocity_m_s;
  d["mean_residence_time_s"] = s.mean_residence_time_s;
  d["backflow_kg_s"] = s.backflow_kg_s;
  d["froude"] = reduced::froude_number(p.geometry, speed_rpm);
  d["total_holdup_kg"] = s.total_holdup_kg;
  d["newton_iterations"] = s.newton_iterations;
  d["position_m"] = cell_positions_m(p, s.cell_fill.size());
  d["cell_fill"] = Eigen::VectorXd(s.cell_fill);
  d["cell_holdup_kg"] = Eigen::VectorXd(s.cell_holdup_kg);
  return d;
}

py::dict transient(const Parameters& p, const std::vector<double>& start_times_s, const std::vector<double>& speeds_rpm,
                   double duration_s, double interval_s) {
  reduced::SpeedSchedule schedule;
  schedule.start_times_s = start_times_s;
  schedule.speeds_rpm = speeds_rpm;
  schedule.validate();
  reduced::SimulationOptions options;
  options.end_time_s = duration_s;
  options.output_interval_s = interval_s;
  const auto tr = reduced::simulate(p, schedule, options);
  const reduced::CompartmentModel model(p, schedule);
  Eigen::MatrixXd fill(static_cast<Eigen::Index>(tr.time_s.size()), model.cell_count());
  for (std::size_t i = 0; i < tr.time_s.size(); ++i) {
    const double capacity = model.cell_capacity_kg(schedule.speed_rpm_at(tr.time_s[i]));
    for (Eigen::Index c = 0; c < model.cell_count(); ++c)
      fill(static_cast<Eigen::Index>(i), c) = tr.states[i][model.cell_index(c)] / capacity;
  }
  py::list scales;
  for (const auto& s : reduced::transient_time_scales(p.geometry, schedule, tr)) {
    py::dict row;
    row["start_time_s"] = s.start_time_s;
    row["rpm"] = s.speed_rpm;
    row["initial_outflow_kg_s"] = s.initial_outflow_kg_s;
    row["final_outflow_kg_s"] = s.final_outflow_kg_s;
    row["half_change_time_s"] = s.half_change_time_s;
    row["settling_time_s"] = s.settling_time_s;
    row["plug_transit_time_s"] = s.plug_transit_time_s;
    scales.append(row);
  }
  py::dict d;
  d["time_s"] = tr.time_s;
  d["rpm"] = tr.speed_rpm;
  d["outflow_kg_s"] = tr.outflow_kg_s;
  d["intake_kg_s"] = tr.intake_kg_s;
  d["holdup_kg"] = tr.holdup_kg;
  d["inserted_kg"] = tr.inserted_kg;
  d["discharged_kg"] = tr.discharged_kg;
  d["steady_state_time_s"] = tr.steady_state_time_s;
  d["time_scales"] = scales;
  d["position_m"] = cell_positions_m(p, model.cell_count());
  d["cell_fill"] = fill;
  d["steps"] = tr.statistics.steps;
  return d;
}

/// The truth table's columns by name, for make_reduced_fit_problem.
class ColumnTable {
 public:
  ColumnTable(const std::vector<Column>& columns, std::string source) : columns_(columns), source_(std::move(source)) {
    for (const auto& [name, values] : columns_)
      if (values.size() != rows())
        throw InputError(source_ + ": column '" + name + "'",
                         std::to_string(values.size()) + " values where the first column has " + std::to_string(rows()),
                         "give every column one value per run");
  }
  std::size_t rows() const { return columns_.empty() ? 0 : columns_.front().second.size(); }
  const std::vector<double>* find(const std::string& name) const {
    for (const auto& [n, values] : columns_)
      if (n == name) return &values;
    return nullptr;
  }
  std::vector<double> required(const std::string& name) const {
    const auto* values = find(name);
    if (values == nullptr) {
      std::vector<std::string> names;
      for (const auto& c : columns_) names.push_back(c.first);
      const std::string near = closest_match(name, names);
      throw InputError(source_, "no column '" + name + "'",
                       near.empty() ? "add the column" : "did you mean '" + near + "'?");
    }
    for (std::size_t r = 0; r < values->size(); ++r)
      if (!std::isfinite((*values)[r]))
        throw InputError(source_ + ": row " + std::to_string(r + 1) + ", column '" + name + "'",
                         "'" + format_value((*values)[r]) + "' is not a finite number",
                         "fill the cell or drop the row");
    return *values;
  }
  std::vector<double> optional(const std::string& name) const {
    const auto* values = find(name);
    return values == nullptr ? std::vector<double>(rows(), std::numeric_limits<double>::quiet_NaN()) : *values;
  }

 private:
  const std::vector<Column>& columns_;
  std::string source_;
};

py::dict fit(const std::vector<Column>& columns, const std::string& source, const Parameters& base,
             const std::vector<std::string>& closures, const std::vector<std::string>& contacts, bool speed_term,
             const std::vector<std::string>& observe, double flow_sd_kg_s, double fill_sd,
             const std::vector<std::size_t>& hold_out_rows, const std::string& card_name) {
  const ColumnTable table(columns, source);
  calib::TruthTableColumns access;
  access.rows = table.rows();
  access.has = [&](const std::string& name) { return table.find(name) != nullptr; };
  access.required = [&](const std::string& name) { return table.required(name); };
  access.optional = [&](const std::string& name) { return table.optional(name); };
  calib::ReducedFitSpec spec;
  spec.base = base;
  spec.closures = closures;
  spec.contacts = contacts;
  spec.speed_term = speed_term;
  spec.observe = observe;
  spec.flow_sd_kg_s = flow_sd_kg_s;
  spec.fill_sd = fill_sd;
  spec.hold_out_rows = hold_out_rows;
  const auto problem = calib::make_reduced_fit_problem(access, spec);
  const auto result = calib::calibrate_reduced_model(problem.fitted, problem.setup);
  auto card = calib::card_from_calibration(result, problem.contact_names);
  card.name = card_name;
  card.provenance.source = source;
  py::list coefficients;
  for (const auto& c : result.coefficients) {
    py::dict row;
    row["name"] = c.name;
    row["estimate"] = c.estimate;
    row["std_error"] = c.std_error;
    row["ci_low"] = c.ci_low;
    row["ci_high"] = c.ci_high;
    row["identified"] = c.identified;
    coefficients.append(row);
  }
  py::dict d;
  d["coefficients"] = coefficients;
  d["covariance"] = result.covariance;
  d["correlation"] = result.correlation;
  d["condition_number"] = result.condition_number;
  d["rss"] = result.rss;
  d["degrees_of_freedom"] = result.degrees_of_freedom;
  d["converged"] = result.converged;
  d["findings"] = result.findings;
  d["report"] = calib::format_calibration_report(result);
  d["contact_names"] = problem.contact_names;
  d["fitted_rows"] = problem.fitted_rows;
  d["held_out_rows"] = problem.held_out_rows;
  d["card"] = card;
  return d;
}

py::dict contact_dict(const calib::ContactInput& c) {
  py::dict d;
  d["name"] = c.name;
  d["reference"] = c.reference;
  d["scale"] = c.scale;
  d["unit"] = c.unit;
  return d;
}

void bind_parameters(py::module_& m) {
  py::class_<Parameters>(m, "Parameters",
                         "Physical parameters of the reduced model (SI). Index by the card's parameter names, e.g. "
                         "p['max_fill'], p['pitch_m'], p['centrifugal_roll_off.strength']; names() lists them.")
      .def(py::init<>(), "The built-in defaults (the reference study's conveyor, hand-set efficiency).")
      .def("__getitem__", [](Parameters& p, const std::string& name) { return calib::settable_parameter(p, name); })
      .def("__setitem__",
           [](Parameters& p, const std::string& name, double value) { calib::settable_parameter(p, name) = value; })
      .def_static("names", &calib::settable_parameter_names, "The names a Parameters object can be indexed by.")
      .def_readwrite("cells_per_pitch", &Parameters::cells_per_pitch, "finite-volume cells per pitch")
      .def(
          "validate", [](const Parameters& p) { reduced::validate(p); },
          "Raises InputError naming the parameter when one is unusable.")
      .def("copy", [](const Parameters& p) { return p; })
      .def("__copy__", [](const Parameters& p) { return p; })
      .def("__deepcopy__", [](const Parameters& p, const py::dict&) { return p; });
}

void bind_card(py::module_& m) {
  py::class_<calib::ReducedModelCard>(m, "Card", "A reduced-model card (models/reduced/*.toml).")
      .def_readwrite("name", &calib::ReducedModelCard::name)
      .def_property_readonly(
          "contacts",
          [](const calib::ReducedModelCard& c) {
            py::list l;
            for (const auto& k : c.contacts) l.append(contact_dict(k));
            return l;
          },
          "The DEM contact inputs the card's parameters depend on (name, reference, scale, unit).")
      .def_property_readonly("provenance",
                             [](const calib::ReducedModelCard& c) {
                               const auto& p = c.provenance;
                               py::dict d;
                               d["source"] = p.source;
                               d["method"] = p.method;
                               d["date"] = p.date;
                               d["notes"] = p.notes;
                               d["truth_table"] = p.truth_table;
                               d["truth_sha256"] = p.truth_sha256;
                               d["code_version"] = p.code_version;
                               d["code_commit"] = p.code_commit;
                               d["dem_cases"] = p.dem_cases;
                               d["fitted_runs"] = p.fitted_runs;
                               d["held_out_runs"] = p.held_out_runs;
                               return d;
                             })
      .def("parameters", &calib::resolve_card_parameters, py::arg("settings") = Settings{},
           "Model parameters at the settings [(name, value), ...]: contact inputs through the card's contact terms, "
           "or model parameters set directly (what `--set NAME=VALUE` does).")
      .def("to_toml", &calib::format_reduced_model_card, "The card as TOML text.")
      .def(
          "write",
          [](const calib::ReducedModelCard& c, const std::string& path) { calib::write_reduced_model_card(c, path); },
          py::arg("path"), "Writes the card (atomically).");
  m.def(
      "read_card", [](const std::string& path) { return calib::read_reduced_model_card(path); }, py::arg("path"),
      "Reads and validates a reduced-model card; InputError naming the key otherwise.");
  m.def("parse_card", &calib::parse_reduced_model_card, py::arg("text"), py::arg("source_name") = "card",
        "Parses a card from TOML text.");
}

}  // namespace

void bind_reduced(py::module_& m) {
  bind_parameters(m);
  bind_card(m);
  m.def(
      "speed_list", [](const std::string& spec) { return parse_speed_list_rpm(spec, "rpm"); }, py::arg("spec"),
      "Speeds of a list '60,80,100' or range 'START:STOP:STEP' (the command line's grammar), r/min.");
  m.def("steady_state", &steady_state, py::arg("parameters"), py::arg("rpm"),
        "Steady state at one speed (Newton on the cell balances): flows, fill, residence time, per-cell fill.");
  m.def("transient", &transient, py::arg("parameters"), py::arg("start_times_s"), py::arg("speeds_rpm"),
        py::arg("duration_s"), py::arg("interval_s"),
        "Start-up of an empty screw and speed steps (CVODE BDF): the outputs, time scales and fill per cell.");
  m.def("fit", &fit, py::arg("columns"), py::arg("source"), py::arg("base"), py::arg("closures"), py::arg("contacts"),
        py::arg("speed_term"), py::arg("observe"), py::arg("flow_sd_kg_s"), py::arg("fill_sd"),
        py::arg("hold_out_rows"), py::arg("card_name"),
        "Calibrates the model on a truth table [(column, values), ...] and makes a card.");
}

}  // namespace auger::python
