// `auger dem run --estimate|--force|--max-spheres`: a case far above the sphere limit is refused at once with the
// fix, the estimate alone is printed on request, and the estimate of a small case is checked against the run
// itself (sphere count in the record, peak resident size of the process).
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_runner.hpp"

using namespace auger::test;

namespace {
const std::string cases = std::string(AUGER_SOURCE_DIR) + "/models/cases/";
// study_periodic with 0.2 mm spheres (radius 0.1 mm) instead of its 2 mm: 1000 times the spheres
const std::string fine =
    cases + "study_periodic.toml --set particles.radius_min_m=0.0001 --set particles.radius_max_m=0.0001";
}  // namespace

TEST(DemCostCli, FineSpheresAreRefusedAtOnceWithTheFix) {
  const auto start = std::chrono::steady_clock::now();
  const auto r = run_auger("dem run " + fine);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.exit_code, 2) << r.err;
  // refused from the card, before any sphere is built: well under the seconds a fill of millions would take
  EXPECT_LT(seconds, 10.0);
  for (const char* s : {"more than the limit 2000000 (--max-spheres)", "--force", "coarser spheres", "spheres"}) {
    EXPECT_NE(r.err.find(s), std::string::npos) << s << "\n" << r.err;
  }
  const auto low = run_auger("dem run " + cases + "tiny_periodic.toml --max-spheres 100");
  EXPECT_EQ(low.exit_code, 2) << "345 spheres against a limit of 100";
  EXPECT_NE(low.err.find("--max-spheres"), std::string::npos) << low.err;
}

TEST(DemCostCli, EstimateAloneIsPrintedWithForce) {
  const auto r = run_auger("dem run " + fine + " --force --estimate --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  // 4539 spheres of 2 mm radius at 0.1 mm: 20^3 = 8000 times as many
  EXPECT_NEAR(j["spheres"].get<double>(), 4539.0 * 8000.0, 0.01 * 4539.0 * 8000.0);
  EXPECT_GT(j["memory_bytes"].get<double>(), 1e10);
  EXPECT_GT(j["cpu_s"].get<double>(), 3600.0);
  EXPECT_NE(j["throughput_source"].get<std::string>().find("docs/benchmarks.md"), std::string::npos);
  const auto text = run_auger("dem run " + cases + "tiny_periodic.toml --estimate");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("estimate: 345 spheres"), std::string::npos) << text.out;
}

// Tolerances, stated before the run: the periodic sphere count is the fill's own target, reached to within 1 %
// of it (the fill's slack), so the estimate must match the record's count within 2 %; the memory model (a line
// through peak resident sizes of study_flood_slice runs, JKR at fill 1.2) must be within a factor 2 of the peak
// resident size of this different case (Hertz test spheres, 1.5 mm, fill 0.3, about 12,800 spheres).
TEST(DemCostCli, EstimateOfASmallCaseMatchesTheRun) {
  const std::string small = cases +
                            "tiny_periodic.toml --set particles.radius_min_m=0.0015 --set "
                            "particles.radius_max_m=0.0015 --set run.duration_s=0.01 --set "
                            "run.sample_interval_s=0.002 --threads 1";
  const auto e = run_auger("dem run " + small + " --estimate --format json");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const auto est = nlohmann::json::parse(e.out);
  rusage before{};
  ::getrusage(RUSAGE_CHILDREN, &before);
  const auto r = run_auger("dem run " + small + " --format json");
  rusage after{};
  ::getrusage(RUSAGE_CHILDREN, &after);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto run = nlohmann::json::parse(r.out);
  const double spheres = run["mass_balance"]["inserted_count"].get<double>();
  EXPECT_NEAR(est["spheres"].get<double>(), spheres, 0.02 * spheres);
#if defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer's shadow memory and quarantine triple the resident size (measured: estimate / peak 0.32 in the
  // ASan build), so the memory model is only checked in builds without it.
  GTEST_SKIP() << "memory check skipped under AddressSanitizer (sphere count checked above)";
#endif
  // ru_maxrss (kB) of the largest child so far: the run must be the largest for the figure to be its own
  ASSERT_GT(after.ru_maxrss, before.ru_maxrss) << "the run's peak resident size is not above the earlier children's";
  const double peak_bytes = 1024.0 * static_cast<double>(after.ru_maxrss);
  const double ratio = est["memory_bytes"].get<double>() / peak_bytes;
  EXPECT_GT(ratio, 0.5) << "estimate " << est["memory_bytes"] << " B, peak " << peak_bytes << " B";
  EXPECT_LT(ratio, 2.0) << "estimate " << est["memory_bytes"] << " B, peak " << peak_bytes << " B";
}
