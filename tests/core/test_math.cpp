#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "auger/core/approx_atan2.hpp"
#include "auger/core/error.hpp"
#include "auger/core/math.hpp"
#include "auger/core/units.hpp"

using namespace auger;

TEST(EditDistance, KnownPairs) {
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
  EXPECT_EQ(edit_distance("same", "same"), 0u);
}

TEST(ClosestMatch, SuggestsNearTyposOnly) {
  const std::vector<std::string> keys{"density_kg_m3", "poisson_ratio", "shear_modulus_pa"};
  EXPECT_EQ(closest_match("densty_kg_m3", keys), "density_kg_m3");
  EXPECT_EQ(closest_match("completely_unrelated", keys), "");
}

TEST(BrentRoot, FindsCubeRootToTolerance) {
  const double r = brent_root([](double x) { return x * x * x - 2.0; }, 0.0, 2.0, 1e-14);
  EXPECT_NEAR(r, std::cbrt(2.0), 1e-13);
}

TEST(BrentRoot, RejectsBracketWithoutSignChange) {
  EXPECT_THROW(brent_root([](double x) { return x * x + 1.0; }, -1.0, 1.0), NumericalError);
}

TEST(Units, RpmRoundTrip) {
  EXPECT_NEAR(units::rpm_to_rad_s(60.0), 2.0 * units::pi, 1e-15);
  EXPECT_NEAR(units::rad_s_to_rpm(units::rpm_to_rad_s(137.0)), 137.0, 1e-12);
}

TEST(InputError, MessageNamesPlaceValueAndFix) {
  const InputError e("case.toml:12", "key 'densty' is unknown", "did you mean 'density'?");
  const std::string m = e.what();
  EXPECT_NE(m.find("case.toml:12"), std::string::npos);
  EXPECT_NE(m.find("densty"), std::string::npos);
  EXPECT_NE(m.find("did you mean"), std::string::npos);
}

// The bound the helicoid's rejection test relies on: |approx_atan2 − atan2| <= approx_atan2_max_error_rad, on a dense
// grid of directions (every octant, the octant edges and tan(π/8) where the reduction switches) and at several scales.
TEST(ApproxAtan2, ErrorWithinItsBoundEverywhere) {
  double worst = 0.0;
  const int n = 200000;
  for (const double scale : {1e-30, 1e-3, 1.0, 1e3}) {
    for (int i = 0; i <= n; ++i) {
      const double a = -std::numbers::pi + 2.0 * std::numbers::pi * i / n;
      const double x = scale * std::cos(a), y = scale * std::sin(a);
      const double err = std::abs(approx_atan2(y, x) - std::atan2(y, x));
      worst = std::max(worst, std::min(err, std::abs(err - 2.0 * std::numbers::pi)));  // ±π are one direction
    }
  }
  for (const double t : {0.41421356237309503, 0.41421356237309509, 1.0, 0.0, 1e-300}) {
    for (const double sx : {-1.0, 1.0}) {
      for (const double sy : {-1.0, 1.0}) {
        worst = std::max(worst, std::abs(approx_atan2(sy * t, sx) - std::atan2(sy * t, sx)));
        worst = std::max(worst, std::abs(approx_atan2(sy, sx * t) - std::atan2(sy, sx * t)));
      }
    }
  }
  std::printf("approx_atan2: largest error %.3g rad (bound %.3g)\n", worst, approx_atan2_max_error_rad);
  EXPECT_LE(worst, approx_atan2_max_error_rad);
  EXPECT_GT(worst, 1e-8);  // the series is truncated: an error of zero would mean the test compares atan2 with itself
  EXPECT_EQ(approx_atan2(0.0, 0.0), 0.0);
}
