#pragma once
// The reduced model against transients of the full conveyor (DEM): a start-up from empty or a speed step,
// observed as the discharge flow averaged over windows of whole revolutions (the pulsation of the flight end at
// the outlet cancels in each) and the holdup of the conveying section at the window ends. Compares a card with
// such a run (per-window errors, steady flow, time scales) and fits the card's dynamic parameters to runs
// (weighted nonlinear least squares on log-parameters, with intervals and an identifiability verdict).
#include <filesystem>
#include <string>
#include <vector>

#include "auger/calib/model_card.hpp"
#include "auger/reduced/compartment_model.hpp"

namespace auger::calib {

/// A measured transient in consecutive windows from t = 0: window j spans [end_{j-1}, end_j] (end_{-1} = 0); when
/// `window_end_s` is empty the windows are of equal length W (end_j = (j + 1) W).
struct TransientObservation {
  std::string name;                 ///< e.g. the DEM run directory
  reduced::SpeedSchedule schedule;  ///< the run's speeds; the screw is empty at t = 0
  double window_s = 0.0;            ///< W, the nominal window length
  std::vector<double> window_end_s;  ///< the windows' end times (DEM: on the time-step grid), or empty
  std::vector<double> mass_flow_kg_s;       ///< mean discharge flow over each window
  std::vector<double> conveying_holdup_kg;  ///< conveying-section holdup at each window end (NaN: not measured)
};

/// Reads a DEM run's samples.csv (columns time_s = end of each sample window, mass_flow_kg_s, holdup_kg) and
/// averages the samples into windows of `revolutions_per_window` revolutions at `speed_rpm` (the sample interval
/// must divide the window to within 1 %: the DEM snaps sample ends to its time step; the run must start empty at
/// t = 0). The flow of a window is the duration-weighted mean of its samples. InputError naming file, row and column
/// otherwise.
TransientObservation read_dem_transient(const std::filesystem::path& samples_csv, double speed_rpm,
                                        int revolutions_per_window = 1);

/// A finished DEM run of the full conveyor from an empty start: its run directory's samples.csv as an observation,
/// and from run.json its speed and the values of the named contact parameters (the card's contact inputs).
struct DemTransientRun {
  TransientObservation observation;
  std::vector<std::pair<std::string, double>> contact_settings;  ///< name = value, in the order asked for
  std::vector<double> end_holdup_per_pitch_kg;  ///< run.json holdup_per_pitch_kg: mass per lead-wide bin at the end
};

/// Holdup per pitch along the screw (hopper end first), model at the run's end against the DEM's last snapshot, in
/// units of the model's full-pitch mass rho_b A p (the reduced model's fill). Pitches beyond the model's screw are
/// left out.
struct PitchFillComparison {
  std::vector<double> dem_fill, model_fill;
  double max_abs_difference = 0.0;  ///< over the conveying pitches (past the feed section)
};
struct TransientPrediction;
/// `prediction`: the model's prediction for `run` (its state at the last window end).
PitchFillComparison compare_pitch_fill(const reduced::ReducedModelParameters& parameters, const DemTransientRun& run,
                                       const TransientPrediction& prediction);
/// InputError naming the file and key when run.json lacks a contact parameter or the run is not a full conveyor.
DemTransientRun read_dem_transient_run(const std::filesystem::path& run_dir,
                                       const std::vector<std::string>& contact_names, int revolutions_per_window = 1);

/// The model's prediction for the observation's windows.
struct TransientPrediction {
  std::vector<double> window_end_s, mass_flow_kg_s, conveying_holdup_kg;
  Eigen::VectorXd final_state;  ///< the model's state at the last window end (cells as CompartmentModel lays them)
};
TransientPrediction predict_transient(const reduced::ReducedModelParameters& parameters,
                                      const TransientObservation& observation);

/// Errors of a model against one observation.
struct TransientComparison {
  std::string name;
  double final_flow_kg_s = 0.0;  ///< the observation's mean flow over its second half (the steady part of a start-up)
  double model_final_flow_kg_s = 0.0;  ///< the model's over the same windows
  double steady_flow_relative_error = 0.0;  ///< model / observation - 1 over the second half
  /// sqrt(mean over the first `start_up_windows` windows of ((model - observed flow) / final flow)^2)
  double start_up_flow_rms_relative = 0.0;
  int start_up_windows = 0;
  double holdup_rms_relative = 0.0;  ///< RMS of (model - observed holdup) / observed final holdup (NaN: none)
  TransientPrediction prediction;
};
TransientComparison compare_transient(const reduced::ReducedModelParameters& parameters,
                                      const TransientObservation& observation, int start_up_windows = 10);

struct FittedDynamicParameter {
  std::string name;  ///< a settable parameter name (calib::settable_parameter_names)
  double value = 0.0, std_error = 0.0, ci_low = 0.0, ci_high = 0.0;  ///< 95 % (a log-parameter's mapped back)
  bool identified = false;  ///< the linearised 95 % interval value +- t se excludes zero
};

struct TransientFit {
  reduced::ReducedModelParameters parameters;  ///< the start values with the fitted ones set
  std::vector<FittedDynamicParameter> fitted;
  double rss = 0.0;  ///< weighted residual sum of squares
  long degrees_of_freedom = 0;
  bool converged = false;
  std::string status;
  std::vector<std::string> notes;  ///< identifiability and misfit remarks, for a user
};

/// Fits the named parameters (e.g. intake_time_constant_s, max_fill, volumetric_efficiency, fill_efficiency_slope)
/// to the observations: the signed slopes (fill_efficiency_slope, efficiency_speed_slope) as they are, the others
/// through their logarithm (they must start positive). Residuals: per-window flow over sd_flow and holdup over sd_holdup, each sd the scatter of that
/// series over its observation's second half (at least 0.5 % of its mean), so flow and holdup weigh alike.
/// Throws InputError for an unknown or non-positive start parameter, ModelError when nothing can be fitted.
TransientFit fit_transient(const reduced::ReducedModelParameters& start, const std::vector<std::string>& names,
                           const std::vector<TransientObservation>& observations);

/// Refits the card's parameters `names` on DEM runs made at one contact point: the card resolved there is the
/// start, and each fitted value moves the card's reference value by the same amount (the contact terms are affine,
/// so the card then reproduces the fit at that point). InputError when the runs are at different contact points.
struct CardTransientFit {
  ReducedModelCard card;
  TransientFit fit;
};
CardTransientFit refit_card_dynamics(const ReducedModelCard& card, const std::vector<std::string>& names,
                                     const std::vector<DemTransientRun>& runs);

}  // namespace auger::calib
