#pragma once
// Calibration of the reduced compartment model (auger::reduced) against a table of averaged DEM outputs:
// the model's physical parameters as affine closures in normalised speed and contact parameters, fitted by
// weighted nonlinear least squares (auger::stats) on the model's steady state, with uncertainties and an
// identifiability report.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "auger/calib/model_card.hpp"
#include "auger/reduced/compartment_model.hpp"
#include "auger/reduced/ode_integrator.hpp"

namespace auger::calib {

/// One DEM run, averaged over its steady window. Unmeasured outputs are NaN and drop out of the fit.
struct DemObservation {
  double speed_rpm = 0.0;
  std::vector<double> contact_parameters;  ///< in the order of DemTable::contact_parameter_names
  double mass_flow_kg_s = 0.0;
  double conveying_fill = 0.0;        ///< mean fill per pitch downstream of the feed section (fraction of flight volume)
  double axial_velocity_m_s = 0.0;    ///< mean axial velocity of the bulk in the conveying section
  double backflow_kg_s = 0.0;         ///< mass flow back across the end of the feed section (through the clearance)
};

struct DemTable {
  std::vector<std::string> contact_parameter_names;  ///< e.g. surface_energy_J_m2, friction_pp, friction_pw
  std::vector<DemObservation> rows;
};

/// Model parameters the calibration can adjust.
enum class CalibratedParameter {
  volumetric_efficiency,   ///< eta0
  max_fill,                ///< phi_max
  backflow_coefficient,    ///< kappa_b
  intake_time_constant_s,  ///< tau_in
  fill_efficiency_slope,   ///< c_phi
  // Named extensions (the option must be enabled in CalibrationSetup::base):
  clearance_leak_mass_flow_kg_s,  ///< clearance_leak.leak_mass_flow_kg_s
  intake_saturation_max_kg_s,     ///< intake_saturation.max_intake_mass_flow_kg_s
  roll_off_critical_froude,       ///< centrifugal_roll_off.critical_froude
  roll_off_strength,              ///< centrifugal_roll_off.strength
  aeration_coefficient,           ///< bulk_density_drift.aeration_coefficient
};
std::string to_string(CalibratedParameter parameter);

/// theta = c0 + c_speed x_speed + sum_j c_j x_j with x_speed = n / n_ref - 1 and x_j = (c_j - c_j,ref) / c_j,scale:
/// a first-order expansion about the calibrated operating point (the study's response surfaces are smooth and
/// nearly linear over the Box-Behnken box), optionally with square terms c_jj x_j^2 (curvature over a wide range of
/// a contact parameter, e.g. the campaign's allowed box). Every coefficient is a fitted parameter.
struct ParameterClosure {
  CalibratedParameter parameter = CalibratedParameter::volumetric_efficiency;
  double initial_value = 0.9;            ///< start for c0
  bool speed_term = false;               ///< fit c_speed
  std::vector<std::size_t> contact_terms;  ///< indices into DemTable::contact_parameter_names
  std::vector<std::size_t> square_terms{};  ///< indices whose square x_j^2 is a term too (after the linear ones)
  std::vector<std::pair<std::size_t, std::size_t>> product_terms{};  ///< (j, k): an interaction term x_j x_k
  std::vector<std::size_t> cube_terms{};  ///< indices whose cube x_j^3 is a term (a response that bends twice)
  /// indices j of speed x contact interactions x_speed x_j (last): a speed slope that depends on the contact point.
  /// Only the volumetric efficiency's closure can have them (the card carries them as contact terms of
  /// efficiency_speed_slope); they need speed_term.
  std::vector<std::size_t> speed_contact_terms{};
};

/// Number of fitted coefficients of a closure: base, speed, linear, square, product, cube, speed x contact terms.
std::size_t coefficient_count(const ParameterClosure& closure);

struct ObservationUncertainty {  ///< standard deviations used as weights (residual = (model - data) / sd)
  double mass_flow_kg_s = 0.005;
  double conveying_fill = 0.01;
  double axial_velocity_m_s = 0.002;
  double backflow_kg_s = 0.002;
};

struct CalibrationSetup {
  reduced::ReducedModelParameters base;  ///< everything not calibrated (geometry, density, options)
  std::vector<ParameterClosure> closures;
  double reference_speed_rpm = 100.0;
  std::vector<double> contact_reference;  ///< c_j,ref (defaults: the table's means)
  std::vector<double> contact_scale;      ///< c_j,scale (defaults: half the table's range)
  ObservationUncertainty uncertainty;
  bool use_mass_flow = true, use_fill = true, use_axial_velocity = true, use_backflow = true;
  double confidence_level = 0.95;
};

struct FittedCoefficient {
  /// "<parameter>.base", ".speed", ".<contact>", ".<contact>^2", ".<contact>*<contact2>", ".<contact>^3",
  /// ".speed*<contact>"
  std::string name;
  double estimate = 0.0, std_error = 0.0, ci_low = 0.0, ci_high = 0.0;
  bool identified = true;  ///< false: relative standard error > 0.5 or |correlation| > 0.98 with another coefficient
};

struct CalibrationResult {
  std::vector<FittedCoefficient> coefficients;
  Eigen::MatrixXd covariance, correlation;
  double condition_number = 0.0;  ///< of the weighted Jacobian at the optimum
  double rss = 0.0;               ///< weighted residual sum of squares (chi-square if the sds are right)
  int degrees_of_freedom = 0;
  bool converged = false;
  std::vector<std::string> findings;  ///< plain-language identifiability notes
  CalibrationSetup setup;             ///< with the references and scales actually used

