// Discrepancy analysis: the library's own formulas planted must be `explained` by them (parameter inside the reported
// 95 % CI, LOO gain), no planted effect must give the verdict `none`, and bad input must give clear InputErrors.
// Effects the library was not written from: test_discrepancy_verdicts.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "auger/calib/discrepancy.hpp"
#include "auger/core/error.hpp"
#include "test_discrepancy_synthetic.hpp"

using namespace auger;
using namespace auger::calib;
using auger::test::Planted;
using auger::test::synthetic_data;

namespace {

const ParameterEstimate& param(const CandidateResult& c, const std::string& name) {
  for (const auto& p : c.parameters)
    if (p.name == name) return p;
  throw std::runtime_error("no parameter " + name);
}
bool covers(const ParameterEstimate& p, double truth) { return p.ci_low <= truth && truth <= p.ci_high; }

// Five seeds per mechanism. The verdict rules reject a fit (the right one included) when one of its residual checks
// fails, which by design happens for about 3 % of data sets (the checks' family level): `explained` by the planted
// mechanism is required for at least 4 of 5 seeds (a correct rule fails this with probability < 1 %). A 95 %
// interval may miss the truth now and then, so it must cover in all but one of the explained seeds.
constexpr int kSeeds = 5;

struct Recovery {
  int selected = 0, covered = 0, covered_second = 0;
};

Recovery run_planted(const Planted& planted, const std::string& parameter, double truth, const std::string& second = {},
                     double truth_second = 0, BaselineFreedom freedom = BaselineFreedom::none) {
  Recovery r;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const auto data = synthetic_data(planted, 1000 + seed);
    DiscrepancyOptions o;
    o.freedom = freedom;
    const auto rep = analyse_discrepancy(data, o);
    const auto& ch = rep.chosen_candidate();
    if (rep.verdict != Verdict::explained || ch.name != planted.mechanism) {
      std::cout << "seed " << seed << ":";
      for (const auto& line : rep.summary) std::cout << "\n  " << line;
      std::cout << "\n";
      continue;
    }
    EXPECT_EQ(rep.selected, ch.name);
    ++r.selected;
    // The LOO gain is the point of the extension: at least a third off the leave-one-speed-out RMSE.
    EXPECT_LT(ch.loo_rmse, 0.67 * rep.baseline.loo_rmse) << "seed " << seed;
    EXPECT_LT(ch.f_test.p_value, 0.01);
    EXPECT_GT(ch.delta_aicc, 4.0);
    EXPECT_FALSE(ch.reading.empty());
    if (covers(param(ch, parameter), truth)) ++r.covered;
    else std::cout << "seed " << seed << ": " << parameter << " CI [" << param(ch, parameter).ci_low << ", "
                   << param(ch, parameter).ci_high << "] misses " << truth << "\n";
    if (!second.empty() && covers(param(ch, second), truth_second)) ++r.covered_second;
  }
  return r;
}

}  // namespace

TEST(Discrepancy, FindsPlantedClearanceBackflow) {
  Planted p;
  p.mechanism = "clearance_backflow";
  const auto r = run_planted(p, "leak_kg_s", p.leak_kg_s);
  EXPECT_GE(r.selected, kSeeds - 1);
  EXPECT_GE(r.covered, r.selected - 1);
}

TEST(Discrepancy, FindsPlantedClearanceBackflowUnderScaleFreedom) {
  Planted p;
  p.mechanism = "clearance_backflow";
  p.leak_kg_s = 0.05;
  const auto r = run_planted(p, "leak_kg_s", p.leak_kg_s, {}, 0, BaselineFreedom::scale);
  EXPECT_GE(r.selected, kSeeds - 1);
  EXPECT_GE(r.covered, r.selected - 1);
}

TEST(Discrepancy, FindsPlantedIntakeSaturation) {
  Planted p;
  p.mechanism = "intake_saturation";
  const auto r = run_planted(p, "inverse_capacity_s_per_kg", 1.0 / p.max_flow_kg_s);
  EXPECT_GE(r.selected, kSeeds - 1);
  EXPECT_GE(r.covered, r.selected - 1);
}

TEST(Discrepancy, FindsPlantedCentrifugalRolloff) {
  Planted p;
  p.mechanism = "centrifugal_rolloff";
  const auto r = run_planted(p, "rolloff_slope", p.rolloff_slope, "critical_froude", p.critical_froude);
  EXPECT_GE(r.selected, kSeeds - 1);
  EXPECT_GE(r.covered, r.selected - 1);
  EXPECT_GE(r.covered_second, r.selected - 1);
}

TEST(Discrepancy, FindsPlantedBulkDensityDrift) {
  Planted p;
  p.mechanism = "bulk_density_drift";
  const auto r = run_planted(p, "coefficient_per_hopper_level_m", p.drift_per_m);
  EXPECT_GE(r.selected, kSeeds - 1);
  EXPECT_GE(r.covered, r.selected - 1);
}

