#pragma once
// atan2 with a proven error bound and no library call, for conservative geometric rejection tests (a caller widens
// its test by `approx_atan2_max_error_rad`; nothing exact is computed from it).
//
// Method: octant reduction to t = min/max ∈ [0, 1], then t > tan(π/8) is moved to |x| <= tan(π/8) by
// atan t = π/4 + atan((t − 1)/(t + 1)), and atan x is the Taylor series x − x³/3 + … + x¹¹/11. For |x| <= 1 the series
// alternates with decreasing terms, so the truncation error is at most the first omitted term,
// tan(π/8)¹³/13 = 8.2e-7 rad (Abramowitz & Stegun 4.4.42); round-off adds ~1e-15.
#include <algorithm>
#include <cmath>
#include <numbers>

namespace auger {

/// Bound on |approx_atan2(y, x) − atan2(y, x)| for finite (y, x) [rad] (truncation 8.2e-7, rounded up).
inline constexpr double approx_atan2_max_error_rad = 1e-6;

/// atan2(y, x) ∈ [−π, π] to within approx_atan2_max_error_rad for finite y, x; ±0 or ±π for (±0, ±0). Callers
/// check finiteness themselves: a NaN argument need not give NaN.
inline double approx_atan2(double y, double x) {
  constexpr double tan_pi_8 = 0.41421356237309503;  // √2 − 1
  constexpr double pi = std::numbers::pi;
  // Written without data-dependent branches (each selection is a sign taken with copysign), so that random
  // directions do not cost a mispredicted branch per reduction step.
  const double ax = std::abs(x), ay = std::abs(y);
  const double hi = std::max(ax, ay), lo = std::min(ax, ay);                  // t = lo/hi ∈ [0, 1]
  const double upper = 0.5 * (1.0 - std::copysign(1.0, tan_pi_8 * hi - lo));  // 1 when t > tan(π/8), else 0
  // One division: u = t, or (t − 1)/(t + 1) = (lo − hi)/(lo + hi) above tan(π/8); |u| <= tan(π/8).
  const double num = lo - upper * hi, den = hi + upper * lo;
  const double u = den > 0.0 ? num / den : 0.0;
  // The series u·P(u²), P(w) = 1 − w/3 + w²/5 − w³/7 + w⁴/9 − w⁵/11, in Estrin's form (pairs of terms evaluated
  // side by side): about half the dependent multiply-add chain of Horner's.
  const double w = u * u, w2 = w * w, w4 = w2 * w2;
  const double series =
      u * ((1.0 - w * (1.0 / 3.0)) + w2 * (1.0 / 5.0 - w * (1.0 / 7.0)) + w4 * (1.0 / 9.0 - w * (1.0 / 11.0)));
  const double a_t = upper * (0.25 * pi) + series;                           // atan t ∈ [0, π/4]
  const double not_swapped = std::copysign(1.0, ax - ay);                    // +1: t = |y|/|x|; −1: t = |x|/|y|
  const double a_q = (1.0 - not_swapped) * (0.25 * pi) + not_swapped * a_t;  // atan2(|y|, |x|) ∈ [0, π/2]
  const double right = std::copysign(1.0, x);                                // +1 for x >= +0
  const double a = (1.0 - right) * (0.5 * pi) + right * a_q;                 // atan2(|y|, x) ∈ [0, π]
  return std::copysign(a, y);
}

}  // namespace auger
