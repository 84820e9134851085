#pragma once
// Discrepancy analysis: where can a calibrated screw-throughput simulation not be trusted, and why.
// 1. fit the baseline with the allowed freedom and report its error (RMSE, leave-one-speed-out RMSE, bias);
// 2. diagnose the residuals (trend with speed and covariates, runs test, Durbin–Watson, lack of fit,
//    Breusch–Pagan and Levene) and say in words which pattern is present;
// 3.-4. check the baseline (discrepancy_checks.hpp: bias, lack of fit, runs, trends; GLS under AR(1) with time_s) and
//    give one of four verdicts: `none` (the baseline passes every check), `explained` (one mechanism of the library
//    clears the threshold, passes the checks itself and has its parameters identified inside the data), `ambiguous`
//    (two or more do so within delta AICc < 2: named, with the measurement that would separate them) or
//    `unexplained` (no mechanism passes: what is wrong, and a Gaussian-process discrepancy, discrepancy_gp.hpp);
// 5. measure the gain (LOO RMSE before/after, parameter CIs, physical reading).
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "auger/calib/discrepancy_checks.hpp"
#include "auger/calib/discrepancy_data.hpp"
#include "auger/calib/discrepancy_gp.hpp"
#include "auger/calib/discrepancy_statistics.hpp"
#include "auger/calib/mechanisms.hpp"

