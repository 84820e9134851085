// The four verdicts on hidden effects from generators written independently of the mechanism code
// (discrepancy_independent_effects.hpp): a fast version of validation/discrepancy/slow_verdict_rates.cpp, 10 seeds per
// case (base 700000, a set used neither for tuning, base 1000, nor for the acceptance scan, base 500000). Bound: at
// least 6 of 10 right per case. At the rates the acceptance scan measured (84-99 % right, docs/discrepancy.md) a
// correct implementation fails it with probability <= 1.3 % per case; the former two-outcome rule (a library name for
// 18 of 20 humps, `none` for the +4 % excess, a mechanism for about half the AR(1) noise) fails it.
// Plus the verdict's own rules on hand-made data: `none` needs every check to pass, `explained` an identified
// mechanism, `unexplained` gives a Gaussian-process correction with an interval.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <iostream>

#include "auger/calib/discrepancy.hpp"
#include "discrepancy_verdict_scan.hpp"

using namespace auger;
using namespace auger::calib;
using namespace auger::test::independent;

class VerdictFast : public ::testing::TestWithParam<std::size_t> {};

TEST_P(VerdictFast, SixOfTenSeedsRight) {
  const auto t = scan_case(GetParam(), 10, 700000u, &std::cout);
  std::cout << t << "\n";
  EXPECT_GE(t.right, 6) << t;
}

INSTANTIATE_TEST_SUITE_P(Cases, VerdictFast, ::testing::Range<std::size_t>(0, verdict_cases().size()),
                         [](const auto& param_info) { return verdict_cases()[param_info.param].name; });

TEST(Verdict, UnexplainedHumpGetsAGaussianProcessCorrectionWithAnInterval) {
  // Fixed design: 11 speeds 50-150 r/min x 3 replicates in sweeps, noise 0.005 kg/s, a deficit hump of 0.03 kg/s
  // (6 noise SD) centred at 100 r/min with SD 12 r/min (the generator's shape).
  Draws noise(42);
  std::vector<double> rpm, flow, sim, time;
  for (int r = 0; r < 3; ++r)
    for (int n = 50; n <= 150; n += 10) {
      const double q = simulated_kg_s(n);
      rpm.push_back(n);
      sim.push_back(q);
      time.push_back(60.0 * static_cast<double>(time.size()));
      flow.push_back(q + 0.03 * effect_shape("mid_range_hump", n, q, 0.5, 12, 0, 50, 150, 0.5) +
                     0.005 * noise.normal());
    }
  const auto data =
      make_measured_data({{"rpm", rpm}, {"mass_flow_kg_s", flow}, {"sim", sim}, {"time_s", time}}, "sim", "hump");
  const auto r = analyse_discrepancy(data);
  ASSERT_EQ(r.verdict, Verdict::unexplained) << r.summary.back();
  EXPECT_TRUE(r.selected.empty());
  ASSERT_TRUE(r.gp.available) << r.gp.note;
  // The hump is a deficit in mid-range: the largest correction is negative and lies strictly inside the speed range.
  EXPECT_LT(r.gp.largest_correction_kg_s, 0);
  EXPECT_GE(r.gp.largest_correction_at_rpm, 80.0);
  EXPECT_LE(r.gp.largest_correction_at_rpm, 120.0);
  // Held-out speeds are predicted better than by the baseline, and every interval brackets its corrected value.
  EXPECT_LT(r.gp.loo_rmse, r.baseline.loo_rmse);
  for (const auto& l : r.gp.levels) {
    EXPECT_LT(l.ci95_low, l.corrected_kg_s);
    EXPECT_GT(l.ci95_high, l.corrected_kg_s);
    EXPECT_LE(l.prediction95_low, l.ci95_low);
  }
  EXPECT_FALSE(r.what_is_wrong.empty());
}

TEST(Verdict, ConstantExcessIsNeverNoneEvenThoughNoMechanismFits) {
  // The issue's +4 % excess: the old rule said "none" next to a lack of fit F = 69.
  const auto r = analyse_discrepancy(generated_data("excess_4_percent", 700321));
  EXPECT_EQ(r.verdict, Verdict::unexplained) << r.summary.back();
  bool bias_failed = false;
  for (const auto& c : r.baseline.checks.checks) bias_failed = bias_failed || (c.name == "bias" && !c.passed);
  EXPECT_TRUE(bias_failed);
}

