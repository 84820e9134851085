#pragma once
// Erlang CDF for the tanks-in-series closed forms of the reduced-model tests.
#include <cmath>

namespace auger::test {

/// Regularised lower incomplete gamma P(k, x) for integer k: the Erlang CDF 1 - e^-x sum_{j<k} x^j / j!.
inline double erlang_cdf(int k, double x) {
  double term = 1, sum = 1;
  for (int j = 1; j < k; ++j) {
    term *= x / j;
    sum += term;
  }
  return 1 - std::exp(-x) * sum;
}

}  // namespace auger::test
