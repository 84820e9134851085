// MSER-5 truncation, batch-means confidence intervals and the normal / Student-t quantiles they need.
#include "auger/dem/conveyor_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "auger/core/error.hpp"
#include "auger/core/quantiles.hpp"

namespace auger::dem {

// Both quantiles come from auger/core/quantiles.hpp (Newton on the exact CDFs, ~1e-14; GSL may not be used here).
double normal_quantile(double p) { return auger::normal_quantile(p); }

double student_t_quantile(double p, double nu) {
  if (!(nu >= 1.0)) {
    throw InputError("student_t_quantile", "p = " + format_value(p) + ", degrees of freedom " + format_value(nu),
                     "pass 0 < p < 1 and at least 1 degree of freedom");
  }
  return auger::student_t_quantile(p, nu);
}

std::size_t mser_truncation(const std::vector<double>& samples, std::size_t batch) {
  if (batch == 0) throw InputError("mser_truncation", "batch size 0", "use a batch size of at least 1 (MSER-5: 5)");
  const std::size_t m = samples.size() / batch;
  if (m < 4) return 0;
  std::vector<double> z(m);
  for (std::size_t j = 0; j < m; ++j) {
    double s = 0.0;
    for (std::size_t i = 0; i < batch; ++i) s += samples[j * batch + i];
    z[j] = s / static_cast<double>(batch);
  }
  // Suffix sums give Σ (z − z̄)² = Σz² − (Σz)²/count for every truncation point in O(m).
  std::vector<double> sum(m + 1, 0.0), sum2(m + 1, 0.0);
  for (std::size_t j = m; j-- > 0;) {
    sum[j] = sum[j + 1] + z[j];
    sum2[j] = sum2[j + 1] + z[j] * z[j];
  }
  std::size_t best = 0;
  double best_value = std::numeric_limits<double>::infinity();
  for (std::size_t d = 0; d <= m / 2; ++d) {
    const double count = static_cast<double>(m - d);
    const double ss = std::max(0.0, sum2[d] - sum[d] * sum[d] / count);
    const double value = ss / (count * count);
    if (value < best_value) {
      best_value = value;
      best = d;
    }
  }
  return best * batch;
}

BatchMeansEstimate batch_means(const std::vector<double>& samples, std::size_t batches, double confidence) {
  if (batches < 2 || samples.size() < batches) {
    throw InputError("batch means", std::to_string(samples.size()) + " samples for " + std::to_string(batches) +
                                        " batches",
                     "use at least 2 batches and at least one sample per batch (run longer)");
  }
  if (!(confidence > 0.0 && confidence < 1.0)) {
    throw InputError("batch means", "confidence " + format_value(confidence), "give 0 < confidence < 1");
  }
  BatchMeansEstimate r;
  r.batches = batches;
  r.batch_size = samples.size() / batches;
  r.samples_used = r.batch_size * batches;
  r.confidence = confidence;
  const std::size_t first = samples.size() - r.samples_used;
  std::vector<double> means(batches, 0.0);
  for (std::size_t b = 0; b < batches; ++b) {
    double s = 0.0;
    for (std::size_t i = 0; i < r.batch_size; ++i) s += samples[first + b * r.batch_size + i];
    means[b] = s / static_cast<double>(r.batch_size);
  }
  double grand = 0.0;
  for (double v : means) grand += v;
  grand /= static_cast<double>(batches);
  double ss = 0.0, lag = 0.0;
  for (std::size_t b = 0; b < batches; ++b) {
    ss += (means[b] - grand) * (means[b] - grand);
    if (b + 1 < batches) lag += (means[b] - grand) * (means[b + 1] - grand);
  }
  const double k = static_cast<double>(batches);
  r.mean = grand;
  r.standard_error = std::sqrt(ss / (k - 1.0) / k);
  r.half_width = student_t_quantile(0.5 + 0.5 * confidence, k - 1.0) * r.standard_error;
  r.lag1_batch_correlation = ss > 0.0 ? lag / ss : 0.0;
  return r;
}

SteadyStateEstimate steady_state_mean(const std::vector<double>& samples, const std::vector<double>& times_s,
                                      std::size_t batches, double confidence) {
  if (!times_s.empty() && times_s.size() != samples.size()) {
    throw InputError("steady-state mean", std::to_string(times_s.size()) + " times for " +
                                              std::to_string(samples.size()) + " samples",
                     "pass one time per sample or none");
  }
  SteadyStateEstimate r;
  r.warmup_samples = mser_truncation(samples);
  const std::vector<double> kept(samples.begin() + static_cast<std::ptrdiff_t>(r.warmup_samples), samples.end());
  if (!times_s.empty() && r.warmup_samples < times_s.size()) r.steady_start_time_s = times_s[r.warmup_samples];
  r.enough_data = kept.size() >= 2 * batches;
  std::size_t k = batches;
  if (!r.enough_data) k = std::max<std::size_t>(2, kept.size() / 2);
  if (kept.size() >= 2 && kept.size() >= k) {
    r.estimate = batch_means(kept, k, confidence);
  } else {
    r.estimate.mean = kept.empty() ? 0.0 : kept.front();
    r.estimate.half_width = std::numeric_limits<double>::infinity();
    r.estimate.confidence = confidence;
  }
  return r;
}

std::vector<double> cycle_means(const std::vector<double>& values, const std::vector<double>& window_end_s,
                                double first_window_start_s, double period_s, double* first_cycle_start_s) {
  if (!(period_s > 0.0) || !std::isfinite(period_s)) {
    throw InputError("cycle means", "period " + format_value(period_s) + " s", "give a positive, finite period");
  }
  if (values.size() != window_end_s.size()) {
    throw InputError("cycle means", std::to_string(window_end_s.size()) + " window ends for " +
                                        std::to_string(values.size()) + " values",
                     "pass one window end per value");
  }
  std::vector<double> out;
  if (first_cycle_start_s) *first_cycle_start_s = first_window_start_s;
  if (values.empty()) return out;
  double previous = first_window_start_s;
  for (double t : window_end_s) {
    if (!(t > previous)) {
      throw InputError("cycle means", "window end " + format_value(t) + " s not after " + format_value(previous) + " s",
                       "pass increasing window ends after the first window's start");
    }
    previous = t;
  }
  const double end = window_end_s.back();
  const double span = end - first_window_start_s;
  // Whole periods in the record; the tolerance keeps a record of exactly m periods (up to round-off) at m.
  const auto m = static_cast<std::size_t>(std::floor(span / period_s * (1.0 + 1e-9) + 1e-9));
  out.assign(m, 0.0);
  if (m == 0) return out;
  const double start = end - static_cast<double>(m) * period_s;
  if (first_cycle_start_s) *first_cycle_start_s = start;
  for (std::size_t k = 0; k < values.size(); ++k) {
    double lo = k == 0 ? first_window_start_s : window_end_s[k - 1];
    const double hi = window_end_s[k];
    if (hi <= start) continue;
    lo = std::max(lo, start);
    // Spread the window over the cycles it overlaps (a window may straddle a cycle boundary).
    auto j = static_cast<std::size_t>(std::floor((lo - start) / period_s));
    while (j < m && lo < hi) {
      const double cycle_end = start + static_cast<double>(j + 1) * period_s;
      const double piece_end = j + 1 == m ? hi : std::min(hi, cycle_end);
      out[j] += values[k] * (piece_end - lo);
      lo = piece_end;
      ++j;
    }
  }
  for (double& v : out) v /= period_s;
  return out;
}

namespace {
// Batches of whole cycles over cycles[first..]: k = min(batches, kept), ⌊kept/k⌋ cycles each (the trailing ones).
BatchMeansEstimate whole_cycle_batches(const std::vector<double>& cycles, std::size_t first, std::size_t batches,
                                       double confidence) {
  BatchMeansEstimate e;
  e.confidence = confidence;
  const std::size_t kept = cycles.size() > first ? cycles.size() - first : 0;
  if (kept < 2) {
    e.mean = kept == 1 ? cycles.back() : 0.0;
    e.half_width = std::numeric_limits<double>::infinity();
    e.standard_error = std::numeric_limits<double>::infinity();
    e.batches = kept;
    e.batch_size = kept;
    e.samples_used = kept;
    return e;
  }
  const std::size_t k = std::min(std::max<std::size_t>(batches, 2), kept);
  const std::vector<double> tail(cycles.begin() + static_cast<std::ptrdiff_t>(first), cycles.end());
  return batch_means(tail, k, confidence);
}
}  // namespace

SteadyStateEstimate cycle_steady_state_mean(const std::vector<double>& values, const std::vector<double>& window_end_s,
                                            double first_window_start_s, double period_s, std::size_t batches,
                                            double confidence) {
  SteadyStateEstimate r;
  r.period_s = period_s;
  double start = first_window_start_s;
  const std::vector<double> cycles = cycle_means(values, window_end_s, first_window_start_s, period_s, &start);
  r.cycles = cycles.size();
  // MSER with batch size 1 on the cycle means (each already averages T/Δt samples); at most half the cycles go.
  r.warmup_cycles = mser_truncation(cycles, 1);
  r.steady_start_time_s = start + static_cast<double>(r.warmup_cycles) * period_s;
  for (double t : window_end_s) {
    if (t <= r.steady_start_time_s + 1e-9 * period_s) ++r.warmup_samples;
  }
  r.estimate = whole_cycle_batches(cycles, r.warmup_cycles, batches, confidence);
  r.enough_data = r.cycles - r.warmup_cycles >= std::max<std::size_t>(batches, 2);
  return r;
}

BatchMeansEstimate cycle_batch_means(const std::vector<double>& values, const std::vector<double>& window_end_s,
                                     double first_window_start_s, double period_s, std::size_t first_cycle,
                                     std::size_t batches, double confidence) {
  const std::vector<double> cycles = cycle_means(values, window_end_s, first_window_start_s, period_s);
  return whole_cycle_batches(cycles, first_cycle, batches, confidence);
}

}  // namespace auger::dem