  /// Model parameters at a speed and contact point, from the fitted closures.
  reduced::ReducedModelParameters parameters_at(double speed_rpm, const std::vector<double>& contacts) const;
  /// Speed-general model parameters at a contact point (for a model card or transient runs with speed steps): the
  /// closures at the reference speed, the efficiency closure's speed term carried as efficiency_speed_slope.
  /// Throws ModelError when another parameter has a speed term (the model has no place for it).
  reduced::ReducedModelParameters model_parameters(const std::vector<double>& contacts) const;
};

/// A model card from a steady calibration: [parameters] = model_parameters(contact reference), one [[contact]] per
/// contact parameter (reference and scale the fit used) and one [[contact_term]] per fitted contact coefficient, so
/// that resolve_card_parameters(card, {{name, value}, ...}) == parameters_at(speed, contacts) at every speed.
/// `contact_names` are the DemTable's. Provenance is left for the caller.
ReducedModelCard card_from_calibration(const CalibrationResult& result, const std::vector<std::string>& contact_names);
/// Writes the fit's coefficient covariance and, when the fit observed the mass flow alone, its residual standard
/// deviation in kg/s (sd · √(RSS/dof)) into the card's [uncertainty] (prediction intervals).
void attach_fit_uncertainty(ReducedModelCard& card, const CalibrationResult& result);

/// Fits the closures. Throws InputError on an unusable table/setup, NumericalError when the fit fails.
CalibrationResult calibrate_reduced_model(const DemTable& table, const CalibrationSetup& setup);

/// A start-up run: outflow of an initially empty screw at constant speed, sampled at increasing times (DEM mass-flow
/// sensor at the discharge).
struct StartUpRun {
  double speed_rpm = 100.0;
  std::vector<double> time_s;
  std::vector<double> outflow_kg_s;
};

struct StartUpCalibrationSetup {
  reduced::ReducedModelParameters base;                      ///< initial values of the fitted parameters, and the rest
  std::vector<reduced::SensitivityParameter> parameters;     ///< which to fit (constants, no closures)
  double outflow_sd_kg_s = 0.005;                            ///< residual weight
  double confidence_level = 0.95;
  reduced::OdeIntegratorOptions integrator{};                ///< tolerances of the transient runs
};

/// Fits model parameters to start-up transients (which, unlike steady tables, carry the intake time constant).
/// The least-squares Jacobian comes from CVODES forward sensitivities, not from finite differences.
/// The result's setup holds base-only closures of the fitted parameters, so parameters_at() works.
CalibrationResult calibrate_start_up(const std::vector<StartUpRun>& runs, const StartUpCalibrationSetup& setup);

/// Simulated start-up outflow (optionally with seeded Gaussian noise of sd noise_sd_kg_s) at the given times.
StartUpRun synthesize_start_up_run(const reduced::ReducedModelParameters& parameters, double speed_rpm,
                                   const std::vector<double>& times_s, double noise_sd_kg_s, std::uint64_t seed);

/// Markdown summary: coefficient table (estimate, standard error, interval, identified) and the findings.
std::string format_calibration_report(const CalibrationResult& result);

/// Model parameters given closure coefficients (in CalibrationResult::coefficients order).
reduced::ReducedModelParameters apply_closures(const CalibrationSetup& setup, const Eigen::VectorXd& coefficients,
                                               double speed_rpm, const std::vector<double>& contacts);

/// Synthetic "DEM" table for development and tests: the reduced model's steady state at every (speed, contact point)
/// with the planted coefficients, plus seeded Gaussian noise of the setup's standard deviations.
DemTable synthesize_dem_table(const CalibrationSetup& truth, const Eigen::VectorXd& planted_coefficients,
                              const std::vector<std::string>& contact_names, const std::vector<double>& speeds_rpm,
                              const std::vector<std::vector<double>>& contact_points, std::uint64_t seed);

}  // namespace auger::calib
