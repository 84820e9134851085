// Mechanism families (a nested form and a shaped member, exponent chosen from {1, 2}) and the auxiliary columns
// (fill, torque_Nm) in the verdict. Fixed designs: 9 speeds 60-140 r/min x 3 replicates in sweeps, linear simulation
// 0.805 kg/s at 100 r/min, Gaussian noise 0.004 kg/s (0.5 % of the flow at 100 r/min).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "auger/calib/discrepancy.hpp"
#include "discrepancy_independent_effects.hpp"

using namespace auger;
using namespace auger::calib;
using auger::test::independent::Draws;
using auger::test::independent::simulated_kg_s;

namespace {

/// Saturation Q^-m = q^-m + Q_max^-m (written here from the definition, not from mechanisms.cpp), Q_max = 1.05 kg/s:
/// at 140 r/min (q = 1.127 kg/s) it takes 48 % (m = 1) or 27 % (m = 2) off, far more than the noise.
double saturated(double q, double m) { return std::pow(std::pow(q, -m) + std::pow(1.05, -m), -1 / m); }

struct Columns {
  std::vector<double> rpm, flow, sim, fill;
};

Columns saturated_sweeps(double m, std::uint64_t seed) {
  Draws d(seed);
  Columns c;
  for (int r = 0; r < 3; ++r)
    for (int n = 60; n <= 140; n += 10) {
      const double q = simulated_kg_s(n), big_q = saturated(q, m);
      c.rpm.push_back(n);
      c.sim.push_back(q);
      c.flow.push_back(big_q + 0.004 * d.normal());
      // Q = rho_b phi A p n: under-filled flights, phi = 0.45 Q/q (1 % fill noise).
      c.fill.push_back(0.45 * big_q / q * (1 + 0.01 * d.normal()));
    }
  return c;
}

MeasuredData with_fill(const Columns& c, const std::vector<double>& fill) {
  return make_measured_data({{"rpm", c.rpm}, {"mass_flow_kg_s", c.flow}, {"sim", c.sim}, {"fill", fill}}, "sim",
                            "families");
}

MeasuredData flow_only(const Columns& c) {
  return make_measured_data({{"rpm", c.rpm}, {"mass_flow_kg_s", c.flow}, {"sim", c.sim}}, "sim", "families");
}

const CandidateResult& candidate(const DiscrepancyReport& r, const std::string& name) {
  for (const auto& c : r.candidates)
    if (c.name == name) return c;
  throw std::runtime_error("no candidate " + name);
}

bool check_failed(const CandidateResult& c, const std::string& check) {
  for (const auto& k : c.checks.checks)
    if (k.name == check) return k.available && !k.passed;
  return false;
}

}  // namespace

TEST(DiscrepancyFamilies, ShapedMemberIsReportedOnlyWhenItsExponentIsIdentified) {
  // m = 2 planted: explained by the intake_saturation family through its shaped member (likelihood ratio against m = 1
  // far above 3.84 at this size); m = 1 planted: the nested member is reported. Both under the family's name.
  const auto sharp = analyse_discrepancy(flow_only(saturated_sweeps(2.0, 11)));
  ASSERT_EQ(sharp.verdict, Verdict::explained) << sharp.summary.back();
  EXPECT_EQ(sharp.selected, "intake_saturation");
  EXPECT_EQ(sharp.selected_member, "intake_saturation_shaped");
  EXPECT_TRUE(candidate(sharp, "intake_saturation").superseded);
  // The shaped member counts its chosen exponent: k = 1 (1/Q_max) + 1 (exponent).
  EXPECT_EQ(candidate(sharp, "intake_saturation_shaped").k, 2);
  const auto soft = analyse_discrepancy(flow_only(saturated_sweeps(1.0, 12)));
  ASSERT_EQ(soft.verdict, Verdict::explained) << soft.summary.back();
  EXPECT_EQ(soft.selected, "intake_saturation");
  EXPECT_EQ(soft.selected_member, "intake_saturation");
  EXPECT_FALSE(candidate(soft, "intake_saturation_shaped").unidentified.empty());
}

TEST(DiscrepancyFamilies, FillThatFollowsTheLostFlowSupportsSaturationAndRejectsTheRollOff) {
  const auto c = saturated_sweeps(1.0, 21);
  const auto r = analyse_discrepancy(with_fill(c, c.fill));
  ASSERT_EQ(r.verdict, Verdict::explained) << r.summary.back();
  EXPECT_EQ(r.selected, "intake_saturation");
  EXPECT_FALSE(check_failed(candidate(r, "intake_saturation"), "fill_agreement"));
  // A roll-off keeps the flights full: its predicted fill change (none) disagrees with the measured one.
  EXPECT_TRUE(check_failed(candidate(r, "centrifugal_rolloff"), "fill_agreement"));
}

TEST(DiscrepancyFamilies, FillThatStaysConstantRejectsTheSaturation) {
  // The same flows, but the fill does not change (1 % noise about 0.45): the flights are full, so the flow is not lost
  // at the intake; intake_saturation fails fill_agreement and is not the explanation.
  const auto c = saturated_sweeps(1.0, 21);
  Draws d(99);
  std::vector<double> full;
  for (std::size_t i = 0; i < c.rpm.size(); ++i) full.push_back(0.45 * (1 + 0.01 * d.normal()));
  const auto r = analyse_discrepancy(with_fill(c, full));
  EXPECT_TRUE(check_failed(candidate(r, "intake_saturation"), "fill_agreement"));
  EXPECT_TRUE(check_failed(candidate(r, "intake_saturation_shaped"), "fill_agreement"));
  EXPECT_FALSE(r.verdict == Verdict::explained && r.selected == "intake_saturation") << r.summary.back();
}
