#pragma once
// The discrepancy analysis against the reduced model (`auger discrepancy --model CARD`): the baseline is the reduced
// model's steady-state prediction at each measured speed, and a chosen mechanism is built into the ODE model itself
// (its option in reduced::ReducedModelParameters switched on and its parameters refitted through the steady-state
// solver), not only bolted onto the output.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "auger/calib/discrepancy.hpp"
#include "auger/calib/model_card.hpp"
#include "auger/calib/reduced_calibration.hpp"
#include "auger/reduced/compartment_model.hpp"

namespace auger::calib {

/// reduced::predict_steady_mass_flow at every row's speed (one solve per distinct speed), kg/s.
Eigen::VectorXd reduced_model_baseline(const reduced::ReducedModelParameters& parameters, const Eigen::VectorXd& speed_rpm);

/// A mechanism refitted inside the reduced model.
struct EmbeddedMechanismFit {
  std::string mechanism;
  bool available = false;  ///< false when the reduced model has no hook for this mechanism (see note)
  std::string note;        ///< what was done, or why it could not be
  reduced::ReducedModelParameters parameters;  ///< the card's parameters with the option enabled and fitted
  std::vector<ParameterEstimate> estimates;    ///< freedom parameters (as in the analysis), then the option's
  double rss = 0, rmse = 0, aicc = 0;
  double loo_rmse = 0;        ///< leave one speed level out (one row without replicates), refitted inside the model
  bool converged = false;
  Eigen::VectorXd predicted;  ///< per row
};

/// Names of the reduced-model options each library mechanism maps to ("" when none).
std::string reduced_model_hook(const std::string& mechanism);

/// Refits `mechanism` inside the reduced model (options of ReducedModelParameters): clearance_backflow ->
/// clearance_leak.leak_mass_flow_kg_s, intake_saturation -> intake_saturation.max_intake_mass_flow_kg_s,
/// centrifugal_rolloff -> centrifugal_roll_off.{critical_froude, strength}. The freedom applies to the model output as
/// in the analysis. `output_level` (the analysis' fit of the same mechanism) supplies start values.
EmbeddedMechanismFit fit_mechanism_in_reduced_model(const MeasuredData& data, const reduced::ReducedModelParameters& card,
                                                    const CandidateResult& output_level, BaselineFreedom freedom);

/// The reduced model judged against DEM runs it was not calibrated on (`auger study`): the DEM is the measurement.
struct ReducedModelJudgement {
  DiscrepancyReport report;             ///< the analysis with the card's steady state as the baseline
  std::string verdict;                  ///< none | explained | ambiguous | unexplained
  /// The explaining mechanism when explained; otherwise the verdict word (none, ambiguous: a+b, unexplained).
  std::string selected;
  double base_rmse = 0, base_loo_rmse = 0;          ///< the card alone on the held-out runs, kg/s
  double extended_rmse = 0, extended_loo_rmse = 0;  ///< with the selected mechanism (output level), kg/s
  double loo_rmse_reduction_percent = 0;            ///< 100 (1 - extended / base) of the LOO RMSE
  /// The selected mechanism refitted inside the reduced model (available = false when it has no hook or for none).
  EmbeddedMechanismFit embedded;
  std::vector<std::string> summary;     ///< the analysis' sentences plus the in-model refit
};

/// Treats the DEM runs `held_out` (speeds the card was not calibrated on; mass_flow_kg_s and speed_rpm used, other
/// outputs ignored) as measured data and runs the discrepancy analysis with the card's steady state as the baseline;
/// the selected mechanism is then refitted inside the reduced model. `source` names the runs in messages; `std_kg_s`
/// (empty, or one per run) becomes the std_kg_s column (error bars only).
/// Throws InputError when the runs cannot support the analysis (fewer than 3 runs, a single speed, a NaN or negative
/// flow), ModelError/NumericalError from the model.
ReducedModelJudgement judge_reduced_against_truth(const ReducedModelCard& card, const std::vector<DemObservation>& held_out,
                                                  const DiscrepancyOptions& options = {},
                                                  const std::string& source = "held-out DEM runs",
                                                  const std::vector<double>& std_kg_s = {});

}  // namespace auger::calib