TEST(Verdict, RolloffWithCriticalSpeedOutsideTheDataIsNotExplained) {
  // A loss that grows over the whole range from below the lowest speed: a roll-off fit puts its critical speed below
  // the data, which is not identified: never `explained` as centrifugal_rolloff.
  std::vector<double> rpm, flow, sim;
  for (int r = 0; r < 3; ++r)
    for (int n = 60; n <= 140; n += 10) {
      const double q = 0.00805 * n, wiggle = 0.003 * ((r * 7 + n / 10) % 3 - 1);
      rpm.push_back(n);
      sim.push_back(q);
      flow.push_back(q * (1 - 0.0009 * (n - 20)) + wiggle);
    }
  const auto r =
      analyse_discrepancy(make_measured_data({{"rpm", rpm}, {"mass_flow_kg_s", flow}, {"sim", sim}}, "sim", "grow"));
  EXPECT_NE(r.verdict, Verdict::none);
  if (r.verdict == Verdict::explained) {
    EXPECT_NE(r.selected, "centrifugal_rolloff");
  }
  for (const auto& c : r.candidates)
    if (c.name == "centrifugal_rolloff" && c.passes_threshold && c.unidentified.empty()) {
      const double fr = c.parameters.back().estimate;
      const double n_c = 60.0 / (2 * 3.141592653589793) * std::sqrt(fr * 9.80665 / 0.06);
      EXPECT_GT(n_c, 60.0);
      EXPECT_LT(n_c, 140.0);
    }
}

namespace {

/// 5 speed levels 60-140 r/min cycled over `n` runs in time order, noise AR(1) with `rho` (SD 0.005 kg/s), plus `step`
/// kg/s on the second half of the runs.
MeasuredData ar1_series(int n, double rho, double step, std::uint64_t seed) {
  Draws d(seed);
  std::vector<double> rpm, flow, sim, time;
  double e = 0.005 * d.normal();
  for (int i = 0; i < n; ++i) {
    if (i > 0) e = rho * e + std::sqrt(1 - rho * rho) * 0.005 * d.normal();
    const double speed = 60.0 + 20.0 * ((i * 3) % 5), q = simulated_kg_s(speed);
    rpm.push_back(speed);
    sim.push_back(q);
    time.push_back(60.0 * i);
    flow.push_back(q + e + (2 * i >= n ? step : 0.0));
  }
  return make_measured_data({{"rpm", rpm}, {"mass_flow_kg_s", flow}, {"sim", sim}, {"time_s", time}}, "sim", "ar1");
}

}  // namespace

TEST(VerdictChecks, Ar1CoefficientIsRecoveredOnALongSeries) {
  // 400 runs: the REML estimate's SD is about sqrt((1 - rho^2)/n) = 0.04, so 0.1 is 2.5 SD.
  for (double rho : {0.0, 0.6}) {
    const auto d = ar1_series(400, rho, 0.0, 11);
    EXPECT_NEAR(estimate_ar1_rho(d, d.mass_flow_kg_s - d.baseline_kg_s), rho, 0.1) << rho;
  }
  // Without time_s nothing is modelled.
  auto d = ar1_series(40, 0.6, 0.0, 12);
  d.covariates.clear();
  EXPECT_EQ(estimate_ar1_rho(d, d.mass_flow_kg_s - d.baseline_kg_s), 0.0);
}

TEST(VerdictChecks, StepBetweenBlocksIsAFindingNotCorrelation) {
  // iid noise and a 6-SD offset on the second half of 40 runs: the block means of the AR(1) estimate absorb the step,
  // so rho stays small and the offset fails the bias or time-trend check; without the step every check passes.
  const auto with = ar1_series(40, 0.0, -0.03, 13);
  const auto e = (with.mass_flow_kg_s - with.baseline_kg_s).eval();
  EXPECT_LT(estimate_ar1_rho(with, e), 0.3);
  const auto rep = analyse_discrepancy(with);
  EXPECT_FALSE(rep.baseline.checks.all_pass);
  EXPECT_NE(rep.verdict, Verdict::none);
  const auto without = ar1_series(40, 0.0, 0.0, 13);
  EXPECT_TRUE(analyse_discrepancy(without).baseline.checks.all_pass);
}
