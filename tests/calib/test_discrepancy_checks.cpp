// Residual checks with a stated sd per row (std_kg_s): closed forms, the size of the chi^2 check under its null,
// and the case of the main job (a smooth 1.7 % residual trend over five DEM speeds whose own CIs are 2-4 %).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "auger/calib/discrepancy_checks.hpp"

using namespace auger::calib;

namespace {

MeasuredData five_speeds(const Eigen::VectorXd& residual, double sd_kg_s) {
  MeasuredData d;
  d.speed_rpm.resize(5);
  d.speed_rpm << 60, 80, 100, 120, 140;
  d.baseline_kg_s = 0.008 * d.speed_rpm;  // about the study's 0.805 kg/s at 100 r/min
  d.mass_flow_kg_s = d.baseline_kg_s + residual;
  if (sd_kg_s > 0) d.std_kg_s = Eigen::VectorXd::Constant(5, sd_kg_s);
  return d;
}

const ResidualCheck& check(const ResidualChecks& r, const std::string& name) {
  for (const auto& c : r.checks)
    if (c.name == name) return c;
  throw std::runtime_error("no check " + name);
}

const std::vector<int> levels{0, 1, 2, 3, 4};

}  // namespace

TEST(StatedSdChecks, BiasAndChiSquareHaveTheirClosedForms) {
  // e = (1, 2, 3, 4, 5), stated sd 4, nothing fitted: chi^2 = (1 + 4 + 9 + 16 + 25) / 16 = 3.4375 on 5 dof. Bias:
  // the GLS t = 3 / (sqrt(2.5) / sqrt 5) = 4.243 (4 dof, p 0.013), the known-variance z = 3 / (4 / sqrt 5) = 1.677
  // (p 0.094): the larger p counts, so the bias statistic is z.
  Eigen::VectorXd e(5);
  e << 1, 2, 3, 4, 5;
  const auto d = five_speeds(e, 4.0);
  const auto r = check_residuals(d, e, 0, levels, 0.05);
  EXPECT_TRUE(r.stated_sd_used);
  EXPECT_NEAR(check(r, "stated_sd").statistic, 3.4375, 1e-12);
  EXPECT_NEAR(check(r, "bias").statistic, 3.0 / (4.0 / std::sqrt(5.0)), 1e-12);
  EXPECT_NEAR(check(r, "bias").p_value, 0.0935, 5e-4);
  // A stated sd small enough that the residuals' own scatter is the weaker evidence: the GLS t counts.
  const auto small = check_residuals(five_speeds(e, 0.5), e, 0, levels, 0.05);
  EXPECT_NEAR(check(small, "bias").statistic, 3.0 / (std::sqrt(2.5) / std::sqrt(5.0)), 1e-12);
  // Without the stated sd the bias is the GLS t and no stated_sd check exists.
  const auto plain = check_residuals(five_speeds(e, 0.0), e, 0, levels, 0.05);
  EXPECT_FALSE(plain.stated_sd_used);
  EXPECT_NEAR(check(plain, "bias").statistic, 3.0 / (std::sqrt(2.5) / std::sqrt(5.0)), 1e-12);
  for (const auto& c : plain.checks) EXPECT_NE(c.name, "stated_sd");
}

TEST(StatedSdChecks, ChiSquareCheckHoldsItsSizeWhenTheResidualsAreTheStatedNoise) {
  // Residuals drawn with exactly the stated sd (nothing fitted): the chi^2 check rejects at its nominal level.
  // 4000 draws: the binomial sd of a 5 % rate is 0.34 %, so [3.9 %, 6.1 %] is a 3.2-sd band.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.01);
  int rejected = 0;
  const int draws = 4000;
  for (int k = 0; k < draws; ++k) {
    Eigen::VectorXd e(5);
    for (int i = 0; i < 5; ++i) e(i) = noise(rng);
    const auto r = check_residuals(five_speeds(e, 0.01), e, 0, levels, 0.05);
    rejected += check(r, "stated_sd").p_value < 0.05 ? 1 : 0;
  }
  const double rate = static_cast<double>(rejected) / draws;
  EXPECT_GT(rate, 0.039);
  EXPECT_LT(rate, 0.061);
}

TEST(StatedSdChecks, ASmoothTrendWithinTheRunsOwnUncertaintyIsNotADiscrepancy) {
  // The main job's case: residuals -1.1, -0.2, +0.4, +0.4, +0.6 % of the flow (a trend of +0.2 % per 10 r/min,
  // almost no scatter about it) from DEM runs whose 95 % CIs are 2-4 % of the flow (sd ~1.5 %).
  Eigen::VectorXd pct(5);
  pct << -1.1, -0.2, 0.4, 0.4, 0.6;
  const MeasuredData base = five_speeds(Eigen::VectorXd::Zero(5), 0.0);
  const Eigen::VectorXd e = (pct.array() / 100.0 * base.baseline_kg_s.array()).matrix();
  // Judged against its own scatter alone, the trend is significant (the old verdict "unexplained").
  const auto plain = check_residuals(five_speeds(e, 0.0), e, 0, levels, 0.05);
  EXPECT_LT(check(plain, "speed_trend").p_value, 0.05);
  // With the runs' sd (1.5 % of 0.8 kg/s) it is not, and the residuals are well inside that sd.
  const auto stated = check_residuals(five_speeds(e, 0.012), e, 0, levels, 0.05);
  EXPECT_GT(check(stated, "speed_trend").p_value, 0.05);
  EXPECT_GT(check(stated, "stated_sd").p_value, 0.5);
  // The same residuals from runs ten times more precise (sd 0.15 %) are a discrepancy: trend and chi^2 both fail.
  const auto precise = check_residuals(five_speeds(e, 0.0012), e, 0, levels, 0.05);
  EXPECT_LT(check(precise, "speed_trend").p_value, 0.05);
  EXPECT_LT(check(precise, "stated_sd").p_value, 0.001);
  EXPECT_FALSE(precise.all_pass);
}
