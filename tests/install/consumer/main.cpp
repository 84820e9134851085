// Calls one function of the installed auger::stats (GSL underneath): the two-sided 95 % normal quantile.
#include <cmath>
#include <cstdio>

#include "auger/stats/distributions.hpp"

int main() {
  const double z = auger::stats::normal_quantile(0.975);
  std::printf("normal_quantile(0.975) = %.6f\n", z);
  return std::abs(z - 1.959964) < 1e-6 ? 0 : 1;  // 1.959964 (tabulated standard normal quantile)
}
