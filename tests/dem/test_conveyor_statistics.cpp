// Output analysis: quantiles against tabulated values, MSER-5 on a signal with a known transient, batch-means
// coverage on AR(1) noise with a known mean.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "auger/core/error.hpp"
#include "auger/dem/conveyor_statistics.hpp"

using namespace auger::dem;

TEST(ConveyorStatistics, QuantilesMatchTables) {
  // Normal and Student-t quantiles, tabulated to 6 digits (Abramowitz & Stegun tables 26.1, 26.10).
  EXPECT_NEAR(normal_quantile(0.975), 1.959964, 1e-6);
  EXPECT_NEAR(normal_quantile(0.5), 0.0, 1e-12);
  EXPECT_NEAR(normal_quantile(1e-6), -4.753424, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 1), 12.706205, 1e-5);
  EXPECT_NEAR(student_t_quantile(0.975, 2), 4.302653, 1e-6);
  EXPECT_NEAR(student_t_quantile(0.975, 3), 3.182446, 1e-6);
  // Cornish–Fisher series: A&S 26.7.5 is good to about 1e-3 at ν = 4 and better for larger ν.
  EXPECT_NEAR(student_t_quantile(0.975, 4), 2.776445, 2e-3);
  EXPECT_NEAR(student_t_quantile(0.975, 9), 2.262157, 2e-4);
  EXPECT_NEAR(student_t_quantile(0.975, 19), 2.093024, 2e-5);
  EXPECT_NEAR(student_t_quantile(0.95, 29), 1.699127, 1e-5);
  EXPECT_THROW(normal_quantile(1.0), auger::InputError);
  EXPECT_THROW(batch_means({1.0, 2.0}, 10), auger::InputError);
}

namespace {
std::vector<double> ar1(std::size_t n, double mean, double phi, double sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<double> x(n);
  double e = noise(rng) / std::sqrt(1.0 - phi * phi);  // start in the stationary distribution
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = mean + e;
    e = phi * e + noise(rng);
  }
  return x;
}
}  // namespace

TEST(ConveyorStatistics, MserFindsTheEndOfAKnownTransient) {
  // x_i = 1 + 5 exp(−i/50) + AR(1) noise: the transient is below 1 % of the noise sd after ~ 50·ln(500) ≈ 310
  // samples. MSER-5 must cut most of it (>= 100 samples) and not more than half the record.
  std::mt19937_64 rng(7);
  int ok = 0;
  for (int seed = 0; seed < 20; ++seed) {
    auto x = ar1(3000, 1.0, 0.5, 0.1, rng);
    for (std::size_t i = 0; i < x.size(); ++i) x[i] += 5.0 * std::exp(-static_cast<double>(i) / 50.0);
    const auto d = mser_truncation(x);
    EXPECT_LE(d, 1500u);
    EXPECT_EQ(d % 5, 0u);
    if (d >= 100) ++ok;
    const auto est = steady_state_mean(x);
    EXPECT_NEAR(est.estimate.mean, 1.0, 5.0 * est.estimate.standard_error + 0.02);
  }
  EXPECT_GE(ok, 19);
  // A stationary signal keeps (almost) all its samples.
  auto y = ar1(2000, 3.0, 0.3, 1.0, rng);
  EXPECT_LE(mser_truncation(y), 1000u);
}

TEST(ConveyorStatistics, BatchMeansIntervalCoversTheMeanAtTheNominalRate) {
  // AR(1) with φ = 0.6 (integrated correlation time (1+φ)/(1−φ) = 4 samples), 2000 samples, 10 batches of 200:
  // batches are 50 correlation times long, so the batch means are nearly independent and the 95 % t interval
  // should cover μ in 95 % of the seeds. With 400 seeds the binomial sd of the coverage is 1.1 %: accept
  // [0.91, 0.985] (> 3.5 sd on the low side; slight under-coverage from residual batch correlation is known).
  std::mt19937_64 rng(2024);
  const double mu = 0.37;
  int covered = 0;
  const int seeds = 400;
  double width_sum = 0.0;
  for (int s = 0; s < seeds; ++s) {
    const auto x = ar1(2000, mu, 0.6, 0.05, rng);
    const auto e = batch_means(x, 10, 0.95);
    if (std::abs(e.mean - mu) <= e.half_width) ++covered;
    width_sum += e.half_width;
  }
  const double coverage = static_cast<double>(covered) / seeds;
  EXPECT_GE(coverage, 0.91);
  EXPECT_LE(coverage, 0.985);
  // The mean half width agrees with theory: sd of the mean = σ/(1−φ)/√n (long-run variance σ²/(1−φ)²),
  // times t_{9,0.975} ≈ 2.262 and E[s]/σ ≈ 0.973 for 9 d.o.f.: 0.05/0.4/√2000·2.262·0.973 = 0.00615; ±10 %.
  const double expected = 0.05 / 0.4 / std::sqrt(2000.0) * 2.262157 * 0.9727;
  EXPECT_NEAR(width_sum / seeds, expected, 0.1 * expected);
}

