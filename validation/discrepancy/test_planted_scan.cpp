// 50-seed scans of the discrepancy analysis on synthetic study-conveyor data (design in
// tests/calib/test_discrepancy_synthetic.hpp): the figures of docs/discrepancy.md, "Tests and what they measured".
// Bounds: selection >= 47/50 (measured 50/50 for planted effects); 95 % CI coverage >= 42/50 (binomial mean 47.5,
// sd 1.54: 42 is 3.5 sd below, and the linearised intervals measured 45-49/50); LOO-RMSE reduction > 40 % in the
// median; false positives with nothing planted <= 5/50 (measured 3/50 and 2/50, nominal ~ 4 x 1 %).
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "../../tests/calib/test_discrepancy_synthetic.hpp"
#include "auger/calib/discrepancy.hpp"

using namespace auger;
using namespace auger::calib;

namespace {

struct Scan {
  int selected = 0, covered = 0, covered_second = 0;
  double median_gain_percent = 0;
};

Scan scan(const test::Planted& p, BaselineFreedom freedom, const std::string& parameter, double truth,
          const std::string& second = {}, double truth_second = 0) {
  Scan s;
  std::vector<double> gains;
  for (int seed = 5001; seed <= 5050; ++seed) {
    DiscrepancyOptions o;
    o.freedom = freedom;
    const auto r = analyse_discrepancy(test::synthetic_data(p, static_cast<unsigned long long>(seed)), o);
    const auto& c = r.chosen_candidate();
    // Nothing planted: right when the verdict is none; planted: when explained by the planted mechanism.
    if (p.mechanism == "none" ? r.verdict != Verdict::none : (r.verdict != Verdict::explained || c.name != p.mechanism)) continue;
    ++s.selected;
    gains.push_back(100 * (1 - c.loo_rmse / r.baseline.loo_rmse));
    for (const auto& e : c.parameters) {
      if (e.name == parameter && e.ci_low <= truth && truth <= e.ci_high) ++s.covered;
      if (!second.empty() && e.name == second && e.ci_low <= truth_second && truth_second <= e.ci_high) ++s.covered_second;
    }
  }
  std::sort(gains.begin(), gains.end());
  if (!gains.empty()) s.median_gain_percent = gains[gains.size() / 2];
  return s;
}

void expect_found(const Scan& s, bool two_parameters = false) {
  EXPECT_GE(s.selected, 47);
  EXPECT_GE(s.covered, 42);
  if (two_parameters) {
    EXPECT_GE(s.covered_second, 42);
  }
  EXPECT_GT(s.median_gain_percent, 40.0);
}

}  // namespace

TEST(DiscrepancyScan, PlantedMechanismsAreFound) {
  for (auto freedom : {BaselineFreedom::none, BaselineFreedom::scale}) {
    test::Planted leak;
    leak.mechanism = "clearance_backflow";
    if (freedom == BaselineFreedom::scale) leak.leak_kg_s = 0.05;
    expect_found(scan(leak, freedom, "leak_kg_s", leak.leak_kg_s));
    test::Planted sat;
    sat.mechanism = "intake_saturation";
    expect_found(scan(sat, freedom, "inverse_capacity_s_per_kg", 1 / sat.max_flow_kg_s));
    test::Planted roll;
    roll.mechanism = "centrifugal_rolloff";
    expect_found(scan(roll, freedom, "rolloff_slope", roll.rolloff_slope, "critical_froude", roll.critical_froude), true);
    test::Planted drift;
    drift.mechanism = "bulk_density_drift";
    expect_found(scan(drift, freedom, "coefficient_per_hopper_level_m", drift.drift_per_m));
  }
}

TEST(DiscrepancyScan, FalsePositiveRateWithNothingPlanted) {
  for (auto freedom : {BaselineFreedom::none, BaselineFreedom::scale}) {
    const auto s = scan(test::Planted{}, freedom, "", 0);
    std::cout << "freedom " << to_string(freedom) << ": verdict none for " << s.selected << "/50\n";
    EXPECT_GE(s.selected, 45);
  }
}
