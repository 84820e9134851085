#pragma once
// A reduced-model calibration set up from a table of averaged DEM runs (one row per run): the closures written as
// text (PARAM[:speed][:CONTACT,...]), the observables and their weights, the rows held out. Shared by `auger reduced
// fit` (CSV) and the Python module (pandas DataFrame); the table is reached through callbacks, so calib stays free of
// file formats.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "auger/calib/reduced_calibration.hpp"

namespace auger::calib {

/// Numeric columns of a truth table by name. `required` throws InputError (naming the table, with a suggestion)
/// when the column is missing or a cell is not a number; `optional` gives NaN for a missing column or an empty cell.
struct TruthTableColumns {
  std::size_t rows = 0;
  std::function<bool(const std::string& name)> has;
  std::function<std::vector<double>(const std::string& name)> required;
  std::function<std::vector<double>(const std::string& name)> optional;
};

struct ReducedFitSpec {
  reduced::ReducedModelParameters base;  ///< fixed parameters and initial values (a card's, or the defaults)
  /// PARAM[:speed][:CONTACT,...] each; CONTACT^2 / CONTACT^3 add a square / cube term, A*B an interaction,
  /// speed*CONTACT a speed x contact interaction (with :speed:). Empty: the volumetric efficiency with `contacts`
  /// and `speed_term`, plus a constant back-flow coefficient when the table has backflow_kg_s and it is observed.
  std::vector<std::string> closures;
  std::vector<std::string> contacts;
  /// Contact columns that become card inputs without a term (the surrogate is flat in them: e.g. terms the data
  /// did not identify and that were dropped), so that a campaign may still pass them; after the closures' own.
  std::vector<std::string> inputs;
  bool speed_term = false;
  std::vector<std::string> observe{"flow", "fill", "velocity", "backflow"};  ///< fitted observables
  double flow_sd_kg_s = 0.005;             ///< weight of the mass flow (standard deviation of a run's mean)
  double fill_sd = 0.01;                   ///< weight of the fill
  std::vector<std::size_t> hold_out_rows;  ///< 1-based data rows kept out of the fit
};

struct ReducedFitProblem {
  CalibrationSetup setup;
  std::vector<std::string> contact_names;  ///< columns the closures use, in the order they are first named
  DemTable fitted, held_out;
  std::vector<std::size_t> fitted_rows, held_out_rows;  ///< 1-based data rows of each
};

/// The calibration problem of a truth table (columns rpm, mass_flow_kg_s, optional fill_ratio, axial_velocity_m_s,
/// backflow_kg_s, and the contact columns). Throws InputError naming the closure, observable or row, with a fix.
ReducedFitProblem make_reduced_fit_problem(const TruthTableColumns& table, const ReducedFitSpec& spec);

/// `name` as a calibratable parameter; InputError (where: `spec`) with a suggestion otherwise.
CalibratedParameter parse_calibrated_parameter(const std::string& name, const std::string& spec);

}  // namespace auger::calib
