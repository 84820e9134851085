// auger._auger: the discrepancy analysis of measured throughput against a simulation, and synthetic measured data
// with a planted mechanism.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>

#include "auger/calib/discrepancy_synth.hpp"
#include "auger/calib/model_card.hpp"
#include "auger/pipeline/discrepancy_report.hpp"
#include "bindings.hpp"

namespace auger::python {

namespace {

std::vector<calib::NamedColumn> named_columns(const std::vector<Column>& columns) {
  std::vector<calib::NamedColumn> out;
  out.reserve(columns.size());
  for (const auto& [name, values] : columns) out.push_back({name, values});
  return out;
}

/// Per row: the predictions and residuals before (baseline) and after (chosen mechanism), as residuals.csv.
py::dict residuals(const pipeline::DiscrepancyRun& run) {
  const auto& d = run.data;
  const auto& r = run.report;
  const auto& chosen = r.chosen_candidate();
  py::dict out;
  out["rpm"] = d.speed_rpm;
  out["measured_kg_s"] = d.mass_flow_kg_s;
  out["baseline_kg_s"] = d.baseline_kg_s;
  out["predicted_before_kg_s"] = r.baseline.predicted;
  out["predicted_after_kg_s"] = chosen.predicted;
  out["residual_before_kg_s"] = r.before.residuals;
  out["residual_after_kg_s"] = r.after.residuals;
  out["loo_residual_before_kg_s"] = Eigen::VectorXd(d.mass_flow_kg_s - r.baseline.loo_predicted);
  out["loo_residual_after_kg_s"] = Eigen::VectorXd(d.mass_flow_kg_s - chosen.loo_predicted);
  return out;
}

py::tuple analyse(const std::vector<Column>& columns, const std::string& source, const std::string& baseline_column,
                  const std::string& model_card, const std::string& freedom, const std::vector<std::string>& mechanisms,
                  double alpha, double min_delta_aicc, double flight_radius_m, double reference_speed_rpm,
                  double speed_tolerance_rpm, const std::vector<std::string>& notes) {
  calib::DiscrepancyOptions o;
  o.freedom = calib::parse_baseline_freedom(freedom);
  o.mechanisms = mechanisms;
  o.alpha = alpha;
  o.min_delta_aicc = min_delta_aicc;
  o.settings.flight_radius_m = flight_radius_m;
  o.settings.reference_speed_rpm = reference_speed_rpm;
  o.speed_resolution_rpm = speed_tolerance_rpm;
  const auto run = pipeline::run_discrepancy(named_columns(columns), source, baseline_column, model_card, o, notes);
  const auto* embedded = run.embedded ? &*run.embedded : nullptr;
  return py::make_tuple(to_python(pipeline::discrepancy_report_json(run.report, run.notes, embedded)), residuals(run));
}

py::tuple synthesise(const std::string& effect, double magnitude_sigma, double magnitude, double critical_froude,
                     double noise_sd_kg_s, const std::vector<double>& speeds_rpm, int replicates,
                     const std::vector<std::string>& covariates, std::uint64_t seed, double flight_radius_m,
                     const std::string& baseline_card) {
  calib::SyntheticMeasurementSpec spec;
  spec.effect = effect;
  spec.magnitude_sigma = magnitude_sigma;
  spec.magnitude = magnitude;
  spec.critical_froude = critical_froude;
  spec.noise_sd_kg_s = noise_sd_kg_s;
  spec.speeds_rpm = speeds_rpm;
  spec.replicates = replicates;
  spec.covariates = covariates;
  spec.seed = seed;
  spec.settings.flight_radius_m = flight_radius_m;
  calib::BaselineFlow baseline = calib::study_conveyor_baseline_kg_s;
  if (!baseline_card.empty()) {
    const auto card = calib::read_reduced_model_card(baseline_card);
    baseline = [parameters = card.parameters](double rpm) {
      return calib::reduced_model_baseline(parameters, Eigen::VectorXd::Constant(1, rpm))(0);
    };
  }
  const auto s = calib::synthesise_measurements(baseline, spec);
  std::vector<Column> columns;
  for (const auto& c : s.columns) columns.emplace_back(c.name, c.values);
  py::dict truth;
  py::dict parameters;
  for (const auto& [name, value] : s.truth.parameters) parameters[py::str(name)] = value;
  truth["effect"] = s.truth.effect;
  truth["parameters"] = parameters;
  truth["covariate"] = s.truth.covariate;
  truth["largest_effect_kg_s"] = s.truth.largest_effect_kg_s;
  truth["largest_effect_noise_sd"] = s.truth.largest_effect_sigma;
  truth["noise_sd_kg_s"] = s.truth.noise_sd_kg_s;
  truth["speed_levels_rpm"] = s.truth.speed_levels_rpm;
  truth["replicates"] = s.truth.replicates;
  truth["rows"] = s.truth.rows;
  truth["seed"] = s.truth.seed;
  return py::make_tuple(columns, truth);
}

}  // namespace

void bind_discrepancy(py::module_& m) {
  m.def("analyse_discrepancy", &analyse, py::arg("columns"), py::arg("source"), py::arg("baseline_column"),
        py::arg("model_card"), py::arg("freedom"), py::arg("mechanisms"), py::arg("alpha"), py::arg("min_delta_aicc"),
        py::arg("flight_radius_m"), py::arg("reference_speed_rpm"), py::arg("speed_tolerance_rpm"), py::arg("notes"),
        "The discrepancy analysis of [(column, values), ...]: (report as `auger discrepancy --format json`, per-row "
        "residuals).");
  m.def("synthesise_measurements", &synthesise, py::arg("effect"), py::arg("magnitude_sigma"), py::arg("magnitude"),
        py::arg("critical_froude"), py::arg("noise_sd_kg_s"), py::arg("speeds_rpm"), py::arg("replicates"),
        py::arg("covariates"), py::arg("seed"), py::arg("flight_radius_m"), py::arg("baseline_card"),
        "Synthetic measured data with one planted mechanism: ([(column, values), ...], truth).");
  m.def("mechanism_names", &calib::standard_mechanism_names, "The mechanism library's names.");
}

}  // namespace auger::python