// No planted effect: the verdict must be `none`. The residual checks hold a family level of 5 % (Bonferroni), so the
// bound 3/50 (6 %) allows that rate without letting a broken rule pass (lowest AICc with no threshold at all chose a
// mechanism for 17/50 in the scan of docs/discrepancy.md).
TEST(Discrepancy, NoPlantedEffectChoosesNoneOverFiftySeeds) {
  Planted p;
  int false_positives = 0;
  std::string which;
  for (int seed = 1; seed <= 50; ++seed) {
    const auto rep = analyse_discrepancy(synthetic_data(p, static_cast<unsigned long long>(seed)));
    if (rep.verdict != Verdict::none) {
      ++false_positives;
      which += " seed " + std::to_string(seed) + ": " + to_string(rep.verdict) + " " + rep.selected + " (" +
               rep.baseline.checks.failed_text() + ")";
    }
  }
  std::cout << "false positives over 50 seeds: " << false_positives << which << "\n";
  EXPECT_LE(false_positives, 3) << which;
}

TEST(Discrepancy, BaselineErrorMeasuresAreRecomputedIndependently) {
  Planted p;
  p.mechanism = "clearance_backflow";
  const auto d = synthetic_data(p, 7);
  const auto rep = analyse_discrepancy(d);
  // Freedom none: nothing is fitted, so RMSE = LOO RMSE = sqrt(mean((y - b)^2)) and bias = mean(y - b).
  const Eigen::VectorXd e = d.mass_flow_kg_s - d.baseline_kg_s;
  EXPECT_NEAR(rep.baseline.rmse, std::sqrt(e.squaredNorm() / e.size()), 1e-12);
  EXPECT_NEAR(rep.baseline.loo_rmse, rep.baseline.rmse, 1e-12);
  EXPECT_NEAR(rep.baseline.bias, e.mean(), 1e-12);
  EXPECT_EQ(rep.speed_levels, 9u);
  EXPECT_TRUE(rep.replicates);
  // The planted constant shortfall must be named in words.
  bool named = false;
  for (const auto& s : rep.before.patterns) named = named || s.find("constant shortfall") != std::string::npos;
  EXPECT_TRUE(named);
  // With scale+offset freedom, the baseline fit is linear least squares: compare with the normal equations.
  DiscrepancyOptions o;
  o.freedom = BaselineFreedom::scale_and_offset;
  const auto r2 = analyse_discrepancy(d, o);
  Eigen::MatrixXd X(static_cast<Eigen::Index>(d.size()), 2);
  X.col(0) = d.baseline_kg_s;
  X.col(1).setOnes();
  const Eigen::VectorXd beta = (X.transpose() * X).ldlt().solve(X.transpose() * d.mass_flow_kg_s);
  EXPECT_NEAR(r2.baseline.parameters[0].estimate, beta(0), 1e-7);
  EXPECT_NEAR(r2.baseline.parameters[1].estimate, beta(1), 1e-7);
  // A constant leak is not identifiable next to an offset.
  for (const auto& c : r2.candidates)
    if (c.name == "clearance_backflow") {
      EXPECT_FALSE(c.applicable);
    }
}

TEST(Discrepancy, GrowingShortfallIsNamed) {
  Planted p;
  p.mechanism = "intake_saturation";
  p.max_flow_kg_s = 3.0;
  const auto rep = analyse_discrepancy(synthetic_data(p, 3));
  bool named = false;
  for (const auto& s : rep.before.patterns) named = named || s.find("shortfall grows with speed") != std::string::npos;
  EXPECT_TRUE(named);
}

TEST(DiscrepancyInput, MissingRpmColumnIsAnInputError) {
  try {
    make_measured_data({{"speed", {60, 80, 100}}, {"mass_flow_kg_s", {1, 2, 3}}, {"sim", {1, 2, 3}}}, "sim", "d.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("rpm"), std::string::npos) << e.what();
  }
}

TEST(DiscrepancyInput, BaselineColumnAbsentSuggestsAName) {
  try {
    make_measured_data({{"rpm", {60, 80, 100}}, {"mass_flow_kg_s", {1, 2, 3}}, {"sim_kg_s", {1, 2, 3}}}, "sim_kgs", "d.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'sim_kg_s'"), std::string::npos) << e.what();
  }
}

