// The main job: `auger study --quick` end to end (tiny DEM cases), and the re-analysis of the study's printed
// tables (`--reanalysis-only`, also section 5 of the full job).
#include <gtest/gtest.h>

#include "auger/io/json.hpp"
#include "cli_runner.hpp"

using namespace auger::test;

TEST(StudyCli, WritesTheReportAndReproducesTheStudyConclusions) {
  const auto d = scratch_dir("study");
  const auto r = run_auger("study --reanalysis-only --out " + (d / "report").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"summary.md", "study.json", "screening_effects.csv", "screening.json", "screening_pareto.png",
                        "steepest_ascent.csv", "rsm_full_fit.json", "rsm_reduced_fit.json", "anova_full.csv",
                        "optimum.json", "surface_reduced_H_J.png", "predicted_vs_actual_reduced.png"})
    EXPECT_TRUE(std::filesystem::exists(d / "report" / f)) << f;
  const auto j = auger::io::Json::parse(slurp(d / "report" / "study.json"));
  // The study's published conclusions: backward elimination keeps H, J, K, H², J²; the steepest-ascent step 3 is best.
  EXPECT_EQ(j["response_surface"]["reduced_terms"], auger::io::Json({"Intercept", "H", "J", "K", "H^2", "J^2"}));
  EXPECT_EQ(j["best_path_step"], 3);
  const auto s = auger::io::Json::parse(slurp(d / "report" / "screening.json"));
  // With Table 3's sign typo corrected, the dummy-error tests single out B, E, G (the study's Table 4 conclusion).
  EXPECT_EQ(s["typo_corrected"]["significant"], auger::io::Json({"B", "E", "G"}));
  // progress goes to stderr, the result line to stdout
  EXPECT_NE(r.err.find("study:"), std::string::npos);
  EXPECT_NE(r.out.find("summary.md"), std::string::npos);
}

TEST(StudyCli, UnknownCardKeyIsAnInputErrorWithSuggestion) {
  const auto d = scratch_dir("badcard");
  std::string card = slurp(std::string(AUGER_SOURCE_DIR) + "/models/studies/wheat_flour_reference/study.toml");
  const auto pos = card.find("target_mass_flow_kg_s");
  card.replace(pos, std::string("target_mass_flow_kg_s").size(), "target_mass_flow_kg");
  write_text(d / "study.toml", card);
  const auto r = run_auger("study " + (d / "study.toml").string() + " --reanalysis-only --out " + (d / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("did you mean 'target_mass_flow_kg_s'"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(d / "out" / "summary.md"));
}

TEST(StudyCli, DataPathMayNotLeaveTheCardDirectory) {
  const auto d = scratch_dir("traversal");
  std::string card = slurp(std::string(AUGER_SOURCE_DIR) + "/models/studies/wheat_flour_reference/study.toml");
  const auto pos = card.find("\"plackett_burman.csv\"");
  card.replace(pos, std::string("\"plackett_burman.csv\"").size(), "\"../../etc/passwd\"");
  write_text(d / "study.toml", card);
  const auto r = run_auger("study " + (d / "study.toml").string() + " --reanalysis-only --out " + (d / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("leaves the card's directory"), std::string::npos) << r.err;
}

TEST(StudyCli, QuickJobWritesTheSummaryTheIssueAsksFor) {
  const auto d = scratch_dir("study_quick");
  const auto r = run_auger("study --quick --no-charts --vtk-every 0 --format json --out " + (d / "report").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = auger::io::Json::parse(slurp(d / "report" / "summary.json"));
  EXPECT_DOUBLE_EQ(j.at("measured_kg_s").get<double>(), 0.805);
  EXPECT_GE(j.at("optimum").size(), 2u);
  const auto& v = j.at("verification");
  // the verification figure is the DEM run's own: error = (Q_dem − 0.805) / 0.805
  const double q = v.at("dem_kg_s").get<double>();
  EXPECT_GT(q, 0.0);
  EXPECT_NEAR(v.at("relative_error").get<double>(), (q - 0.805) / 0.805, 1e-12);
  EXPECT_GT(v.at("ci95_kg_s").get<double>(), 0.0);
  // quick: the tiny periodic case verifies (a proxy, and the report says so); the default job verifies on the full
  // conveyor (validation/campaign_mpi/study_default.cpp)
  EXPECT_EQ(v.at("mode").get<std::string>(), "periodic");
  EXPECT_EQ(v.at("case").get<std::string>(), "cases/tiny_periodic.toml");
  EXPECT_GT(v.at("revolutions").get<double>(), 0.0);
  EXPECT_TRUE(v.at("slice_proxy").is_string());
  ASSERT_EQ(j.at("sweep").size(), 2u);  // quick: DEM at 100 and 140 r/min
  for (const auto& p : j.at("sweep")) {
    EXPECT_TRUE(p.contains("rpm"));
    EXPECT_TRUE(p.contains("dem_kg_s"));
    EXPECT_TRUE(p.contains("reduced_kg_s"));
    // the sweep point at the verification speed is the verification run (not a second run)
    if (p.at("rpm").get<double>() == 100.0) {
      EXPECT_EQ(p.at("dem_kg_s").get<double>(), q);
    }
  }
  // the default campaign card's reduced card is the wheat-flour DEM card (no fallback to reduced_demo.toml)
  EXPECT_NE(j.at("campaign_card").get<std::string>().find("wheat_flour_study.toml"), std::string::npos);
  if (j.contains("notes")) {
    for (const auto& n : j.at("notes")) {
      EXPECT_EQ(n.get<std::string>().find("reduced_demo"), std::string::npos) << n;
    }
  }
  EXPECT_GT(j.at("wall_s").get<double>(), 0.0);
  // issue 7's study hook: the reduced model judged against the DEM runs (judged, or the reason why not)
  ASSERT_TRUE(j.contains("discrepancy"));
  const auto& dj = j.at("discrepancy");
  for (const char* k : {"verdict", "selected", "ambiguous_with", "runs", "speeds_rpm", "untestable"}) EXPECT_TRUE(dj.contains(k)) << k;
  if (dj.at("judged").get<bool>()) {
    EXPECT_TRUE(dj.at("gain").contains("loo_rmse_reduction_percent"));
  } else {
    // quick: two DEM speeds cannot support the analysis; the verdict is null and the reason says what is needed
    EXPECT_TRUE(dj.at("verdict").is_null());
    EXPECT_NE(dj.at("reason").get<std::string>().find("--dem-rpm"), std::string::npos) << dj.at("reason");
  }
  EXPECT_NE(slurp(d / "report" / "summary.md").find("## 4b. Where the reduced model departs from the DEM"), std::string::npos);
  for (const char* f : {"summary.md", "bulk_density.json", "speed_sweep.csv", "campaign/campaign.json", "reference_study/summary.md",
                        "verification/run.json"})
    EXPECT_TRUE(std::filesystem::exists(d / "report" / f)) << f;
  EXPECT_NE(r.err.find("study: bulk density"), std::string::npos);  // progress on stderr
}
