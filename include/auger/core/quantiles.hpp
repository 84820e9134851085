#pragma once
// Quantiles of the standard normal and Student-t distributions without GSL (for modules that must not include it,
// e.g. the DEM batch-means intervals). Accurate to ~1e-14 relative (tests compare with GSL to 1e-9).
namespace auger {

/// Standard normal CDF Phi(x) = erfc(-x / sqrt 2) / 2.
double normal_cdf(double x);
/// Phi^{-1}(p) for 0 < p < 1. Throws InputError otherwise.
double normal_quantile(double p);

/// Regularised incomplete beta function I_x(a, b) for a, b > 0, 0 <= x <= 1 (continued fraction, Lentz).
double regularized_incomplete_beta(double x, double a, double b);
/// Student-t CDF P(T <= t) with nu > 0 degrees of freedom (nu may be fractional).
double student_t_cdf(double t, double nu);
/// Student-t quantile t_p with nu > 0 degrees of freedom, 0 < p < 1 (e.g. p = 0.975 for a two-sided 95 % interval).
/// Throws InputError for p outside (0, 1) or nu <= 0 / not finite.
double student_t_quantile(double p, double nu);

}  // namespace auger
