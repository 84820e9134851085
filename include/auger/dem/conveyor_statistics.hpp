#pragma once
// Output analysis of a DEM conveyor run: where the start-up transient ends (MSER-5) and the steady mean with a
// confidence interval from non-overlapping batch means.
//
// Method. A sampled signal x_1..x_n (e.g. the mass flow in consecutive time windows) is truncated at the MSER-5
// point d (White 1997, Simulation 69(6) 323; White, Cobb & Spratt 2000, WSC): batch means of 5 samples z_j are
// formed and d minimises the marginal standard error  Σ_{j>d} (z_j − z̄_d)² / (m − d)²  over d <= m/2. The
// remaining samples are cut into k equal non-overlapping batches (Schmeiser 1982, Oper. Res. 30(3) 556: 10–30
// batches); the batch means are treated as independent normal, so the interval is
//   x̄ ± t_{k−1, 1−α/2} · s_b / √k,   s_b² the sample variance of the batch means
// (Law, Simulation Modeling and Analysis, 5th ed., §9.5.3). The batches must be much longer than the signal's
// correlation time; `lag1_batch_correlation` reports the lag-1 correlation of the batch means as a check.
//
// Periodic forcing. A signal with a deterministic period T (the full conveyor's discharge pulsates once per screw
// revolution as the flight end passes the outlet) violates that assumption whenever a batch is not a whole number
// of periods: the batch means then carry the phase of the cycle and are negatively correlated. The cycle-
// synchronous variant averages the signal over whole periods first (cycle means over [t_end − (j+1)T, t_end − jT],
// anchored at the end of the record, each sample window weighted by its overlap with the cycle), truncates the
// cycle-mean series by MSER with batch size 1 (each cycle mean is already a batch of T/Δt samples), and forms the
// batches from whole cycles (k = min(batches, cycles kept), ⌊kept/k⌋ cycles each; the t interval has k − 1
// degrees of freedom). The periodic component then cancels exactly in every batch mean.
#include <cstddef>
#include <vector>

namespace auger::dem {

/// Standard normal quantile Φ⁻¹(p), 0 < p < 1 (Acklam's rational approximation refined by one Halley step;
/// relative error below 1e-12).
double normal_quantile(double p);
/// Student-t quantile t_{ν}(p) for ν >= 1 degrees of freedom: the Cornish–Fisher expansion of Abramowitz &
/// Stegun 26.7.5 for ν >= 4 (error < 2e-4 at p = 0.975), exact closed forms for ν = 1, 2, and a Newton solve on
/// the exact CDF for ν = 3.
double student_t_quantile(double p, double degrees_of_freedom);

/// MSER-5 truncation point: the number of leading samples to discard (a multiple of `batch`, at most n/2).
std::size_t mser_truncation(const std::vector<double>& samples, std::size_t batch = 5);

struct BatchMeansEstimate {
  double mean = 0.0;              ///< grand mean of the samples used
  double half_width = 0.0;        ///< confidence-interval half width
  double standard_error = 0.0;    ///< s_b / √k
  double confidence = 0.95;
  std::size_t batches = 0;        ///< k
  std::size_t batch_size = 0;     ///< samples per batch
  std::size_t samples_used = 0;   ///< k · batch_size (the trailing samples; the remainder at the start is dropped)
  double lag1_batch_correlation = 0.0;  ///< lag-1 autocorrelation of the batch means (should be near 0)
};
/// Non-overlapping batch means over all of `samples` (k batches, k >= 2, at least one sample per batch).
/// Throws InputError when there are fewer samples than batches.
BatchMeansEstimate batch_means(const std::vector<double>& samples, std::size_t batches = 10,
                               double confidence = 0.95);

struct SteadyStateEstimate {
  std::size_t warmup_samples = 0;  ///< MSER-5 truncation point (cycle mode: samples whose window ends before the start)
  double steady_start_time_s = 0.0;  ///< time of the first sample kept (cycle mode: start of the first cycle kept)
  BatchMeansEstimate estimate;     ///< batch means over the samples after the truncation point
  bool enough_data = false;        ///< at least 2 samples per batch remain after truncation (cycle mode: >= batches cycles)
  /// Cycle mode only (period_s > 0): the period, the whole cycles in the record, those cut as warm-up, and the
  /// cycles per batch (estimate.batch_size then counts cycles too).
  double period_s = 0.0;
  std::size_t cycles = 0;
  std::size_t warmup_cycles = 0;
};
/// MSER-5 truncation then batch means of the rest. `times_s` (optional, same length) only labels the start.
/// With too few samples after truncation, `enough_data` is false and the estimate uses what remains (when at
/// least 2 samples) or is NaN-free zero with half width infinity.
SteadyStateEstimate steady_state_mean(const std::vector<double>& samples, const std::vector<double>& times_s = {},
                                      std::size_t batches = 10, double confidence = 0.95);

/// Whole-period means of a piecewise-constant signal: sample k is the mean over (window_end_s[k−1],
/// window_end_s[k]] (the first over (first_window_start_s, window_end_s[0]]). Cycles are anchored at the last
/// window end t_e: cycle j (in time order) covers [t_e − (m−j)·T, t_e − (m−j−1)·T], m = the number of whole
/// periods in the record. Each cycle mean is Σ_k overlap_k·value_k / T. Returns the means in time order and,
/// in `first_cycle_start_s` (optional), the start of the first cycle. Throws InputError for period <= 0,
/// unsorted times or mismatched sizes.
std::vector<double> cycle_means(const std::vector<double>& values, const std::vector<double>& window_end_s,
                                double first_window_start_s, double period_s, double* first_cycle_start_s = nullptr);

/// Cycle-synchronous steady state (see the header comment): cycle means of period `period_s`, MSER truncation
/// of the cycle series (batch size 1, at most half of it), then batch means over whole cycles. `warmup_samples`
/// counts the samples whose window ends at or before the steady start. With fewer than 2 cycles after the
/// truncation the estimate is the one cycle's mean (or 0) with an infinite half width and enough_data false.
SteadyStateEstimate cycle_steady_state_mean(const std::vector<double>& values, const std::vector<double>& window_end_s,
                                            double first_window_start_s, double period_s, std::size_t batches = 10,
                                            double confidence = 0.95);
/// Batch means over whole cycles [first_cycle, cycles) of `values` (cycle mode, same cycles as above): the other
/// steady quantities of a run with the truncation of the mass flow. Infinite half width with < 2 cycles.
BatchMeansEstimate cycle_batch_means(const std::vector<double>& values, const std::vector<double>& window_end_s,
                                     double first_window_start_s, double period_s, std::size_t first_cycle,
                                     std::size_t batches = 10, double confidence = 0.95);

}  // namespace auger::dem
