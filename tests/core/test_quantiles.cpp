// GSL-free normal and Student-t quantiles (auger/core/quantiles.hpp) against closed forms and tabulated values.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "auger/core/error.hpp"
#include "auger/core/quantiles.hpp"

namespace {

// Student-t CDFs in closed form (Abramowitz & Stegun 26.7.3 for nu = 1, 2, 3; Hill 1970 eq. for even/odd nu).
double cdf_nu1(double t) { return 0.5 + std::atan(t) / std::numbers::pi; }
double cdf_nu2(double t) { return 0.5 + t / (2.0 * std::sqrt(2.0 + t * t)); }
double cdf_nu3(double t) {
  const double x = t / std::sqrt(3.0);
  return 0.5 + (std::atan(x) + x / (1.0 + x * x)) / std::numbers::pi;
}
double cdf_nu4(double t) {  // 1/2 + (t / (2 sqrt(4 + t^2))) (1 + 2/(4 + t^2))
  return 0.5 + t / (2.0 * std::sqrt(4.0 + t * t)) * (1.0 + 2.0 / (4.0 + t * t));
}

}  // namespace

// Closed-form CDFs: the continued-fraction incomplete beta should agree to near round-off (1e-13 absolute).
TEST(Quantiles, StudentTCdfMatchesClosedForms) {
  for (double t : {-30.0, -4.0, -1.5, -0.3, 0.0, 0.2, 1.0, 2.5, 7.0, 100.0}) {
    EXPECT_NEAR(auger::student_t_cdf(t, 1.0), cdf_nu1(t), 1e-13) << t;
    EXPECT_NEAR(auger::student_t_cdf(t, 2.0), cdf_nu2(t), 1e-13) << t;
    EXPECT_NEAR(auger::student_t_cdf(t, 3.0), cdf_nu3(t), 1e-13) << t;
    EXPECT_NEAR(auger::student_t_cdf(t, 4.0), cdf_nu4(t), 1e-13) << t;
  }
}

// Inverting the closed-form CDF: the general path is used for nu = 3, 4 (nu = 1, 2 have exact inverses).
TEST(Quantiles, StudentTQuantileInvertsTheCdf) {
  for (double p : {1e-12, 1e-6, 0.001, 0.025, 0.1, 0.4, 0.6, 0.9, 0.975, 0.999, 1.0 - 1e-9}) {
    EXPECT_NEAR(cdf_nu1(auger::student_t_quantile(p, 1.0)), p, 1e-14 + 1e-12 * p) << p;
    EXPECT_NEAR(cdf_nu2(auger::student_t_quantile(p, 2.0)), p, 1e-14 + 1e-12 * p) << p;
    const double t3 = auger::student_t_quantile(p, 3.0), t4 = auger::student_t_quantile(p, 4.0);
    // relative to the smaller tail: the quantile is found on log Q
    const double q = std::min(p, 1.0 - p);
    EXPECT_NEAR(cdf_nu3(t3), p, 1e-12 * q + 1e-15) << p;
    EXPECT_NEAR(cdf_nu4(t4), p, 1e-12 * q + 1e-15) << p;
  }
}

// Tabulated values (Abramowitz & Stegun Table 26.10, 6 decimals) and the normal limit.
TEST(Quantiles, TabulatedValues) {
  EXPECT_NEAR(auger::student_t_quantile(0.975, 1.0), 12.706205, 1e-6);
  EXPECT_NEAR(auger::student_t_quantile(0.975, 4.0), 2.776445, 1e-6);
  EXPECT_NEAR(auger::student_t_quantile(0.975, 9.0), 2.262157, 1e-6);
  EXPECT_NEAR(auger::student_t_quantile(0.995, 19.0), 2.860935, 1e-6);
  EXPECT_NEAR(auger::student_t_quantile(0.95, 29.0), 1.699127, 1e-6);
  EXPECT_NEAR(auger::student_t_quantile(0.025, 9.0), -2.262157, 1e-6);
  // Normal quantiles (A&S Table 26.1 / 26.2): 1.959963984540054 (97.5 %), 4.753424308822899 (1 - 1e-6).
  EXPECT_NEAR(auger::normal_quantile(0.975), 1.959963984540054, 1e-14);
  EXPECT_NEAR(auger::normal_quantile(1e-6), -4.753424308822899, 1e-13);
  EXPECT_NEAR(auger::normal_quantile(0.5), 0.0, 1e-16);
  // Student t tends to the normal: the A&S 26.7.5 expansion gives t - z = z(z^2+1)/(4 nu) + O(nu^-2).
  const double z = auger::normal_quantile(0.975), nu = 1e5;
  EXPECT_NEAR(auger::student_t_quantile(0.975, nu) - z, z * (z * z + 1.0) / (4.0 * nu), 1e-9);
}

TEST(Quantiles, NormalQuantileInvertsTheCdfIntoTheTails) {
  for (double p : {1e-300, 1e-100, 1e-20, 1e-8, 0.01, 0.3, 0.5 + 1e-9, 0.7, 0.99, 1.0 - 1e-12}) {
    const double x = auger::normal_quantile(p);
    const double q = std::min(p, 1.0 - p);
    const double tail = auger::normal_cdf(-std::abs(x));  // the smaller tail, without cancellation
    EXPECT_NEAR(tail, q, 1e-13 * q) << p;
    if (1.0 - p < 1.0) {  // 1 - 1e-300 rounds to 1
      EXPECT_NEAR(auger::normal_quantile(1.0 - p), -x, 1e-9 * std::max(1.0, std::abs(x))) << p;
    }
  }
}

TEST(Quantiles, BadInputThrows) {
  EXPECT_THROW(auger::normal_quantile(0.0), auger::InputError);
  EXPECT_THROW(auger::normal_quantile(1.0), auger::InputError);
  EXPECT_THROW(auger::normal_quantile(std::nan("")), auger::InputError);
  EXPECT_THROW(auger::student_t_quantile(0.5, 0.0), auger::InputError);
  EXPECT_THROW(auger::student_t_quantile(1.2, 3.0), auger::InputError);
  EXPECT_THROW(auger::student_t_quantile(0.9, std::nan("")), auger::InputError);
  EXPECT_THROW(auger::regularized_incomplete_beta(1.5, 1.0, 1.0), auger::InputError);
}
