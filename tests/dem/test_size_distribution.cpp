// Truncated size distributions: quantile function, sample moments against closed-form truncated moments.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "auger/core/error.hpp"
#include "auger/dem/size_distribution.hpp"

using namespace auger::dem;

namespace {

double phi(double x) { return std::exp(-0.5 * x * x) / std::sqrt(2.0 * std::numbers::pi); }
double cdf(double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

struct Moments {
  double mean, variance, fourth_central;
};

Moments central_from_raw(double m1, double m2, double m3, double m4) {
  return {m1, m2 - m1 * m1, m4 - 4.0 * m1 * m3 + 6.0 * m1 * m1 * m2 - 3.0 * m1 * m1 * m1 * m1};
}

// Raw moments of the standard normal truncated to [α, β] by the recursion
// m_k = (k−1) m_{k−2} − (β^{k−1}φ(β) − α^{k−1}φ(α))/Z, m_0 = 1, m_{−1} = 0
// (Johnson, Kotz & Balakrishnan, Continuous Univariate Distributions 1, 2nd ed. 1994, §13.10.1).
Moments truncated_normal(double mean, double sd, double lower, double upper) {
  const double a = (lower - mean) / sd, b = (upper - mean) / sd, z = cdf(b) - cdf(a);
  double m[5] = {1.0, 0, 0, 0, 0};
  double prev = 0.0;  // m_{k−2} for k = 1: m_{−1} = 0
  for (int k = 1; k <= 4; ++k) {
    const double before = k >= 2 ? m[k - 2] : prev;
    m[k] = (k - 1) * before - (std::pow(b, k - 1) * phi(b) - std::pow(a, k - 1) * phi(a)) / z;
  }
  // r = mean + sd·X: central moments scale by sd^k.
  const Moments x = central_from_raw(m[1], m[2], m[3], m[4]);
  return {mean + sd * x.mean, sd * sd * x.variance, std::pow(sd, 4) * x.fourth_central};
}

// Raw moments of the log-normal truncated to [a, b]: E[r^k] = exp(kμ + k²σ²/2)·(Φ(β − kσ) − Φ(α − kσ))/(Φ(β) − Φ(α)),
// α, β = (ln a − μ)/σ, (ln b − μ)/σ (Johnson, Kotz & Balakrishnan 1994, ch. 14, moments of the truncated form).
Moments truncated_log_normal(double median, double s, double lower, double upper) {
  const double mu = std::log(median);
  const double a = lower > 0.0 ? (std::log(lower) - mu) / s : -INFINITY, b = (std::log(upper) - mu) / s;
  const double z = cdf(b) - cdf(a);
  double m[5];
  for (int k = 1; k <= 4; ++k) m[k] = std::exp(k * mu + 0.5 * k * k * s * s) * (cdf(b - k * s) - cdf(a - k * s)) / z;
  return central_from_raw(m[1], m[2], m[3], m[4]);
}

void expect_sample_moments(const SizeDistribution& d, const Moments& theory, std::uint64_t seed) {
  // 20,000 samples; tolerance 4 standard errors: SE(mean) = √(var/n), SE(sample variance) ≈ √((μ₄ − var²)/n).
  const int n = 20000;
  std::mt19937_64 rng(seed);
  std::vector<double> r(n);
  double sum = 0.0;
  for (double& x : r) {
    x = d.sample(rng);
    ASSERT_GE(x, d.min_radius_m());
    ASSERT_LE(x, d.max_radius_m());
    sum += x;
  }
  const double mean = sum / n;
  double ss = 0.0;
  for (double x : r) ss += (x - mean) * (x - mean);
  const double variance = ss / (n - 1);
  const double se_mean = std::sqrt(theory.variance / n);
  const double se_var = std::sqrt((theory.fourth_central - theory.variance * theory.variance) / n);
  std::printf("%s: mean %.6e (theory %.6e, %.2f SE), variance %.6e (theory %.6e, %.2f SE)\n", d.describe().c_str(),
              mean, theory.mean, (mean - theory.mean) / se_mean, variance, theory.variance,
              (variance - theory.variance) / se_var);
  EXPECT_NEAR(mean, theory.mean, 4.0 * se_mean);
  EXPECT_NEAR(variance, theory.variance, 4.0 * se_var);
}

}  // namespace

TEST(SizeDistribution, NormalQuantileInvertsTheCdf) {
  EXPECT_NEAR(standard_normal_quantile(0.975), 1.959963984540054, 1e-14);  // tabulated value
  EXPECT_NEAR(standard_normal_quantile(0.5), 0.0, 1e-16);
  for (double p : {1e-300, 1e-100, 1e-20, 1e-8, 0.001, 0.02425, 0.1, 0.3, 0.7, 0.97575, 0.999, 1.0 - 1e-12}) {
    const double x = standard_normal_quantile(p);
    const double back = p < 0.5 ? standard_normal_cdf(x) : 1.0 - 0.5 * std::erfc(x / std::numbers::sqrt2);
    // 1e-13 relative: Halley-refined Acklam is good to ~1e-15; near p = 1 only 1 − p carries the information.
    const double q = p < 0.5 ? p : 1.0 - p;
    const double back_q = p < 0.5 ? back : 0.5 * std::erfc(x / std::numbers::sqrt2);
    EXPECT_NEAR(back_q, q, 1e-13 * q) << "p = " << p;
    (void)back;
  }
}

TEST(SizeDistribution, TruncatedNormalSampleMomentsMatchClosedForm) {
  // Asymmetric window around the mean.
  expect_sample_moments(SizeDistribution::normal(1e-3, 0.2e-3, 0.7e-3, 1.5e-3),
                        truncated_normal(1e-3, 0.2e-3, 0.7e-3, 1.5e-3), 1);
  // A window wholly in the upper tail (sampled through the reflected branch).
  expect_sample_moments(SizeDistribution::normal(1e-3, 0.2e-3, 1.3e-3, 2.0e-3),
                        truncated_normal(1e-3, 0.2e-3, 1.3e-3, 2.0e-3), 2);
  // Far tail, 6 to 8 σ: still sampled without rejection.
  expect_sample_moments(SizeDistribution::normal(1e-3, 0.1e-3, 1.6e-3, 1.8e-3),
                        truncated_normal(1e-3, 0.1e-3, 1.6e-3, 1.8e-3), 3);
}

TEST(SizeDistribution, TruncatedLogNormalSampleMomentsMatchClosedForm) {
  expect_sample_moments(SizeDistribution::log_normal(1e-3, 0.4, 0.5e-3, 2.5e-3),
                        truncated_log_normal(1e-3, 0.4, 0.5e-3, 2.5e-3), 4);
  expect_sample_moments(SizeDistribution::log_normal(1e-3, 0.3, 0.0, 1.2e-3),
                        truncated_log_normal(1e-3, 0.3, 0.0, 1.2e-3), 5);
}

TEST(SizeDistribution, MonodisperseUniformAndQuantileEnds) {
  std::mt19937_64 rng(1);
  const auto mono = SizeDistribution::monodisperse(2e-3);
  EXPECT_EQ(mono.sample(rng), 2e-3);
  const auto uni = SizeDistribution::uniform(1e-3, 3e-3);
  EXPECT_DOUBLE_EQ(uni.radius_at_quantile(0.25), 1.5e-3);
  const auto normal = SizeDistribution::normal(1e-3, 0.2e-3, 0.7e-3, 1.5e-3);
  EXPECT_NEAR(normal.radius_at_quantile(0.0), 0.7e-3, 1e-15);
  EXPECT_NEAR(normal.radius_at_quantile(1.0), 1.5e-3, 1e-15);
  // The truncated median: Φ((r − μ)/σ) halfway between Φ(α) and Φ(β).
  const double pa = standard_normal_cdf(-1.5), pb = standard_normal_cdf(2.5);
  EXPECT_NEAR(normal.radius_at_quantile(0.5), 1e-3 + 0.2e-3 * standard_normal_quantile(0.5 * (pa + pb)), 1e-15);
  // Same seed, same radii.
  std::mt19937_64 a(9), b(9);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(normal.sample(a), normal.sample(b));
}

TEST(SizeDistribution, BadParametersThrowNamingKeyAndValue) {
  auto expect_error = [](auto make, const std::string& fragment) {
    try {
      make();
      ADD_FAILURE() << "no InputError for " << fragment;
    } catch (const auger::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_error([] { SizeDistribution::normal(1e-3, 0.0, 0.5e-3, 1.5e-3); }, "sigma (standard deviation) = 0");
  expect_error([] { SizeDistribution::normal(1e-3, -1e-4, 0.5e-3, 1.5e-3); }, "= -1e-04");
  expect_error([] { SizeDistribution::normal(1e-3, 1e-4, 1.5e-3, 0.5e-3); }, "cut-offs cross");
  expect_error([] { SizeDistribution::normal(1e-3, 1e-4, 0.0, 1.5e-3); }, "lower cut-off = 0");
  expect_error([] { SizeDistribution::log_normal(1e-3, 0.0, 0.5e-3, 1.5e-3); }, "sigma (of ln r) = 0");
  expect_error([] { SizeDistribution::log_normal(1e-3, 0.3, 2e-3, 2e-3); }, "cut-offs cross");
  expect_error([] { SizeDistribution::log_normal(-1e-3, 0.3, 0.0, 2e-3); }, "median = -0.001");
  expect_error([] { SizeDistribution::uniform(2e-3, 1e-3); }, "cut-offs cross");
  expect_error([] { SizeDistribution::monodisperse(0.0); }, "radius = 0");
  expect_error([] { SizeDistribution::normal(1e-3, 1e-5, 2e-3, 3e-3); }, "probability");  // 100 σ out
}