TEST(ConveyorStatistics, CycleMeansCancelAPeriodicSignalExactly) {
  // Windows of 0.02 s, period 0.6 s (30 windows, 100 r/min): a signal that repeats every 30 windows (any shape,
  // here a sharp once-per-cycle pulse as at the discharge) plus a constant has cycle means equal to the constant
  // plus the pulse's cycle average, exactly (round-off only), wherever the record starts.
  const double dt = 0.02, period = 0.6;
  std::vector<double> values, ends;
  const double t0 = 0.013;  // the record starts mid-cycle
  for (int k = 0; k < 317; ++k) {
    ends.push_back(t0 + dt * (k + 1));
    values.push_back(0.8 + ((k + 7) % 30 == 0 ? 9.0 : 0.0) - 0.1 * ((k + 7) % 30 < 10));
  }
  double first = 0.0;
  const auto m = cycle_means(values, ends, t0, period, &first);
  ASSERT_EQ(m.size(), 10u);  // 317 windows = 10 whole cycles + 17 windows
  EXPECT_NEAR(first, ends.back() - 10 * period, 1e-12);
  const double expected = 0.8 + 9.0 / 30.0 - 0.1 * 10.0 / 30.0;
  for (double v : m) EXPECT_NEAR(v, expected, 1e-12);
  // A period that is not a whole number of windows (80 r/min: 0.75 s = 37.5 windows): the straddling windows
  // are split by their overlap, so a constant stays exact and the total mass (Σ value·Δt over the cycles'
  // span) is conserved to round-off.
  std::vector<double> flat(values.size(), 0.37);
  for (double v : cycle_means(flat, ends, t0, 0.75)) EXPECT_NEAR(v, 0.37, 1e-12);
  const auto m75 = cycle_means(values, ends, t0, 0.75, &first);
  double integral = 0.0;
  for (std::size_t k = 0; k < values.size(); ++k) {
    const double lo = std::max(k == 0 ? t0 : ends[k - 1], first), hi = ends[k];
    if (hi > lo) integral += values[k] * (hi - lo);
  }
  double cycle_sum = 0.0;
  for (double v : m75) cycle_sum += v * 0.75;
  EXPECT_NEAR(cycle_sum, integral, 1e-12 * integral);
  EXPECT_THROW(cycle_means(values, ends, t0, 0.0), auger::InputError);
  EXPECT_THROW(cycle_means(values, {0.1, 0.2}, t0, 0.6), auger::InputError);
}

TEST(ConveyorStatistics, RevolutionBatchesGiveAnHonestIntervalUnderAStrongPulsation) {
  // μ + A·pulse(t mod T) + AR(1) noise, A = 10 σ_noise, T = 30 windows (100 r/min at 0.02 s; the driver makes
  // the window divide the revolution): 49 revolutions. Batches of whole revolutions cancel the pulsation, so the
  // 95 % interval must cover μ at about the nominal rate (400 seeds, binomial sd 1.1 %: accept [0.91, 0.985]) with
  // a lag-1 batch correlation near its independent value on average. Batches of 14 windows (0.28 s, shorter than
  // the revolution: the 5.5 s study_full run's batches) carry the phase of the pulse instead: consecutive batch
  // means nearly alternate (30/14 = 2.1 batches per revolution), the lag-1 correlation is strongly negative.
  std::mt19937_64 rng(99);
  const double dt = 0.02, period = 0.6, mu = 0.88, amplitude = 0.5;
  const std::size_t n = 1480;
  int covered = 0;
  double lag_cycles = 0.0, lag_samples = 0.0;
  const int seeds = 400;
  for (int s = 0; s < seeds; ++s) {
    auto x = ar1(n, mu, 0.6, 0.05, rng);
    std::vector<double> ends(n);
    for (std::size_t k = 0; k < n; ++k) {
      ends[k] = dt * static_cast<double>(k + 1);
      const double phase = std::fmod(ends[k] - 0.5 * dt, period) / period;
      x[k] += amplitude * (phase < 0.2 ? 4.0 : -1.0);  // zero cycle mean: 0.2·4 − 0.8·1
    }
    const auto e = cycle_steady_state_mean(x, ends, 0.0, period, 10, 0.95);
    EXPECT_EQ(e.cycles, 49u);  // 29.6 s of record
    if (std::abs(e.estimate.mean - mu) <= e.estimate.half_width) ++covered;
    lag_cycles += e.estimate.lag1_batch_correlation;
    const std::vector<double> last(x.end() - 140, x.end());
    lag_samples += batch_means(last, 10, 0.95).lag1_batch_correlation;
  }
  const double coverage = static_cast<double>(covered) / seeds;
  EXPECT_GE(coverage, 0.91);
  EXPECT_LE(coverage, 0.985);
  // E[r1] of k = 10 independent batch means is about −1/k = −0.1 (sd of r1 ~ 1/√k, so its mean over 400 seeds
  // is within ±0.05); the sub-revolution batches sit far below it.
  EXPECT_NEAR(lag_cycles / seeds, -0.1, 0.08);
  EXPECT_LT(lag_samples / seeds, -0.3);
}

TEST(ConveyorStatistics, RevolutionMserCutsTheStartUpRevolutions) {
  // Revolution means rising as 1 − 0.6·0.5^j (the empty start of a conveyor) under noise 0.01: MSER on the
  // cycle series must drop the first revolutions (the rise is 0.6, 0.3, 0.15, ... ≫ noise) and start the
  // steady window where the deficit is within a few noise sd.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.01);
  const double dt = 0.02, period = 0.6;
  std::vector<double> x, ends;
  for (int k = 0; k < 30 * 12; ++k) {
    ends.push_back(dt * (k + 1));
    x.push_back(1.0 - 0.6 * std::pow(0.5, k / 30) + noise(rng));
  }
  const auto e = cycle_steady_state_mean(x, ends, 0.0, period, 5, 0.95);
  ASSERT_EQ(e.cycles, 12u);
  EXPECT_GE(e.warmup_cycles, 3u);  // deficits 0.6, 0.3, 0.15 go
  EXPECT_LE(e.warmup_cycles, 6u);
  EXPECT_NEAR(e.steady_start_time_s, e.warmup_cycles * period, 1e-9);
  EXPECT_EQ(e.warmup_samples, 30 * e.warmup_cycles);
  EXPECT_NEAR(e.estimate.mean, 1.0, 0.02);
  EXPECT_TRUE(e.enough_data);
}
