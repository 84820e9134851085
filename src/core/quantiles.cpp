// Normal and Student-t quantiles by safeguarded Newton iteration on accurately computed CDFs.
//  * Normal: Phi(x) = erfc(-x/sqrt2)/2 (Abramowitz & Stegun 7.1.2, 26.2.29); start from the tail/centre
//    approximations of A&S 26.2.23, then Halley steps on the tail probability (Acklam's refinement).
//  * Student t: upper tail P(T > t) = I_{nu/(nu+t^2)}(nu/2, 1/2) / 2 for t > 0 (A&S 26.7.1, 26.5.27 / 26.7.1);
//    I_x(a, b) by its continued fraction (A&S 26.5.8) evaluated with the modified Lentz method
//    (Press et al., Numerical Recipes 3rd ed., section 6.4 and 5.2); Newton on log of the tail, bracketed.
#include "auger/core/quantiles.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "auger/core/error.hpp"

namespace auger {
namespace {

// Upper tail Q(x) = 1 - Phi(x), accurate in the far tail.
double normal_upper_tail(double x) { return 0.5 * std::erfc(x / std::numbers::sqrt2); }
double normal_density(double x) { return std::exp(-0.5 * x * x) / std::sqrt(2.0 * std::numbers::pi); }

// Continued fraction of I_x(a,b) (A&S 26.5.8), modified Lentz; valid (fast) for x < (a + 1)/(a + b + 2).
double beta_continued_fraction(double x, double a, double b) {
  constexpr double tiny = 1e-300;
  constexpr double eps = 1e-16;
  double c = 1.0, d = 1.0 - (a + b) * x / (a + 1.0);
  if (std::abs(d) < tiny) d = tiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= 10000; ++m) {
    const double dm = static_cast<double>(m);
    // even step d_{2m} = m (b - m) x / ((a + 2m - 1)(a + 2m))
    double coefficient = dm * (b - dm) * x / ((a + 2.0 * dm - 1.0) * (a + 2.0 * dm));
    d = 1.0 + coefficient * d;
    if (std::abs(d) < tiny) d = tiny;
    c = 1.0 + coefficient / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    h *= d * c;
    // odd step d_{2m+1} = -(a + m)(a + b + m) x / ((a + 2m)(a + 2m + 1))
    coefficient = -(a + dm) * (a + b + dm) * x / ((a + 2.0 * dm) * (a + 2.0 * dm + 1.0));
    d = 1.0 + coefficient * d;
    if (std::abs(d) < tiny) d = tiny;
    c = 1.0 + coefficient / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < eps) return h;
  }
  throw NumericalError("regularized_incomplete_beta: continued fraction did not converge for x = " + format_value(x) +
                       ", a = " + format_value(a) + ", b = " + format_value(b));
}

// I_x(a,b) given both x and 1 - x (so that 1 - x need not be formed by cancellation).
double incomplete_beta(double x, double one_minus_x, double a, double b) {
  if (x <= 0.0) return 0.0;
  if (one_minus_x <= 0.0) return 1.0;
  const double log_prefactor = a * std::log(x) + b * std::log(one_minus_x) + std::lgamma(a + b) - std::lgamma(a) -
                               std::lgamma(b);
  if (x < (a + 1.0) / (a + b + 2.0)) return std::exp(log_prefactor) * beta_continued_fraction(x, a, b) / a;
  return 1.0 - std::exp(log_prefactor) * beta_continued_fraction(one_minus_x, b, a) / b;
}

// P(T > t) for t >= 0: I_{nu/(nu+t^2)}(nu/2, 1/2) / 2.
double student_t_upper_tail(double t, double nu) {
  const double t2 = t * t;
  return 0.5 * incomplete_beta(nu / (nu + t2), t2 / (nu + t2), 0.5 * nu, 0.5);
}

double student_t_density(double t, double nu) {
  const double log_norm = std::lgamma(0.5 * (nu + 1.0)) - std::lgamma(0.5 * nu) - 0.5 * std::log(nu * std::numbers::pi);
  return std::exp(log_norm - 0.5 * (nu + 1.0) * std::log1p(t * t / nu));
}

}  // namespace

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

