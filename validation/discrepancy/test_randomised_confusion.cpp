// Issue 7 acceptance test: on randomised synthetic data (confusion_scan.hpp) the planted mechanism is selected in at
// least 95 % of seeds whose largest effect is at least 4 noise SDs, and `none` in at least 95 % of seeds with nothing
// planted. 300 seeds per class (1800 analyses); the confusion table is printed and quoted in docs/discrepancy.md.
// The bound is on the observed rate: with a true rate of 97-99 % (what the scan measured) and ~170 strong seeds per
// class the observed rate falls below 95 % with probability < 5 % (binomial sd ~1.1 %).
#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>

#include "confusion_scan.hpp"

using namespace auger;

TEST(DiscrepancyAcceptance, RandomisedConfusionTable) {
  const auto c = validation::confusion_scan(300, 70001, calib::BaselineFreedom::none, std::getenv("AUGER_SCAN_VERBOSE") ? &std::cerr : nullptr);
  std::cout << validation::confusion_markdown(c);
  for (const auto& cls : validation::planted_classes()) {
    const int total = c.strong_total.at(cls);
    const int correct = c.strong.at(cls).count(cls) ? c.strong.at(cls).at(cls) : 0;
    ASSERT_GE(total, 100) << cls << ": too few strong seeds for a 95 % check";
    EXPECT_GE(correct, 0.95 * total) << cls << ": selected " << correct << " of " << total;
    if (cls != "none")
      std::cout << cls << ": truth inside the 95 % CI for " << (c.covered.count(cls) ? c.covered.at(cls) : 0) << " of " << correct << " correct selections\n";
  }
}
