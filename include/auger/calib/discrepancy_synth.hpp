#pragma once
// Synthetic measured data for the discrepancy analysis (`auger discrepancy synth`): a known baseline plus one planted
// mechanism of the library (mechanisms.hpp) or none, Gaussian noise, and a randomised (seeded) design: speeds,
// replicate counts, run order, covariates. Users check the method's power on their own design before they measure;
// the tests plant effects with it. Every random draw comes from one mt19937_64 seeded with `seed` through portable
// transforms (53-bit uniforms, Box–Muller normals), so a seed gives the same data on every platform.
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "auger/calib/discrepancy_data.hpp"
#include "auger/calib/mechanisms.hpp"

namespace auger::calib {

/// What to generate. A NaN / empty / zero field is drawn at random from the stated realistic range.
struct SyntheticMeasurementSpec {
  /// A name of standard_mechanism_names(): none, clearance_backflow, intake_saturation, centrifugal_rolloff,
  /// bulk_density_drift, moisture_cohesion.
  std::string effect = "none";
  /// Largest |planted effect| over the measured rows, in noise standard deviations. NaN (and `magnitude` NaN):
  /// uniform in [magnitude_sigma_min, magnitude_sigma_max].
  double magnitude_sigma = std::numeric_limits<double>::quiet_NaN();
  double magnitude_sigma_min = 1.0, magnitude_sigma_max = 8.0;
  /// Or the effect's strength in its own unit (overrides magnitude_sigma): clearance_backflow the leak L (kg/s),
  /// intake_saturation the capacity Q_max (kg/s), centrifugal_rolloff the slope k (1 per unit Fr),
  /// bulk_density_drift beta (1/m on hopper_level_m, 1/s on time_s), moisture_cohesion gamma (1/percent).
  double magnitude = std::numeric_limits<double>::quiet_NaN();
  /// centrifugal_rolloff: critical Froude number. NaN: the critical speed uniform between 30 % and 75 % of the way from
  /// the lowest to the highest measured speed (so the roll-off starts inside the measured range and is identifiable).
  double critical_froude = std::numeric_limits<double>::quiet_NaN();
  /// Measurement noise SD (kg/s). NaN: uniform in [noise_fraction_min, noise_fraction_max] x the mean baseline flow.
  double noise_sd_kg_s = std::numeric_limits<double>::quiet_NaN();
  double noise_fraction_min = 0.004, noise_fraction_max = 0.015;
  /// Speed levels (r/min). Empty: 5 to 9 evenly spaced levels from a lowest speed uniform in [40, 70] to a highest
  /// uniform in [120, 160] r/min, rounded to 1 r/min.
  std::vector<double> speeds_rpm;
  /// Rows per speed level. 0: uniform 2 to 5.
  int replicates = 0;
  /// Covariate columns to write besides the effect's own: time_s (run order x 60 s, the run order randomised),
  /// hopper_level_m (uniform 0.2-0.8 m per run), moisture_percent (uniform 10-14 % per run).
  std::vector<std::string> covariates;
  std::uint64_t seed = 1;
  MechanismSettings settings;  ///< flight radius (Froude number) of centrifugal_rolloff
};

/// What was planted (the sidecar JSON of `auger discrepancy synth`).
struct SyntheticTruth {
  std::string effect;
  /// The planted parameters under the names the analysis reports (leak_kg_s, inverse_capacity_s_per_kg,
  /// rolloff_slope, critical_froude, coefficient_per_<column>), plus max_intake_kg_s for intake_saturation.
  std::vector<std::pair<std::string, double>> parameters;
  std::string covariate;               ///< the column a drift or moisture effect acts through ("" otherwise)
  double largest_effect_kg_s = 0;      ///< max over rows of |planted - baseline| (noise-free)
  double largest_effect_sigma = 0;     ///< the same in noise SDs
  double noise_sd_kg_s = 0;
  std::vector<double> speed_levels_rpm;
  int replicates = 0;
  std::size_t rows = 0;
  std::uint64_t seed = 0;
};

struct SyntheticMeasurements {
  /// rpm, mass_flow_kg_s, baseline_kg_s (the noise-free simulation), then the covariates; rows in run order.
  std::vector<NamedColumn> columns;
  SyntheticTruth truth;
};

/// Baseline simulation: steady mass flow (kg/s) at a speed (r/min).
using BaselineFlow = std::function<double(double speed_rpm)>;

/// Generates one data set. Throws InputError for an unknown effect or covariate, a non-positive speed, noise SD or
/// magnitude, fewer than 2 speed levels, fewer than 1 replicate, or an effect the design cannot carry (roll-off on
/// fewer than 4 speeds, a magnitude that removes all of the flow); ModelError when the baseline is not positive.
SyntheticMeasurements synthesise_measurements(const BaselineFlow& baseline, const SyntheticMeasurementSpec& spec);

/// The data as the analysis reads it (baseline column `baseline_kg_s`).
MeasuredData synthetic_measured_data(const SyntheticMeasurements& synthetic);

/// The study conveyor's full-fill capacity rho_b A p n / 60 times a volumetric efficiency 0.93 (A = pi/4 (0.12^2 -
/// 0.035^2) m^2, p = 0.1 m, rho_b = 500.13 kg/m^3): a linear baseline of 0.805 kg/s at 100 r/min.
double study_conveyor_baseline_kg_s(double speed_rpm);

}  // namespace auger::calib