double normal_quantile(double p) {
  if (!(p > 0.0 && p < 1.0)) {
    throw InputError("normal_quantile", "probability " + format_value(p) + " outside (0, 1)", "pass 0 < p < 1");
  }
  if (p == 0.5) return 0.0;
  // Work with the smaller tail q = min(p, 1 - p) and x > 0 the upper quantile, Q(x) = q.
  const double q = p < 0.5 ? p : 1.0 - p;
  // Start: A&S 26.2.23 (|error| < 4.5e-4).
  const double s = std::sqrt(-2.0 * std::log(q));
  double x = s - (2.515517 + 0.802853 * s + 0.010328 * s * s) / (1.0 + 1.432788 * s + 0.189269 * s * s +
                                                                   0.001308 * s * s * s);
  // Halley steps on Q(x) - q = 0: Q' = -phi, Q'' = x phi.
  for (int iteration = 0; iteration < 20; ++iteration) {
    const double residual = normal_upper_tail(x) - q;
    const double density = normal_density(x);
    if (density == 0.0) break;
    const double newton = residual / density;  // the Newton step is +residual/phi (Q decreases)
    const double step = newton / (1.0 - 0.5 * x * newton);
    x += step;
    if (std::abs(step) <= 1e-15 * std::abs(x)) break;
  }
  return p < 0.5 ? -x : x;
}

double regularized_incomplete_beta(double x, double a, double b) {
  if (!(a > 0.0) || !(b > 0.0) || !std::isfinite(a) || !std::isfinite(b) || !(x >= 0.0 && x <= 1.0)) {
    throw InputError("regularized_incomplete_beta",
                     "x = " + format_value(x) + ", a = " + format_value(a) + ", b = " + format_value(b),
                     "pass 0 <= x <= 1 and finite a, b > 0");
  }
  return incomplete_beta(x, 1.0 - x, a, b);
}

double student_t_cdf(double t, double nu) {
  if (!(nu > 0.0) || !std::isfinite(nu) || std::isnan(t)) {
    throw InputError("student_t_cdf", "t = " + format_value(t) + ", degrees of freedom " + format_value(nu),
                     "pass a number t and finite degrees of freedom > 0");
  }
  if (std::isinf(t)) return t > 0 ? 1.0 : 0.0;
  const double upper = student_t_upper_tail(std::abs(t), nu);
  return t >= 0.0 ? 1.0 - upper : upper;
}

double student_t_quantile(double p, double nu) {
  if (!(p > 0.0 && p < 1.0) || !(nu > 0.0) || !std::isfinite(nu)) {
    throw InputError("student_t_quantile", "p = " + format_value(p) + ", degrees of freedom " + format_value(nu),
                     "pass 0 < p < 1 and finite degrees of freedom > 0");
  }
  if (p == 0.5) return 0.0;
  const double q = p < 0.5 ? p : 1.0 - p;  // upper-tail probability of the positive quantile
  if (nu == 1.0) {  // Cauchy: exact
    const double t = std::tan(std::numbers::pi * (0.5 - q));
    return p < 0.5 ? -t : t;
  }
  if (nu == 2.0) {  // exact: t = (1 - 2q) sqrt(2 / (4 q (1 - q)))
    const double t = (1.0 - 2.0 * q) * std::sqrt(2.0 / (4.0 * q * (1.0 - q)));
    return p < 0.5 ? -t : t;
  }
  // Bracket [lo, hi] with Q(lo) >= q >= Q(hi), then Newton on g(t) = log Q(t) - log q (nearly linear in log t
  // in the tails), falling back to bisection when a step leaves the bracket.
  double lo = 0.0, hi = std::max(1.0, normal_quantile(1.0 - q));
  while (student_t_upper_tail(hi, nu) > q) {
    lo = hi;
    hi *= 2.0;
    if (!std::isfinite(hi)) throw NumericalError("student_t_quantile: no bracket for p = " + format_value(p));
  }
  const double log_q = std::log(q);
  double t = 0.5 * (lo + hi);
  for (int iteration = 0; iteration < 200; ++iteration) {
    const double tail = student_t_upper_tail(t, nu);
    if (tail > q) lo = t;
    else hi = t;
    const double g = std::log(tail) - log_q;
    const double dg = -student_t_density(t, nu) / tail;  // d log Q / dt
    double next = t - g / dg;
    if (!(next > lo && next < hi) || !std::isfinite(next)) next = 0.5 * (lo + hi);
    const double change = std::abs(next - t);
    t = next;
    if (change <= 1e-15 * t || hi - lo <= 1e-15 * t) break;
  }
  return p < 0.5 ? -t : t;
}

}  // namespace auger