namespace auger::calib {

/// The outcome of the analysis (docs/discrepancy.md, "Verdicts").
enum class Verdict { none, explained, ambiguous, unexplained };
/// "none", "explained", "ambiguous", "unexplained".
std::string to_string(Verdict verdict);

struct DiscrepancyOptions {
  BaselineFreedom freedom = BaselineFreedom::none;
  /// Selection threshold: a mechanism is chosen only when all conditions hold.
  double alpha = 0.01;            ///< nested F test against the baseline: p < alpha
  double min_delta_aicc = 4.0;    ///< AICc(baseline) - AICc(mechanism) > min_delta_aicc
  /// Also require a leave-one-out RMSE strictly lower than the baseline's. Off by default: on the randomised
  /// acceptance scan (docs/discrepancy.md) it prevented no false positive (F test and AICc already reject them) but
  /// vetoed 12 of 178 strong roll-offs, whose refit without the top speed level cannot place the critical speed
  /// and extrapolates badly. The LOO RMSE is always computed and reported as the gain, with a warning when it rises.
  bool require_loo_gain = false;
  /// Family-wise level of the residual checks (Bonferroni over the available checks) that reject a fit. 0.03 was
  /// fixed on the tuning seeds of docs/discrepancy.md ("Verdict rates") before the acceptance scan.
  double check_family_alpha = 0.03;
  /// Mechanisms that explain the data within this AICc of the best are tied: the verdict is `ambiguous`.
  double ambiguity_delta_aicc = 2.0;
  /// Significance level for the diagnostics' words ("residuals grow with speed" etc.).
  double diagnostic_alpha = 0.01;
  /// Mechanisms to try (names from standard_mechanism_names()); empty: all.
  std::vector<std::string> mechanisms;
  MechanismSettings settings;
  double speed_resolution_rpm = 1e-6;  ///< speeds closer than this are one replicate level
};

/// One fit (baseline or baseline + mechanism) and its error measures.
struct CandidateResult {
  std::string name, explanation;
  std::string family;  ///< the mechanism family (name, or the nested member's name for a shaped member)
  /// Another member of the same family represents it in the verdict (docs/discrepancy.md "Families"); never chosen.
  bool superseded = false;
  bool applicable = true;
  std::string not_applicable_reason;
  int k = 0;                     ///< fitted parameters in all (freedom + mechanism + chosen shape)
  int mechanism_parameters = 0;
  int chosen_shape_parameters = 0;  ///< a shaped member's exponent chosen from {1, 2}: counted in k
  std::vector<ParameterEstimate> parameters;  ///< freedom parameters first (scale, offset), then the mechanism's
  double rss = 0, rmse = 0, bias = 0;         ///< bias = mean(measured - predicted)
  double aicc = 0, delta_aicc = 0;            ///< delta = AICc(baseline) - AICc(this): positive is better
  double loo_rmse = 0;                        ///< leave-one-speed-out (or leave-one-row-out) RMSE, all levels
  FTestResult f_test;                         ///< nested against the baseline
  bool passes_threshold = false, chosen = false;
  bool converged = true;
  std::string implausible;                    ///< why the fitted parameters are unphysical (never chosen then)
  std::string unidentified;                   ///< why the parameters are not identified inside the data
  ResidualChecks checks;                      ///< the residual checks of this fit
  bool explains = false;  ///< passes_threshold AND checks.all_pass AND identified: a candidate for `explained`
  Eigen::VectorXd fitted_x;                   ///< freedom then mechanism parameters
  std::string reading;                        ///< physical reading of the parameters
  Eigen::VectorXd predicted;                  ///< per row
  Eigen::VectorXd loo_predicted;              ///< per row, from the fit without the row's speed level
};

struct Diagnostics {
  Eigen::VectorXd residuals;     ///< measured - predicted, per row
  double bias = 0, bias_t = 0, bias_p = 1;
  CorrelationResult speed_trend; ///< residual vs rpm
  double curvature_p = 1;        ///< t-test p of the quadratic term in residual ~ 1 + rpm + rpm^2
  RunsTestResult runs;           ///< signs ordered by speed
  DurbinWatsonResult durbin_watson;
  std::string durbin_watson_order;  ///< "time_s" or "row order (no time_s column)"
  FTestResult lack_of_fit, levene;
  FTestResult breusch_pagan;  ///< on speed; with replicates on deviations from the speed-level means
  struct Covariate {
    std::string name;
    CorrelationResult trend;
  };
  std::vector<Covariate> covariates;
  std::vector<std::string> patterns;  ///< words: "constant shortfall of ...", "residuals grow with speed", ...
};

struct DiscrepancyReport {
  std::string source, baseline_name;
  BaselineFreedom freedom = BaselineFreedom::none;
  DiscrepancyOptions options;
  std::size_t n = 0, speed_levels = 0;
  bool replicates = false;       ///< some speed level has more than one row
  std::string loo_scheme;        ///< "leave one speed level out" or "leave one row out"
  std::vector<int> speed_group;  ///< level id per row
  CandidateResult baseline;      ///< the `none` fit
  std::vector<CandidateResult> candidates;  ///< every mechanism including `none` (index 0)
  std::size_t chosen = 0;        ///< index into candidates: the explaining mechanism, else 0 (`none`)
  Verdict verdict = Verdict::none;
  std::string selected;          ///< the mechanism (family) when the verdict is `explained`, else empty
  std::string selected_member;   ///< the family member that explains (e.g. intake_saturation_shaped), else empty
  std::vector<std::string> ambiguous_with;  ///< the tied mechanism families when `ambiguous` (best first)
  std::string separating_measurement;       ///< when `ambiguous`: what to measure to tell them apart
  std::string what_is_wrong;                ///< when `unexplained`: size and where in speed / time
  GpDiscrepancy gp;                         ///< when `unexplained`: the non-parametric discrepancy
  Diagnostics before, after;
  std::string threshold;         ///< the selection rule in words
  std::vector<std::string> summary;  ///< the findings in sentences
  const CandidateResult& chosen_candidate() const { return candidates.at(chosen); }
};

/// Runs the analysis. Throws InputError when the data cannot support it (fewer rows than parameters + 2, no baseline,
/// unknown mechanism names), NumericalError when a fit produces NaN.
DiscrepancyReport analyse_discrepancy(const MeasuredData& data, const DiscrepancyOptions& options = {});

/// Residual diagnostics of one set of predictions (`fitted_parameters` for the lack-of-fit df).
Diagnostics diagnose_residuals(const MeasuredData& data, const Eigen::VectorXd& predicted, int fitted_parameters,
                               const std::vector<int>& speed_group, double alpha);

}  // namespace auger::calib
