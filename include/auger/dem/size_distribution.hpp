#pragma once
// Particle radius distributions for the particle factory: monodisperse, uniform, and normal / log-normal
// truncated to [lower, upper] cut-offs. Truncation is by inverse CDF on the truncated range (one uniform draw
// per radius, no rejection loop): r = F⁻¹(F(a) + u·(F(b) − F(a))), so the number of random draws per radius is
// fixed and a seeded run is reproducible however narrow the window.
#include <cstdint>
#include <random>
#include <string>

namespace auger::dem {

enum class SizeDistributionKind { monodisperse, uniform, normal, log_normal };

class SizeDistribution {
 public:
  /// Every radius equal to `radius_m` > 0.
  static SizeDistribution monodisperse(double radius_m);
  /// Radius uniform in [min, max], 0 < min <= max.
  static SizeDistribution uniform(double min_radius_m, double max_radius_m);
  /// Normal radius (mean, standard deviation σ > 0 of the untruncated parent) truncated to [lower, upper],
  /// 0 < lower < upper.
  static SizeDistribution normal(double mean_m, double std_dev_m, double lower_cutoff_m, double upper_cutoff_m);
  /// Log-normal radius: ln r ~ N(ln median, σ_ln²) (σ_ln > 0, dimensionless) truncated to [lower, upper],
  /// 0 <= lower < upper.
  static SizeDistribution log_normal(double median_m, double sigma_ln, double lower_cutoff_m,
                                     double upper_cutoff_m);

  /// The radius at quantile u in [0, 1] of the truncated distribution [m].
  double radius_at_quantile(double u) const;
  /// One radius [m]: exactly one 64-bit draw of `rng`, mapped to u = (draw >> 11 + 0.5)·2⁻⁵³ in (0, 1)
  /// (independent of the standard library's distribution classes, so identical on every platform).
  double sample(std::mt19937_64& rng) const;
  /// Smallest and largest radius the distribution can return [m].
  double min_radius_m() const noexcept { return lower_; }
  double max_radius_m() const noexcept { return upper_; }
  SizeDistributionKind kind() const noexcept { return kind_; }
  std::string describe() const;

 private:
  SizeDistribution() = default;
  SizeDistributionKind kind_ = SizeDistributionKind::monodisperse;
  double location_ = 0.0;  // mean (normal) or ln median (log-normal)
  double scale_ = 0.0;     // σ (normal, m) or σ_ln
  double median_m_ = 0.0;  // log-normal: the median as given (for describe)
  double lower_ = 0.0, upper_ = 0.0;
  // Standardised cut-offs and the probabilities the truncated window spans (reflected to the upper tail when
  // the whole window lies above the parent median, so that tail windows keep full precision).
  bool reflected_ = false;
  double p_low_ = 0.0, p_high_ = 0.0;
};

/// Standard normal CDF Φ(x) = erfc(−x/√2)/2.
double standard_normal_cdf(double x);
/// Standard normal quantile Φ⁻¹(p), p in (0, 1): Acklam's rational approximation refined by one Halley step
/// (relative error near 1e-15).
double standard_normal_quantile(double p);

}  // namespace auger::dem
