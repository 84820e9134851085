// Issue 28 acceptance scan (label slow): >= 100 seeds per case of the independent generators, verdict rates against
// the targets (docs/discrepancy.md "Verdict rates"): in-library effects in other forms found >= 80 %, out-of-library
// effects unexplained or ambiguous >= 80 %, false alarms <= 5 % with iid noise and <= 15 % with AR(1) rho = 0.6.
// Seeds: ACCEPTANCE base 500000 (the rules were fixed on TUNING base 1000 before this scan was first run);
// the measured tallies are in docs/discrepancy.md.
// AUGER_VERDICT_SCAN_BASE / AUGER_VERDICT_SCAN_SEEDS override them (tuning runs only); AUGER_SCAN_VERBOSE=1 lists the
// wrong seeds (AUGER_SCAN_VERBOSE_PARAMETERS=1 adds the shaped members' estimates).
#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <string>

#include "../../tests/calib/discrepancy_verdict_scan.hpp"

using namespace auger::test::independent;

TEST(DiscrepancyVerdictRates, IndependentGeneratorsMeetTheTargets) {
  const char* base_env = std::getenv("AUGER_VERDICT_SCAN_BASE");
  const char* seeds_env = std::getenv("AUGER_VERDICT_SCAN_SEEDS");
  const std::uint64_t base = base_env ? std::stoull(base_env) : 500000u;
  const int seeds = seeds_env ? std::stoi(seeds_env) : 100;
  std::ostream* log = std::getenv("AUGER_SCAN_VERBOSE") ? &std::cerr : nullptr;
  const auto cases = verdict_cases();
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const auto t = scan_case(k, seeds, base, log, std::getenv("AUGER_SCAN_VERBOSE_PARAMETERS") != nullptr);
    std::cout << t << "\n" << std::flush;
    const double rate = static_cast<double>(t.right) / t.seeds;
    switch (t.c.expect) {
      case Expect::found:
        EXPECT_GE(rate, 0.80) << t;
        break;
      case Expect::not_confident:
        EXPECT_GE(rate, 0.80) << t;
        break;
      case Expect::none:
        EXPECT_GE(rate, t.c.name == "noise_iid" ? 0.95 : 0.85) << t;
        break;
    }
    // Out-of-library effects called `none` or a confident (explained) name are printed with the tally and quoted in
    // docs/discrepancy.md; the "never none" is not met by low-power designs (10-14 rows), see there.
  }
}
