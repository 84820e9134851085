// Truncated radius distributions sampled by inverse CDF.
#include "auger/dem/size_distribution.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "auger/core/error.hpp"

namespace auger::dem {
namespace {

constexpr const char* where = "particle size distribution";

void require_positive(double value, const char* key) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw InputError(where, std::string(key) + " = " + format_value(value), "give a finite value > 0");
  }
}

void require_cutoffs(double lower, double upper, bool lower_may_be_zero) {
  if (!std::isfinite(lower) || !(lower_may_be_zero ? lower >= 0.0 : lower > 0.0)) {
    throw InputError(where, "lower cut-off = " + format_value(lower) + " m",
                     lower_may_be_zero ? "give a lower cut-off >= 0" : "give a lower cut-off > 0 (a radius)");
  }
  if (!std::isfinite(upper) || !(upper > lower)) {
    throw InputError(where,
                     "cut-offs cross: lower = " + format_value(lower) + " m, upper = " + format_value(upper) + " m",
                     "give a finite upper cut-off above the lower one");
  }
}

}  // namespace

double standard_normal_cdf(double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

double standard_normal_quantile(double p) {
  if (!(p > 0.0 && p < 1.0)) {
    throw NumericalError("standard_normal_quantile: probability " + format_value(p) + " outside (0, 1)");
  }
  // P. J. Acklam (2003), "An algorithm for computing the inverse normal cumulative distribution function".
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                                 1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                                 6.680131188771972e+01,  -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                                 -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                                 3.754408661907416e+00};
  constexpr double p_low = 0.02425;
  double x = 0.0;
  if (p < p_low) {
    const double q = std::sqrt(-2.0 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  } else if (p <= 1.0 - p_low) {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
  } else {
    const double q = std::sqrt(-2.0 * std::log1p(-p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  // One Halley step on Φ(x) − p (Acklam's refinement); in the upper half work with the upper tail for precision.
  const double e = x > 0.0 ? -(0.5 * std::erfc(x / std::numbers::sqrt2) - (1.0 - p)) : standard_normal_cdf(x) - p;
  const double u = e * std::sqrt(2.0 * std::numbers::pi) * std::exp(0.5 * x * x);
  return x - u / (1.0 + 0.5 * x * u);
}

SizeDistribution SizeDistribution::monodisperse(double radius_m) {
  require_positive(radius_m, "radius");
  SizeDistribution d;
  d.kind_ = SizeDistributionKind::monodisperse;
  d.lower_ = d.upper_ = radius_m;
  return d;
}

SizeDistribution SizeDistribution::uniform(double min_radius_m, double max_radius_m) {
  require_positive(min_radius_m, "minimum radius");
  if (!(max_radius_m >= min_radius_m) || !std::isfinite(max_radius_m)) {
    throw InputError(where,
                     "cut-offs cross: minimum radius = " + format_value(min_radius_m) + " m, maximum radius = " +
                         format_value(max_radius_m) + " m",
                     "give 0 < minimum <= maximum");
  }
  SizeDistribution d;
  d.kind_ = SizeDistributionKind::uniform;
  d.lower_ = min_radius_m;
  d.upper_ = max_radius_m;
  return d;
}

namespace {

void set_window(double alpha, double beta, bool& reflected, double& p_low, double& p_high) {
  reflected = alpha > 0.0;
  if (reflected) {  // Φ(−β) < Φ(−α): small numbers of the lower tail instead of 1 − tiny
    p_low = standard_normal_cdf(-beta);
    p_high = standard_normal_cdf(-alpha);
  } else {
    p_low = standard_normal_cdf(alpha);
    p_high = standard_normal_cdf(beta);
  }
  if (!(p_high - p_low > 1e-300) || !(p_high - p_low >= 1e-12 * std::max(p_high, 1e-300))) {
    throw InputError(where,
                     "the cut-offs span a probability of " + format_value(p_high - p_low) +
                         " of the parent distribution (standardised window [" + format_value(alpha) + ", " +
                         format_value(beta) + "])",
                     "move the cut-offs towards the mean or widen the distribution");
  }
}

}  // namespace

SizeDistribution SizeDistribution::normal(double mean_m, double std_dev_m, double lower_cutoff_m,
                                          double upper_cutoff_m) {
  if (!std::isfinite(mean_m)) throw InputError(where, "mean = " + format_value(mean_m) + " m", "give a finite mean");
  require_positive(std_dev_m, "sigma (standard deviation)");
  require_cutoffs(lower_cutoff_m, upper_cutoff_m, false);
  SizeDistribution d;
  d.kind_ = SizeDistributionKind::normal;
  d.location_ = mean_m;
  d.scale_ = std_dev_m;
  d.lower_ = lower_cutoff_m;
  d.upper_ = upper_cutoff_m;
  set_window((lower_cutoff_m - mean_m) / std_dev_m, (upper_cutoff_m - mean_m) / std_dev_m, d.reflected_, d.p_low_,
             d.p_high_);
  return d;
}

SizeDistribution SizeDistribution::log_normal(double median_m, double sigma_ln, double lower_cutoff_m,
                                              double upper_cutoff_m) {
  require_positive(median_m, "median");
  require_positive(sigma_ln, "sigma (of ln r)");
  require_cutoffs(lower_cutoff_m, upper_cutoff_m, true);
  SizeDistribution d;
  d.kind_ = SizeDistributionKind::log_normal;
  d.location_ = std::log(median_m);
  d.median_m_ = median_m;
  d.scale_ = sigma_ln;
  d.lower_ = lower_cutoff_m;
  d.upper_ = upper_cutoff_m;
  const double alpha = lower_cutoff_m > 0.0 ? (std::log(lower_cutoff_m) - d.location_) / sigma_ln
                                            : -std::numeric_limits<double>::infinity();
  set_window(alpha, (std::log(upper_cutoff_m) - d.location_) / sigma_ln, d.reflected_, d.p_low_, d.p_high_);
  return d;
}

double SizeDistribution::radius_at_quantile(double u) const {
  if (!(u >= 0.0 && u <= 1.0)) {
    throw NumericalError("SizeDistribution::radius_at_quantile: u = " + format_value(u) + " outside [0, 1]");
  }
  switch (kind_) {
    case SizeDistributionKind::monodisperse: return lower_;
    case SizeDistributionKind::uniform: return lower_ + (upper_ - lower_) * u;
    case SizeDistributionKind::normal:
    case SizeDistributionKind::log_normal: break;
  }
  double r = 0.0;
  const double p = p_low_ + u * (p_high_ - p_low_);
  if (p <= 0.0 || p >= 1.0) {
    r = (p <= 0.0) != reflected_ ? lower_ : upper_;
  } else {
    const double x = reflected_ ? -standard_normal_quantile(p) : standard_normal_quantile(p);
    r = kind_ == SizeDistributionKind::normal ? location_ + scale_ * x : std::exp(location_ + scale_ * x);
  }
  return std::clamp(r, lower_, upper_);
}

double SizeDistribution::sample(std::mt19937_64& rng) const {
  const double u = (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
  return radius_at_quantile(u);
}

std::string SizeDistribution::describe() const {
  switch (kind_) {
    case SizeDistributionKind::monodisperse: return "monodisperse r = " + format_value(lower_) + " m";
    case SizeDistributionKind::uniform:
      return "uniform r in [" + format_value(lower_) + ", " + format_value(upper_) + "] m";
    case SizeDistributionKind::normal:
      return "normal r (mean " + format_value(location_) + " m, sigma " + format_value(scale_) +
             " m) truncated to [" + format_value(lower_) + ", " + format_value(upper_) + "] m";
    case SizeDistributionKind::log_normal:
      return "log-normal r (median " + format_value(median_m_) + " m, sigma_ln " + format_value(scale_) +
             ") truncated to [" + format_value(lower_) + ", " + format_value(upper_) + "] m";
  }
  return {};
}

}  // namespace auger::dem
