// The GSL-free quantiles of auger/core/quantiles.hpp against GSL's (through auger/stats/distributions.hpp):
// relative agreement 1e-9 over the degrees of freedom and probabilities the batch-means intervals and tests use.
#include <gtest/gtest.h>

#include <cmath>

#include "auger/core/quantiles.hpp"
#include "auger/stats/distributions.hpp"

TEST(CoreQuantilesVsGsl, StudentT) {
  for (double nu : {1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 7.5, 9.0, 19.0, 29.0, 60.0, 120.0, 1000.0})
    for (double p : {1e-8, 1e-4, 0.005, 0.025, 0.05, 0.1, 0.3, 0.45, 0.55, 0.7, 0.9, 0.95, 0.975, 0.995, 0.9999}) {
      const double ours = auger::student_t_quantile(p, nu), gsl = auger::stats::t_quantile(p, nu);
      EXPECT_NEAR(ours, gsl, 1e-9 * std::abs(gsl)) << "nu " << nu << " p " << p;
    }
}

TEST(CoreQuantilesVsGsl, Normal) {
  for (double p : {1e-15, 1e-10, 1e-6, 0.001, 0.025, 0.2, 0.49, 0.51, 0.8, 0.975, 0.999, 1.0 - 1e-10}) {
    const double ours = auger::normal_quantile(p), gsl = auger::stats::normal_quantile(p);
    EXPECT_NEAR(ours, gsl, 1e-9 * std::abs(gsl)) << "p " << p;
  }
}
