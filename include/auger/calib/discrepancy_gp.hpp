#pragma once
// Non-parametric model discrepancy for the `unexplained` verdict (Kennedy & O'Hagan, J. R. Stat. Soc. B 63 (2001)
// 425-464): measured = baseline + delta(speed, time) + noise, delta a Gaussian process with the additive covariance
//   k = s_c^2 + s_n^2 exp(-(n - n')^2 / (2 l_n^2)) + s_t^2 exp(-(t - t')^2 / (2 l_t^2))   (time term only with time_s)
// and white noise sigma^2 (Rasmussen & Williams, Gaussian Processes for Machine Learning (2006), eqs. 2.25-2.30).
// Hyperparameters maximise the log marginal likelihood (coordinate search in log space, bounded). The speed part
// (constant + speed term) is the corrected prediction at a speed; the time part is the rig's drift.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "auger/calib/discrepancy_data.hpp"

namespace auger::calib {

struct GpHyperparameters {
  double constant_sd_kg_s = 0, speed_sd_kg_s = 0, speed_length_rpm = 0, time_sd_kg_s = 0, time_length_s = 0,
         noise_sd_kg_s = 0;
  bool uses_time = false;
};

struct GpLevelPrediction {
  double speed_rpm = 0, baseline_kg_s = 0;             ///< baseline: mean of the rows' baseline at this level
  double correction_kg_s = 0;                          ///< posterior mean of the speed part of delta
  double corrected_kg_s = 0;                           ///< baseline + correction
  double ci95_low = 0, ci95_high = 0;                  ///< of the corrected mean flow (posterior of the speed part)
  double prediction95_low = 0, prediction95_high = 0;  ///< of a new run: adds noise and the time part's prior variance
};

struct GpDiscrepancy {
  bool available = false;
  std::string note;
  GpHyperparameters hyper;
  double log_marginal_likelihood = 0;
  std::vector<GpLevelPrediction> levels;                              ///< one per measured speed level, by speed
  double largest_correction_kg_s = 0, largest_correction_at_rpm = 0;  ///< largest |speed part| over the levels
  double time_part_range_kg_s = 0;  ///< max - min of the time part's posterior mean over the rows (0 without time)
  Eigen::VectorXd loo_predicted;    ///< per row: baseline + delta from the fit without the row's holdout group
  double loo_rmse = 0, baseline_loo_rmse = 0, loo_gain_percent = 0;
};

/// Fits the GP to y = measured - baseline_prediction; `holdouts` the leave-one-out groups (one speed level or one row
/// each), refitted (hyperparameters included) without each group; `baseline_loo_rmse` the baseline's on the same
/// groups.
GpDiscrepancy fit_gp_discrepancy(const MeasuredData& data, const Eigen::VectorXd& baseline_prediction,
                                 const std::vector<int>& speed_group,
                                 const std::vector<std::vector<std::size_t>>& holdouts, double baseline_loo_rmse);

}  // namespace auger::calib
