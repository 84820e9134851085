#pragma once
// Residual checks that decide whether a fit is adequate (the verdict rules of docs/discrepancy.md): bias, lack of fit
// against pure error, runs of signs by speed, trend and curvature with speed, trend with time and with every other
// covariate. When the data have a time_s column the residual correlation in time is modelled as AR(1): rho is
// estimated by REML for e ~ (block means in time) + z + z^2 (z speed standardised) with AR(1) errors, and every
// test is done by generalised least squares on Prais–Winsten-transformed residuals and regressors (Prais & Winsten,
// Cowles Commission Discussion Paper 383 (1954)), so slow drift of the rig is not read as a mechanism.
// The family holds its level by Bonferroni: each available check is run at family_alpha / (number of available checks).
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "auger/calib/discrepancy_data.hpp"

namespace auger::calib {

struct ResidualCheck {
  std::string
      name;  ///< bias, lack_of_fit, stated_sd, runs_by_speed, speed_trend, speed_curvature, time_trend, trend_<column>
  double statistic = 0;  ///< t, F or z
  double p_value = 1;
  bool available = false;
  bool passed = true;  ///< p >= per-check alpha (or unavailable)
  std::string note;    ///< why unavailable
};

struct ResidualChecks {
  std::vector<ResidualCheck> checks;
  bool ar1_modelled = false;  ///< time_s present and enough rows: tests are GLS under AR(1)
  double ar1_rho = 0;         ///< the estimate used (0 when not modelled), clamped to [0, 0.95]
  /// std_kg_s given for every row: bias and the trends must also stand out of those sds (known-variance WLS z test,
  /// the larger p counts), and `stated_sd` (chi^2 of e/sd on n - k dof) tests whether the residuals exceed them.
  bool stated_sd_used = false;
  double family_alpha = 0.05, per_check_alpha = 0.05;
  bool all_pass = true;
  /// Names of the failed checks.
  std::vector<std::string> failed() const;
  /// "bias (p 0.0001), lack_of_fit (p 0.003)" or "none".
  std::string failed_text() const;
};

/// AR(1) coefficient of the residuals in time order: REML for e ~ (a mean per block of consecutive runs: 4 blocks from
/// 24 rows, else 2) + z + z^2 with AR(1) errors, on the grid 0, 0.01, ..., 0.95. The block means keep a level change of
/// the rig between blocks from being read as correlation. 0 when there is no time_s column or fewer than 8 rows.
double estimate_ar1_rho(const MeasuredData& data, const Eigen::VectorXd& residuals);

/// Runs the family of checks on `residuals` (measured - predicted) of a fit with `fitted_parameters` parameters.
ResidualChecks check_residuals(const MeasuredData& data, const Eigen::VectorXd& residuals, int fitted_parameters,
                               const std::vector<int>& speed_group, double family_alpha);

}  // namespace auger::calib
