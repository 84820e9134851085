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

}  // namespace auger::dem
