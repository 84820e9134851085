// Slow check (label slow): `auger study` with no arguments — the full default job. What the main job promises: it
// finishes within 15 minutes on the 2-core machine, verifies on the hopper-fed full conveyor with at least 10
// revolutions of steady flow, runs the DEM at 5 speeds, and writes summary.json with the keys docs/json-output.md
// names. The 2 % agreement with the measured 0.805 kg/s at 100 r/min is reported (as a test property), not
// asserted: docs/campaigns.md gives the figure of record and why.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

TEST(StudyDefault, FinishesWithinTwentyMinutesAndWritesTheSummary) {
  const auto d = fs::temp_directory_path() / ("auger_study_default_" + std::to_string(::getpid()));
  fs::remove_all(d);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string cmd = "cd " + d.parent_path().string() + " && " + std::string(AUGER_BINARY_DIR) + "/auger study --out " + d.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(wall, 15 * 60.0);
  std::ifstream in(d / "summary.json");
  const auto j = nlohmann::json::parse(in);
  for (const char* k : {"measured_kg_s", "optimum", "verification", "sweep", "wall_s"}) EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_DOUBLE_EQ(j["measured_kg_s"].get<double>(), 0.805);
  const auto& v = j["verification"];
  for (const char* k : {"dem_kg_s", "ci95_kg_s", "relative_error", "mode", "revolutions", "case"}) EXPECT_TRUE(v.contains(k)) << k;
  EXPECT_EQ(v["mode"].get<std::string>(), "full");
  EXPECT_EQ(v["case"].get<std::string>(), "cases/study_full.toml");
  EXPECT_GE(v["revolutions"].get<double>(), 10.0);
  ::testing::Test::RecordProperty("verification_dem_kg_s", std::to_string(v["dem_kg_s"].get<double>()));
  ::testing::Test::RecordProperty("verification_relative_error", std::to_string(v["relative_error"].get<double>()));
  ::testing::Test::RecordProperty("wall_s", std::to_string(wall));
  ASSERT_GE(j["sweep"].size(), 5u);
  for (const auto& p : j["sweep"]) EXPECT_TRUE(p["dem_kg_s"].is_number()) << p.dump();  // every DEM speed ran
  EXPECT_TRUE(fs::exists(d / "verification" / "conveyor.pvd"));
}