TEST(DiscrepancyInput, NanIsAnInputErrorNamingTheRow) {
  try {
    make_measured_data({{"rpm", {60, 80, 100}}, {"mass_flow_kg_s", {1, NAN, 3}}, {"sim", {1, 2, 3}}}, "sim", "d.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("row 2"), std::string::npos) << e.what();
  }
}

TEST(DiscrepancyInput, FewerRowsThanParametersIsAnInputError) {
  const auto d = make_measured_data({{"rpm", {60, 80, 100, 120}}, {"mass_flow_kg_s", {1, 2, 3, 4}}, {"sim", {1, 2, 3, 4.1}}},
                                    "sim", "d.csv");
  DiscrepancyOptions o;
  o.freedom = BaselineFreedom::scale_and_offset;
  EXPECT_THROW(analyse_discrepancy(d, o), InputError);
  EXPECT_THROW(make_measured_data({{"rpm", {60, 80}}, {"mass_flow_kg_s", {1, 2}}, {"sim", {1, 2}}}, "sim", "d.csv"), InputError);
  EXPECT_THROW(parse_baseline_freedom("scaled"), InputError);
  DiscrepancyOptions bad;
  bad.mechanisms = {"clearance_backflo"};
  EXPECT_THROW(analyse_discrepancy(d, bad), InputError);
}

TEST(Discrepancy, OneSpeedLevelIsBadInput) {
  // Five replicates at one speed: no mechanism can be told from another and nothing can be held out (issue 7 lists
  // a single speed as bad input): an InputError that says to measure at more speeds.
  const auto d = make_measured_data({{"rpm", {100, 100, 100, 100, 100}},
                                     {"mass_flow_kg_s", {0.78, 0.79, 0.80, 0.77, 0.78}},
                                     {"sim", {0.80, 0.80, 0.80, 0.80, 0.80}}},
                                    "sim", "one-level");
  try {
    (void)analyse_discrepancy(d);
    ADD_FAILURE() << "a single speed was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("2 or more speeds"), std::string::npos) << e.what();
  }
}

TEST(Discrepancy, SpeedToleranceGroupsNearbySpeeds) {
  Planted p;
  auto cols = auger::test::synthetic_columns(p, 3);
  for (std::size_t i = 0; i < cols[0].values.size(); ++i) cols[0].values[i] += (i % 2 ? 0.2 : -0.2);  // 99.8, 100.2, ...
  const auto d = make_measured_data(cols, "sim_kg_s", "jittered");
  DiscrepancyOptions o;
  EXPECT_EQ(analyse_discrepancy(d, o).speed_levels, 18u);
  o.speed_resolution_rpm = 0.5;
  EXPECT_EQ(analyse_discrepancy(d, o).speed_levels, 9u);
}

TEST(Discrepancy, BadInputOfTheIssueIsAnInputErrorNamingTheProblem) {
  // Negative flow (row named), a single speed, too few rows for the freedom, a missing covariate (the effect is
  // skipped, with the reason in the summary).
  const auto message = [](const std::function<void()>& f) -> std::string {
    try {
      f();
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  const std::vector<double> rpm{60, 80, 100, 120}, sim{0.5, 0.65, 0.8, 0.95};
  auto m = message([&] { (void)make_measured_data({{"rpm", rpm}, {"mass_flow_kg_s", {0.5, -0.6, 0.8, 0.9}}, {"sim", sim}}, "sim", "f.csv"); });
  EXPECT_NE(m.find("row 2"), std::string::npos) << m;
  EXPECT_NE(m.find("negative"), std::string::npos) << m;
  m = message([&] {
    (void)analyse_discrepancy(make_measured_data({{"rpm", {100, 100, 100, 100}}, {"mass_flow_kg_s", {0.8, 0.81, 0.79, 0.8}}, {"sim", sim}}, "sim", "f.csv"));
  });
  EXPECT_NE(m.find("one speed"), std::string::npos) << m;
  m = message([&] {
    DiscrepancyOptions o;
    o.freedom = BaselineFreedom::scale_and_offset;
    (void)analyse_discrepancy(make_measured_data({{"rpm", rpm}, {"mass_flow_kg_s", {0.5, 0.6, 0.8, 0.9}}, {"sim", sim}}, "sim", "f.csv"), o);
  });
  EXPECT_NE(m.find("4 rows for 2 baseline parameters"), std::string::npos) << m;
  const auto rep = analyse_discrepancy(
      make_measured_data({{"rpm", {60, 80, 100, 120, 60, 80, 100, 120}}, {"mass_flow_kg_s", {0.5, 0.66, 0.79, 0.95, 0.51, 0.64, 0.8, 0.96}},
                          {"sim", {0.5, 0.65, 0.8, 0.95, 0.5, 0.65, 0.8, 0.95}}},
                         "sim", "f.csv"));
  bool said = false;
  for (const auto& s : rep.summary)
    if (s.find("Skipped bulk_density_drift: needs a hopper_level_m or time_s column") != std::string::npos) said = true;
  EXPECT_TRUE(said);
  for (const auto& c : rep.candidates)
    if (c.name == "moisture_cohesion") {
      EXPECT_FALSE(c.applicable);
      EXPECT_NE(c.not_applicable_reason.find("moisture_percent"), std::string::npos);
    }
}
